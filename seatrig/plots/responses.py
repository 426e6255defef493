"""Responses of simulations: time histories, acceleration PSDs and transmissibility, of one
design (`response_figures`), two (the paper's Fig. 6) or several on one floor (`seatrig compare`)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .. import iso2631
from ..errors import SeatrigError
from .canvas import LINE_STYLES, _figure, _styled, _target, check_output, save
from .characteristics import (_design_label, _draw_damper, _draw_friction, _label_axes, buffer_curve,
                              spring_curve)

#: Highest frequency shown in spectra (Hz).
SPECTRUM_MAX_HZ = 20.0
#: Lowest PSD shown, relative to the highest (six decades).
PSD_DYNAMIC_RANGE = 1e-6
#: Transmissibility is drawn where the floor PSD exceeds this fraction of its peak.
EXCITED_FRACTION = 1e-3
#: The fraction of the transmissibility panel's height kept free of curves at its top, for the legend.
TRANSMISSIBILITY_LEGEND_BAND = 0.4


def _excitation_band(excitation) -> tuple[float, float] | None:
    src = getattr(excitation, "source", {}) or {}
    if "f_low" in src and "f_high" in src:
        return float(src["f_low"]), float(src["f_high"])
    return None


def _spectrum_axes(ax, results, labels, floor: bool = True):
    peak = 0.0
    if floor:
        f, P = results[0].psd_floor
        ax.semilogy(f, P, color="k", lw=1.0, label="floor")
        peak = float(np.max(P))
    for i, (r, label) in enumerate(zip(results, labels)):
        f, P = r.psd_seat
        ax.semilogy(f, P, LINE_STYLES[i % 4], color=f"C{i}", label=f"seat: {label}")
        peak = max(peak, float(np.max(P)))
    ax.set_ylim(bottom=PSD_DYNAMIC_RANGE * peak, top=3 * peak)  # the floor's roll-off is not of interest
    ax.set(xlabel="frequency (Hz)", ylabel="acceleration PSD ((m/s²)²/Hz)", xlim=(0, SPECTRUM_MAX_HZ),
           title="power spectral density of acceleration")
    ax.legend()


def _transmissibility_axes(ax, results, labels):
    band = _excitation_band(results[0].excitation)
    if band:
        ax.axvspan(*band, color="C7", alpha=0.12, label=f"excitation band {band[0]:g}-{band[1]:g} Hz")
    for i, (r, label) in enumerate(zip(results, labels)):
        f, H, coh = r.transmissibility
        _, P_floor = r.psd_floor
        # only where the floor carries energy: outside the excitation band H1 is noise over noise
        keep = (f > 0) & (f <= SPECTRUM_MAX_HZ) & (P_floor >= EXCITED_FRACTION * np.max(P_floor))
        ax.plot(f[keep], np.abs(H[keep]), LINE_STYLES[i % 4], color=f"C{i}", label=f"{label} (TFE {r.tfe:.3f})")
    f = np.linspace(0.1, SPECTRUM_MAX_HZ, 400)
    ax.plot(f, np.abs(iso2631.frequency_response("Wd", f)), color="grey", ls=":", label="W_d weighting")
    ax.axhline(1.0, color="k", lw=0.6)
    # a band above the curves holds the legend (within the axes it hid the curves of some designs)
    ax.set_ylim(0, ax.get_ylim()[1] / (1 - TRANSMISSIBILITY_LEGEND_BAND))
    ax.set(xlabel="frequency (Hz)", ylabel="|seat / floor acceleration| (-)", xlim=(0, SPECTRUM_MAX_HZ),
           title="transmissibility (H1); TFE is W_d-weighted")
    ax.legend(loc="upper right", fontsize="small")


#: The window of a record its force histories are drawn over (s), in the middle of the record.
DETAIL_WINDOW_S = 4.0


def detail_window(t) -> tuple[float, float]:
    """(start, end) in s of the DETAIL_WINDOW_S window in the middle of the times `t` (all of a
    shorter record)."""
    t0, t1 = float(t[0]), float(t[-1])
    if t1 - t0 <= DETAIL_WINDOW_S:
        return t0, t1
    start = round(0.5 * (t0 + t1) - 0.5 * DETAIL_WINDOW_S)
    return float(start), float(start + DETAIL_WINDOW_S)


@_styled
def response_figures(result, folder, fmt: str = "png") -> list[Path]:
    """Figures of one simulation: time histories, PSDs and transmissibility. Returns paths."""
    check_output(folder, fmt)
    p = result.parameters
    t = result.t
    written = []
    fig, axes = _figure((10.0, 10.0), 4, 1)
    axes[1].sharex(axes[0])
    axes[3].sharex(axes[2])
    # the seat frame under the floor: the seat's friction spikes would hide the floor drawn first
    axes[0].plot(t, result.a1, color="C0", lw=0.6, alpha=0.8, label="seat frame")
    axes[0].plot(t, result.floor_a, color="k", lw=0.7, zorder=3, label="floor")
    axes[0].set(ylabel="acceleration (m/s²)", title=f"time histories, {_design_label(p)}")
    axes[0].legend(loc="upper right", ncols=2)
    axes[1].plot(t, result.u * 1e3, color="C1", lw=0.8, label="deflection u")
    for s in (-1, 1):
        axes[1].axhline(s * p.q_C * 1e3, color="C3", ls="--", lw=1.0, label="buffer ±q_C" if s > 0 else None)
    axes[1].set(xlabel="time (s)", ylabel="deflection (mm)", title=f"s_tx = {result.travel * 1e3:.2f} mm")
    axes[1].legend(loc="upper right", ncols=2)
    # The forces reverse several times a second: over the whole record they fill a solid band,
    # so they are drawn over a window of the record (marked in the panels above).
    start, end = detail_window(t)
    for ax in axes[:2]:
        ax.axvspan(start, end, color="0.85", zorder=0, label=None)
    inside = (t >= start) & (t <= end)
    axes[2].plot(t[inside], result.F_f[inside], color="C2", lw=0.9)
    axes[2].set(ylabel="friction force F_f (N)", title=f"forces, {start:g}–{end:g} s (shaded above)")
    axes[3].plot(t[inside], (result.F_k + result.F_b + result.F_c + result.F_f)[inside], color="C4", lw=0.9)
    axes[3].set(xlabel="time (s)", ylabel="suspension force (N)")
    written.append(save(fig, _target(folder, "time_histories", fmt)))

    fig, ax = _figure()
    _spectrum_axes(ax, [result], ["simulated"])
    written.append(save(fig, _target(folder, "psd", fmt)))

    fig, ax = _figure()
    _transmissibility_axes(ax, [result], ["simulated"])
    written.append(save(fig, _target(folder, "transmissibility", fmt)))
    return written


@_styled
def comparison_figure(result_a, result_b, path, labels: Sequence[str] = ("conventional", "optimised")) -> Path:
    """The paper's Fig. 6: PSD (a) and transmissibility (b) of two designs."""
    if len(labels) != 2:
        raise SeatrigError("comparison_figure needs two labels")
    path = Path(path)
    check_output(path.parent if str(path.parent) else ".", path.suffix or "png")
    fig, axes = _figure((14.0, 5.5), 1, 2)
    _spectrum_axes(axes[0], [result_a, result_b], labels)
    axes[0].set_title("(a) power spectral density")
    _transmissibility_axes(axes[1], [result_a, result_b], labels)
    axes[1].set_title("(b) transmissibility")
    return save(fig, path)


