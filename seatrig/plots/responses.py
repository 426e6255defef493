"""Responses of simulations: time histories, acceleration PSDs and transmissibility, of one
design (`response_figures`), two (the paper's Fig. 6) or several on one floor (`seatrig compare`),
of either seat model (`seatrig.plots.seats`: the vertical seat's with W_k, its platform, its
stroke's lines and its force characteristics)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .. import iso2631
from ..errors import SeatrigError
from .canvas import LINE_STYLES, _figure, _styled, _target, check_output, save
from .characteristics import _draw_damper, _draw_friction, _label_axes
from .seats import common_seat_figures, seat_figures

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
        ax.semilogy(f, P, color="k", lw=1.0, label=seat_figures(results[0]).floor)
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
    seat = common_seat_figures(results)
    band = _excitation_band(results[0].excitation)
    if band:
        ax.axvspan(*band, color="C7", alpha=0.12, label=f"excitation band {band[0]:g}-{band[1]:g} Hz")
    for i, (r, label) in enumerate(zip(results, labels)):
        f, H, coh = r.transmissibility
        _, P_floor = r.psd_floor
        # only where the floor carries energy: outside the excitation band H1 is noise over noise
        keep = (f > 0) & (f <= SPECTRUM_MAX_HZ) & (P_floor >= EXCITED_FRACTION * np.max(P_floor))
        ax.plot(f[keep], np.abs(H[keep]), LINE_STYLES[i % 4], color=f"C{i}",
                label=f"{label} ({seat.criterion_text(r)})")
    f = np.linspace(0.1, SPECTRUM_MAX_HZ, 400)
    ax.plot(f, np.abs(iso2631.frequency_response(seat.weighting, f)), color="grey", ls=":",
            label=f"{seat.weighting_label} weighting")
    ax.axhline(1.0, color="k", lw=0.6)
    # a band above the curves holds the legend (within the axes it hid the curves of some designs)
    ax.set_ylim(0, ax.get_ylim()[1] / (1 - TRANSMISSIBILITY_LEGEND_BAND))
    ax.set(xlabel="frequency (Hz)", ylabel=f"|seat / {seat.floor} acceleration| (-)", xlim=(0, SPECTRUM_MAX_HZ),
           title=f"transmissibility (H1); {seat.criterion} is {seat.weighting_label}-weighted")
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


def _deflection_lines(ax, seat, p) -> None:
    """The lines a deflection (mm) is drawn against: `seat.deflection_lines`, each at ±; a band
    kept free above them for the legend (`seat.deflection_legend_band`)."""
    for value, label, color, style in seat.deflection_lines(p):
        for s in (-1, 1):
            ax.axhline(s * value * 1e3, color=color, ls=style, lw=1.0, label=label if s > 0 else None)
    if seat.deflection_legend_band:
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, lo + (hi - lo) / (1 - seat.deflection_legend_band))


@_styled
def response_figures(result, folder, fmt: str = "png") -> list[Path]:
    """Figures of one simulation (a `SimulationResult` or a `VerticalResult`): time histories
    (the seat's and the floor's or platform's acceleration, the deflection against its model's
    lines, the friction and the suspension force over a window), PSDs and transmissibility
    (with the model's weighting). Returns paths."""
    check_output(folder, fmt)
    seat = seat_figures(result)
    p = result.parameters
    t = result.t
    written = []
    fig, axes = _figure((10.0, 10.0), 4, 1)
    axes[1].sharex(axes[0])
    axes[3].sharex(axes[2])
    # the seat under the floor: the seat's friction spikes would hide the floor drawn first
    axes[0].plot(t, result.seat_a, color="C0", lw=0.6, alpha=0.8, label=seat.seat)
    axes[0].plot(t, result.floor_a, color="k", lw=0.7, zorder=3, label=seat.floor)
    axes[0].set(ylabel="acceleration (m/s²)", title=f"time histories, {seat.run_label(result)}")
    axes[0].legend(loc="upper right", ncols=2)
    axes[1].plot(t, result.u * 1e3, color="C1", lw=0.8, label="deflection u")
    _deflection_lines(axes[1], seat, p)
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
    axes[3].plot(t[inside], (result.F_k + result.F_b + result.F_c + result.F_f)[inside], color="C4", lw=0.9,
                 label=seat.suspension_force)
    axes[3].set(xlabel="time (s)", ylabel="suspension force (N)")
    if seat.suspension_force:
        axes[3].legend(loc="upper right")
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


def _elastic_axes(ax, results, labels) -> None:
    """Spring plus buffer force against deflection of each run's seat (`seats.SeatFigures.
    elastic_curve`), each design's ±q_C and ±q_T dotted."""
    seat = common_seat_figures(results)
    marks = set()
    for i, (r, label) in enumerate(zip(results, labels)):
        u, F = seat.elastic_curve(r)
        ax.plot(u * 1e3, F, LINE_STYLES[i % len(LINE_STYLES)], color=f"C{i}", label=label)
        marks.update({r.parameters.q_C, r.parameters.q_T})
    for x in sorted(marks):
        for s in (-1, 1):
            ax.axvline(s * x * 1e3, color="grey", lw=0.7, ls=":")
    ax.set(xlabel="deflection u (mm)", ylabel="spring + buffer force F_k + F_b (N)", title=seat.elastic_title)


def _damper_axes(ax, results, labels) -> None:
    """The damper's force at the seat against relative velocity of each run's seat, transitions marked."""
    for i, (r, label) in enumerate(zip(results, labels)):
        _draw_damper(ax, r.parameters, label, LINE_STYLES[i % len(LINE_STYLES)], color=f"C{i}")
    _label_axes(ax, "damper", common_seat_figures(results))


def _deflection_axes(ax, results) -> None:
    """Each run's deflection over the detail window (`detail_window`), in the colour and style
    of its other panels, against its model's lines (the legend names the lines)."""
    seat = common_seat_figures(results)
    start, end = detail_window(results[0].t)
    for i, r in enumerate(results):
        inside = (r.t >= start) & (r.t <= end)
        ax.plot(r.t[inside], r.u[inside] * 1e3, LINE_STYLES[i % len(LINE_STYLES)], color=f"C{i}", lw=1.0)
    _deflection_lines(ax, seat, results[0].parameters)
    ax.set(xlabel="time (s)", ylabel="deflection u (mm)", title=f"deflection, {start:g}–{end:g} s")
    ax.legend(loc="upper center", fontsize="small")


@_styled
def design_comparison_figures(results: Sequence, labels: Sequence[str], folder, fmt: str = "png", *,
                              friction_loops) -> list[Path]:
    """`seatrig compare`'s figures of several designs on one floor, one colour (and line
    style) per design, the legend by `labels`:

    - `compare_transmissibility.<fmt>`: |H1| seat / floor where the floor is excited, with the
      model's weighting (W_d; W_k for the vertical seat, on its platform);
    - `compare_psd.<fmt>`: the seat's acceleration PSDs and the floor's;
    - `compare_forces.<fmt>`: the force characteristics by the simulation's laws: spring plus
      buffer force against deflection (each design's ±q_C, ±q_T marked; the vertical seat's
      spring with the preload that carries its occupant), damper force against relative
      velocity (the laminar-turbulent transition marked; the vertical seat's as mounted), and
      for the horizontal seat the friction loop the rig applies (`friction_loops`: each
      design's `seatrig.lab.friction_loop`; None for the vertical seat, which has no friction
      test on a rig of its own).
    Returns the paths written.
    """
    results, labels = list(results), list(labels)
    if len(results) != len(labels) or not results:
        raise SeatrigError(f"{len(labels)} labels given for {len(results)} designs")
    seat = common_seat_figures(results)
    if (friction_loops is None) != (seat.name == "vertical"):
        raise SeatrigError("design_comparison_figures draws the friction loops of the horizontal seat's designs "
                           "(friction_loops), and none for the vertical seat (friction_loops=None)")
    friction_loops = None if friction_loops is None else list(friction_loops)
    if friction_loops is not None and len(friction_loops) != len(results):
        raise SeatrigError(f"{len(friction_loops)} friction loops given for {len(results)} designs")
    check_output(folder, fmt)
    written = []
    fig, ax = _figure()
    _transmissibility_axes(ax, results, labels)
    ax.set_title(f"transmissibility (H1) of {len(results)} designs on one {seat.floor}; {seat.criterion} is "
                 f"{seat.weighting_label}-weighted")
    written.append(save(fig, _target(folder, "compare_transmissibility", fmt)))

    fig, ax = _figure()
    _spectrum_axes(ax, results, labels)
    ax.set_title(f"power spectral density of acceleration, {len(results)} designs on one {seat.floor}")
    written.append(save(fig, _target(folder, "compare_psd", fmt)))

    fig, axes = _figure(seat.forces_size, 1, 2 if friction_loops is None else 3)
    _elastic_axes(axes[0], results, labels)
    _damper_axes(axes[1], results, labels)
    if friction_loops is not None:
        for i, label in enumerate(labels):
            _draw_friction(axes[2], friction_loops[i], label, LINE_STYLES[i % len(LINE_STYLES)], color=f"C{i}")
        _label_axes(axes[2], "friction")
    for ax in axes:
        ax.legend(fontsize="small")
    written.append(save(fig, _target(folder, "compare_forces", fmt)))
    return written
