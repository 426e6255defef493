"""Figures of `seatrig seat-test` (docs/model.md §18): each run's platform PSD against the
class's target with its ±10 %-of-peak band, the seat's transmissibility with W_k, and the
damping test's transmissibility curve."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.ticker import NullFormatter

from .. import criteria, iso2631
from ..excitation.classes import BAND_LOW_HZ, input_class
from .canvas import _figure, _styled, _target, check_output, save
from .responses import EXCITED_FRACTION, SPECTRUM_MAX_HZ

#: The target's tolerance band drawn around it: ± this fraction of its peak.
TARGET_BAND_FRACTION = 0.1


@_styled
def seat_test_figures(test, folder, fmt: str = "png") -> list[Path]:
    """The three figures of a `seatrig.vertical.seat_test.SeatTest`, written into `folder`."""
    check_output(folder, fmt)
    cls = input_class(test.class_name)
    written = []

    fig, axes = _figure(squeeze=False)
    ax = axes[0, 0]
    f_max = 2 * cls.f_up_hz
    for k, r in enumerate(test.runs, start=1):
        f, P = criteria.psd(r.floor_a, r.sample_rate)
        keep = (f > 0) & (f <= f_max)
        ax.plot(f[keep], P[keep], lw=0.9, alpha=0.8, label=f"run {k} (seed {test.seeds[k - 1]})")
    f = np.linspace(0.05, f_max, 800)
    target = cls.target_psd(f)
    band = TARGET_BAND_FRACTION * float(np.max(target))
    ax.plot(f, target, "k", lw=1.8, label=f"{cls.name} target")
    ax.fill_between(f, np.clip(target - band, 0, None), target + band, color="0.6", alpha=0.35,
                    label=f"target ± {TARGET_BAND_FRACTION:.0%} of its peak")
    ax.axvspan(BAND_LOW_HZ, cls.f_up_hz, color="C2", alpha=0.06, label=f"RMS band {BAND_LOW_HZ:g}–{cls.f_up_hz:g} Hz")
    ax.set(xlabel="frequency (Hz)", ylabel="platform acceleration PSD ((m/s²)²/Hz)", xlim=(0, f_max),
           title=f"input: {cls.label}")
    ax.legend()
    written.append(save(fig, _target(folder, "input_psd", fmt)))

    fig, axes = _figure(squeeze=False)
    ax = axes[0, 0]
    for k, r in enumerate(test.runs, start=1):
        f, H, _ = criteria.transmissibility(r.floor_a, r.seat_a, r.sample_rate)
        _, P = criteria.psd(r.floor_a, r.sample_rate)
        keep = (f > 0) & (f <= SPECTRUM_MAX_HZ) & (P >= EXCITED_FRACTION * np.max(P))
        ax.plot(f[keep], np.abs(H[keep]), lw=1.0, label=f"run {k}: SEAT {r.seat_percent:.1f} %")
    f = np.geomspace(0.2, SPECTRUM_MAX_HZ, 400)
    ax.plot(f, np.abs(iso2631.frequency_response("Wk", f)), "k--", lw=1.4, label="W_k weighting |W_k(f)|")
    ax.set(xlabel="frequency (Hz)", ylabel="|seat / platform|", xlim=(0, SPECTRUM_MAX_HZ),
           title=f"seat transmissibility ({test.occupant.name}); SEAT {test.seat_percent:.1f} % (mean)")
    ax.legend()
    written.append(save(fig, _target(folder, "seat_transmissibility", fmt)))

    d = test.damping
    fig, axes = _figure(squeeze=False)
    ax = axes[0, 0]
    ax.plot(d.frequencies, d.transmissibility, "o-", ms=3, label="stepped sines, rigid 75 kg")
    ax.plot(d.resonance_hz, d.peak_transmissibility, "v", color="C3", ms=9,
            label=f"resonance {d.resonance_hz:.2f} Hz, peak {d.peak_transmissibility:.2f}")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set(xscale="log", xlabel="frequency (Hz)", ylabel="|seat / platform|",
           title=f"damping test: ±{d.amplitude * 1e3:.0f} mm platform displacement")
    # frequencies as a data sheet gives them (0.5, 1, 2, 5 Hz), not as powers of ten
    ticks = [f for f in (0.2, 0.5, 1, 2, 3, 5, 10, 20) if d.frequencies.min() <= f <= d.frequencies.max()]
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks(ticks, [f"{f:g}" for f in ticks])
    ax.legend()
    written.append(save(fig, _target(folder, "damping_test", fmt)))
    return written