@_styled
def design_comparison_figures(results: Sequence, labels: Sequence[str], folder, fmt: str = "png", *,
                              friction_loops) -> list[Path]:
    """`seatrig compare`'s figures of several designs on one floor, one colour (and line
    style) per design, the legend by `labels`:

    - `compare_transmissibility.<fmt>`: |H1| seat / floor where the floor is excited, with W_d;
    - `compare_psd.<fmt>`: the seat-frame acceleration PSDs and the floor's;
    - `compare_forces.<fmt>`: the force characteristics by the simulation's laws: spring plus
      buffer force against deflection (each design's ±q_C, ±q_T marked), damper force against
      relative velocity (the laminar-turbulent transition marked), the friction loop the rig
      applies (`friction_loops`: each design's `seatrig.lab.friction_loop`).
    Returns the paths written.
    """
    results, labels, friction_loops = list(results), list(labels), list(friction_loops)
    if len(results) != len(labels) or not results:
        raise SeatrigError(f"{len(labels)} labels given for {len(results)} designs")
    if len(friction_loops) != len(results):
        raise SeatrigError(f"{len(friction_loops)} friction loops given for {len(results)} designs")
    check_output(folder, fmt)
    written = []
    fig, ax = _figure()
    _transmissibility_axes(ax, results, labels)
    ax.set_title(f"transmissibility (H1) of {len(results)} designs on one floor; TFE is W_d-weighted")
    written.append(save(fig, _target(folder, "compare_transmissibility", fmt)))

    fig, ax = _figure()
    _spectrum_axes(ax, results, labels)
    ax.set_title(f"power spectral density of acceleration, {len(results)} designs on one floor")
    written.append(save(fig, _target(folder, "compare_psd", fmt)))

    fig, axes = _figure((16.0, 5.4), 1, 3)
    ax_k, ax_c, ax_f = axes
    marks = set()
    for i, (r, label) in enumerate(zip(results, labels)):
        p, style, color = r.parameters, LINE_STYLES[i % len(LINE_STYLES)], f"C{i}"
        u, F_b = buffer_curve(p)
        _, F_k = spring_curve(p, u)
        ax_k.plot(u * 1e3, F_k + F_b, style, color=color, label=label)
        marks.update({p.q_C, p.q_T})
        _draw_damper(ax_c, p, label, style, color=color)
        _draw_friction(ax_f, friction_loops[i], label, style, color=color)
    for x in sorted(marks):
        for s in (-1, 1):
            ax_k.axvline(s * x * 1e3, color="grey", lw=0.7, ls=":")
    ax_k.set(xlabel="deflection u (mm)", ylabel="spring + buffer force F_k + F_b (N)",
             title="spring and end-stop buffer (dotted: ±q_C, ±q_T)")
    _label_axes(ax_c, "damper")
    _label_axes(ax_f, "friction")
    for ax in axes:
        ax.legend(fontsize="small")
    written.append(save(fig, _target(folder, "compare_forces", fmt)))
    return written
