"""Figures of `seatrig assess`: measured records, W_d-weighted, with their running RMS, PSDs and
transmissibility."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .canvas import _figure, _styled, _target, check_output, save
from .responses import EXCITED_FRACTION, PSD_DYNAMIC_RANGE, SPECTRUM_MAX_HZ


@_styled
def assessment_figures(floor, seat, folder, fmt: str = "png") -> tuple[list[Path], list[str]]:
    """Figures of `seatrig assess` from `seatrig.exposure.RecordEvaluation`s (`floor` may be None):
    the W_d-weighted time histories with the running RMS (tau = 1 s) and the MTVV marked, the
    PSDs of the weighted records, and the H1 transmissibility seat/floor of the weighted
    records (when both are given at one rate and length). Returns (paths, notes)."""
    from .. import criteria
    check_output(folder, fmt)
    records = [(name, ev) for name, ev in (("floor", floor), ("seat", seat)) if ev is not None]
    written, notes = [], []
    fig, axes = _figure((10.0, 3.6 * len(records)), len(records), 1, sharex=True, squeeze=False)
    colors = {"floor": "k", "seat": "C0"}
    for ax, (name, ev) in zip(axes[:, 0], records):
        color = colors[name]
        t = np.arange(ev.weighted.size) / ev.sample_rate
        ax.plot(t, ev.weighted, color=color, lw=0.6, alpha=0.6, label=f"{name}: W_d-weighted a_w(t)")
        ax.plot(t, ev.running_rms, color="C3", lw=1.4, label="running RMS, τ = 1 s")
        i = int(np.argmax(ev.running_rms))
        ax.plot(t[i], ev.mtvv, "v", color="C3", ms=9, label=f"MTVV {ev.mtvv:.3f} m/s² at {t[i]:.2f} s")
        ax.axhline(ev.a_w, color="C2", ls="--", lw=1.0, label=f"a_w {ev.a_w:.3f} m/s² (whole record)")
        ax.set(ylabel="acceleration (m/s²)", title=f"{name}: VDV {ev.vdv:.3f} m/s^1.75, crest factor {ev.crest_factor:.2f}")
        ax.legend(loc="upper right")
    axes[-1, 0].set(xlabel="time (s)")
    written.append(save(fig, _target(folder, "weighted_time_histories", fmt)))

    fig, axes = _figure(squeeze=False)
    ax = axes[0, 0]
    peak = 0.0
    for name, ev in records:
        f, P = criteria.psd(ev.weighted, ev.sample_rate)
        ax.semilogy(f, P, color=colors[name], label=name)
        peak = max(peak, float(np.max(P)))
    ax.set_ylim(bottom=PSD_DYNAMIC_RANGE * peak, top=3 * peak)
    ax.set(xlabel="frequency (Hz)", ylabel="weighted acceleration PSD ((m/s²)²/Hz)", xlim=(0, SPECTRUM_MAX_HZ),
           title="power spectral density of the W_d-weighted acceleration")
    ax.legend()
    written.append(save(fig, _target(folder, "psd", fmt)))

    if floor is not None:
        if floor.sample_rate != seat.sample_rate or floor.weighted.size != seat.weighted.size:
            notes.append("transmissibility not drawn: the floor and seat records differ in rate or length")
        else:
            f, H, coh = criteria.transmissibility(floor.weighted, seat.weighted, floor.sample_rate)
            _, P_floor = criteria.psd(floor.weighted, floor.sample_rate)
            keep = (f > 0) & (f <= SPECTRUM_MAX_HZ) & (P_floor >= EXCITED_FRACTION * np.max(P_floor))
            fig, axes = _figure(squeeze=False)
            ax = axes[0, 0]
            ax.plot(f[keep], np.abs(H[keep]), color="C0", label=f"seat / floor (SEAT {100 * seat.a_w / floor.a_w:.1f} %)")
            ax.plot(f[keep], coh[keep], color="C7", lw=0.8, ls=":", label="coherence")
            ax.axhline(1.0, color="k", lw=0.6)
            ax.set_ylim(bottom=0)
            ax.set(xlabel="frequency (Hz)", ylabel="|seat / floor| (-)", xlim=(0, SPECTRUM_MAX_HZ),
                   title="transmissibility (H1) of the measured records")
            ax.legend()
            written.append(save(fig, _target(folder, "transmissibility", fmt)))
    return written, notes
