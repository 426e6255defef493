"""Figures of seatrig: force characteristics, responses, Pareto study, lab characterisation.

Every curve of a force law is drawn by the very functions of `seatrig.forces` that the
simulation kernel calls, so a figure shows the force the rig applied. Figures use
matplotlib figures of their own, each on its own Agg canvas (no display is needed, and
pyplot, the user's backend and the global style are left alone), SI units
with mm for deflections and Hz for frequencies, a fixed size in pixels (`FIGURE_DPI` times
the figure size in inches; no tight bounding box, so the size is predictable), and are
written atomically (`seatrig.files.atomic_path`) as PNG, SVG or PDF.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Sequence

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from . import files, forces, iso2631
from .errors import SeatrigError
from .parameters import DesignBounds, Parameters

#: Formats `savefig` is asked for; PNG is the default.
FORMATS = ("png", "svg", "pdf")
#: Resolution of raster figures (dots per inch); the pixel size is figsize * FIGURE_DPI.
FIGURE_DPI = 100
#: Figure sizes in inches: a single panel and the multi-panel figures.
PANEL_SIZE = (8.0, 5.0)
WIDE_SIZE = (12.0, 8.0)
#: Deflection range of the spring and buffer characteristics (m).
DEFLECTION_RANGE_M = 15e-3
#: Velocity range of the damper characteristics (m/s).
VELOCITY_RANGE_M_S = 0.3
#: Friction loops: amplitude (m) and frequency (Hz) of the prescribed sine, as in the lab test.
FRICTION_LOOP_AMPLITUDE_M = 2e-3
#: Highest frequency shown in spectra (Hz).
SPECTRUM_MAX_HZ = 20.0
#: Lowest PSD shown, relative to the highest (six decades).
PSD_DYNAMIC_RANGE = 1e-6
#: Transmissibility is drawn where the floor PSD exceeds this fraction of its peak.
EXCITED_FRACTION = 1e-3
#: Values per design variable in the design-variable sweep (paper Fig. 2).
SWEEP_VALUES = 5
#: Active force standing for a displacement-driven (held) frame in the friction loops: the
#: drive imposes the motion whatever the friction, so the stick window always breaks away.
DRIVEN_ACTIVE_FORCE_SCALE = 1e12

LINE_STYLES = ("-", "--", "-.", ":")


#: matplotlib settings of seatrig's figures, applied only while one is drawn (`_styled`).
STYLE = {"font.size": 11, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4,
         "legend.fontsize": 9, "axes.titlesize": 11}


def _styled(draw):
    """Draw under STYLE: matplotlib reads it as each artist is made, so the whole function runs in it."""
    @functools.wraps(draw)
    def styled(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return draw(*args, **kwargs)
    return styled


# --- output ---------------------------------------------------------------------------------

def check_format(fmt: str) -> str:
    """The normalised figure format, or SeatrigError naming the allowed ones."""
    text = str(fmt).lower().lstrip(".")
    if text not in FORMATS:
        raise SeatrigError(f"figure format {fmt!r} is not allowed: use one of {', '.join(FORMATS)}")
    return text


def check_output(folder, fmt: str = "png") -> Path:
    """Check the format and that `folder` can be written, before a run. Nothing is created (a
    refused run leaves no folder behind): the figures' writes make the folder."""
    check_format(fmt)
    return files.check_output_folder(folder)


def save(fig, path) -> Path:
    """Write `fig` atomically to `path` (the format from its suffix)."""
    path = Path(path)
    fmt = check_format(path.suffix or "png")
    with files.atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=FIGURE_DPI)
    return path


def _target(folder, name: str, fmt: str) -> Path:
    return Path(folder) / f"{name}.{check_format(fmt)}"


def _figure(size=PANEL_SIZE, rows: int = 1, cols: int = 1, **kw):
    """(figure, axes) like pyplot.subplots, but on a canvas of its own: pyplot never holds it
    (nothing to close) and the process's backend is not consulted."""
    fig = Figure(figsize=size, dpi=FIGURE_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, **kw)


# --- force characteristics (from seatrig.forces) ---------------------------------------------

def spring_curve(p: Parameters, u=None):
    """(u in m, F_k in N) of the helical spring."""
    u = np.linspace(-DEFLECTION_RANGE_M, DEFLECTION_RANGE_M, 301) if u is None else np.asarray(u, float)
    return u, forces.evaluate(forces.spring_force, u, p.spring_rate)


def buffer_curve(p: Parameters, u=None):
    """(u in m, F_b in N) of the end-stop buffer."""
    u = np.linspace(-DEFLECTION_RANGE_M, DEFLECTION_RANGE_M, 601) if u is None else np.asarray(u, float)
    return u, forces.evaluate(forces.buffer_force, u, p.k_b1, p.k_b3, p.q_C, p.q_T)


def damper_curve(p: Parameters, w=None):
    """(w in m/s, F_c in N) of the throttle damper, both flow directions."""
    w = np.linspace(-VELOCITY_RANGE_M_S, VELOCITY_RANGE_M_S, 1201) if w is None else np.asarray(w, float)
    return w, forces.evaluate(forces.damper_force, w, *p.damper_arguments())


def damper_transition(p: Parameters) -> tuple[float, float]:
    """Velocities (m/s) of the laminar-turbulent transition, side B (w > 0) and side A (w < 0):
    where the laminar c_lam |w| (+ extra) meets the turbulent loss (zeta = zeta_turbulent)."""
    out = []
    for sign in (1.0, -1.0):
        c_lam, k_extra, k_turb = forces.damper_coefficients(sign, *p.damper_arguments())
        out.append(sign * (c_lam / (k_turb - k_extra) if k_turb > k_extra else math.inf))
    return out[0], out[1]


def friction_loop(p: Parameters, amplitude: float = FRICTION_LOOP_AMPLITUDE_M, cycles: int = 2,
                  samples_per_cycle: int = 20000):
    """(u in m, F_f in N) of the friction for a prescribed sine of deflection (a held frame,
    as in the lab test), by the simulation's own laws: the exact Bouc-Wen step for F_fk and
    the Karnopp window; the last cycle is returned (the first one starts from F_fk = 0)."""
    n = cycles * samples_per_cycle
    phase = 2 * np.pi * np.arange(n + 1) / samples_per_cycle
    u = amplitude * np.sin(phase)
    w = amplitude * np.cos(phase)  # per unit angular frequency: only its sign and window matter
    om = 2 * np.pi  # 1 Hz
    w = w * om
    wdot = -amplitude * om * om * np.sin(phase)
    k_f = p.friction_stiffness
    F_fk = 0.0
    out = np.empty(n)
    by_velocity = p.breakaway_sign == "velocity"
    for i in range(n):
        out[i] = forces.friction_force(float(w[i]), float(DRIVEN_ACTIVE_FORCE_SCALE * wdot[i]), F_fk, p.delta_f,
                                       p.F_fs, p.v_s, by_velocity, p.delta_f_scales_static)
        F_fk = forces.bouc_wen_step(F_fk, float(u[i + 1] - u[i]), k_f, p.beta_f, p.gamma_f)
    last = slice(n - samples_per_cycle, n)
    return u[:-1][last], out[last]


def _draw_spring(ax, p, label, style):
    u, F = spring_curve(p)
    ax.plot(u * 1e3, F, style, label=label)


def _draw_damper(ax, p, label, style, color=None, mark_transition=True):
    w, F = damper_curve(p)
    line, = ax.plot(w, F, style, label=label, color=color)
    if mark_transition:
        for wt in damper_transition(p):
            if abs(wt) <= VELOCITY_RANGE_M_S:
                ax.plot([wt], [forces.damper_force(wt, *p.damper_arguments())], "o", color=line.get_color(), ms=5)


def _draw_friction(ax, p, label, style, color=None):
    u, F = friction_loop(p)
    ax.plot(u * 1e3, F, style, label=label, color=color)


def _label_axes(ax, kind: str):
    if kind == "spring":
        ax.set(xlabel="deflection u (mm)", ylabel="spring force F_k (N)", title="helical spring")
    elif kind == "damper":
        ax.set(xlabel="relative velocity w (m/s)", ylabel="damper force F_c (N)",
               title="throttle damper (o: laminar-turbulent transition)")
    elif kind == "friction":
        ax.set(xlabel="deflection u (mm)", ylabel="friction force F_f (N)",
               title=f"friction, sine {FRICTION_LOOP_AMPLITUDE_M * 1e3:g} mm, 1 Hz")
    elif kind == "buffer":
        ax.set(xlabel="deflection u (mm)", ylabel="force (N)", title="end-stop buffer")


def _draw_buffer(ax, p):
    u, F_b = buffer_curve(p)
    _, F_k = spring_curve(p, u)
    ax.plot(u * 1e3, F_b, "-", label="buffer F_b")
    ax.plot(u * 1e3, F_b + F_k, "--", label="spring + buffer")
    for x, name, height in ((p.q_C, "q_C", 0.9), (p.q_T, "q_T", 0.8)):
        for s in (-1, 1):
            ax.axvline(s * x * 1e3, color="grey", lw=0.8, ls=":")
        ax.text(x * 1e3, height, f" {name}", transform=ax.get_xaxis_transform(), fontsize=9, color="grey")
    ax.legend()


def _design_label(p: Parameters) -> str:
    d = p.design
    return (f"d_s={d['d_s'] * 1e3:.2f} mm, d_o={d['d_o'] * 1e3:.2f} mm, "
            f"l_o={d['l_o'] * 1e3:.1f} mm, δ_f={d['delta_f']:.2f}")


def configuration_axes(axes, parameters_list: Sequence[Parameters], labels: Sequence[str]) -> None:
    """Draw spring, damper and friction characteristics of several configurations on 3 axes."""
    for i, (p, label) in enumerate(zip(parameters_list, labels)):
        style = LINE_STYLES[i % len(LINE_STYLES)]
        color = f"C{i}"
        ax_s, ax_d, ax_f = axes
        u, F = spring_curve(p)
        ax_s.plot(u * 1e3, F, style, color=color, label=label)
        _draw_damper(ax_d, p, label, style, color=color)
        _draw_friction(ax_f, p, label, style, color=color)
    for ax, kind in zip(axes, ("spring", "damper", "friction")):
        _label_axes(ax, kind)
        ax.legend(loc="best", fontsize="small")


@_styled
def force_characteristics(parameters_list, folder, fmt: str = "png", labels: Sequence[str] | None = None,
                          sweep: bool = True, bounds: DesignBounds | None = None) -> list[Path]:
    """Force-characteristic figures, all drawn by the laws of `seatrig.forces`.

    - `force_characteristics.<fmt>`: the configurations of `parameters_list` (a Parameters
      or a list of them) overlaid: spring force vs deflection, damper force vs velocity (both
      flow directions, the laminar-turbulent transition marked), friction loop, buffer.
    - with `sweep`, `design_variables.<fmt>` (the paper's Fig. 2): around the first
      configuration, the spring for several d_s, the damper for several d_o and for several
      l_o, the friction loop for several delta_f (values spread over `bounds`), and the buffer.
    Returns the paths written.
    """
    if isinstance(parameters_list, Parameters):
        parameters_list = [parameters_list]
    parameters_list = list(parameters_list)
    if not parameters_list:
        raise SeatrigError("force_characteristics needs at least one parameter set")
    labels = list(labels) if labels is not None else [_design_label(p) for p in parameters_list]
    if len(labels) != len(parameters_list):
        raise SeatrigError(f"{len(labels)} labels given for {len(parameters_list)} configurations")
    check_output(folder, fmt)
    written = []
    fig, axes = _figure(WIDE_SIZE, 2, 2)
    configuration_axes([axes[0, 0], axes[0, 1], axes[1, 0]], parameters_list, labels)
    _label_axes(axes[1, 1], "buffer")
    _draw_buffer(axes[1, 1], parameters_list[0])
    written.append(save(fig, _target(folder, "force_characteristics", fmt)))
    if sweep:
        written.append(design_variable_figure(parameters_list[0], _target(folder, "design_variables", fmt),
                                              bounds or DesignBounds()))
    return written


@_styled
def design_variable_figure(base: Parameters, path, bounds: DesignBounds = DesignBounds()) -> Path:
    """The paper's Fig. 2: each design variable swept over its bounds around `base`."""
    fig, axes = _figure((15.0, 8.0), 2, 3)
    panels = (("d_s", axes[0, 0], "spring", 1e3, "mm"), ("d_o", axes[0, 1], "damper", 1e3, "mm"),
              ("l_o", axes[0, 2], "damper", 1e3, "mm"), ("delta_f", axes[1, 0], "friction", 1.0, ""))
    for name, ax, kind, scale, unit in panels:
        values = np.linspace(bounds.lower[name], bounds.upper[name], SWEEP_VALUES)
        for i, value in enumerate(values):
            p = base.with_design(**{name: float(value)})
            label = f"{name} = {value * scale:.3g} {unit}".strip()
            style = LINE_STYLES[i % len(LINE_STYLES)]
            if kind == "spring":
                _draw_spring(ax, p, label, style)
            elif kind == "damper":
                _draw_damper(ax, p, label, style, color=f"C{i}")
            else:
                _draw_friction(ax, p, label, style, color=f"C{i}")
        _label_axes(ax, kind)
        ax.set_title(f"{ax.get_title()}: {name} varied")
        ax.legend()
    _label_axes(axes[1, 1], "buffer")
    _draw_buffer(axes[1, 1], base)
    ax = axes[1, 2]  # Reynolds number vs velocity: where the transition sits
    w = np.geomspace(1e-3, VELOCITY_RANGE_M_S, 300)
    for i, value in enumerate(np.linspace(bounds.lower["l_o"], bounds.upper["l_o"], SWEEP_VALUES)):
        p = base.with_design(l_o=float(value))
        zeta_lam = 64 * p.l_o / (np.maximum(forces.evaluate(forces.reynolds_number, w, p.d_o, p.A_A, p.A_B, p.nu),
                                            1e-12) * p.d_o)
        ax.plot(w, np.maximum(zeta_lam, p.zeta_turbulent), LINE_STYLES[i % 4], label=f"l_o = {value * 1e3:.3g} mm")
    ax.set(xlabel="relative velocity w (m/s)", ylabel="loss coefficient ζ (-)", xscale="log", yscale="log",
           title="loss coefficient, side B (laminar → turbulent)")
    ax.legend()
    return save(fig, path)


# --- responses of a simulation ----------------------------------------------------------------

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
def design_comparison_figures(results: Sequence, labels: Sequence[str], folder, fmt: str = "png") -> list[Path]:
    """`seatrig compare`'s figures of several designs on one floor, one colour (and line
    style) per design, the legend by `labels`:

    - `compare_transmissibility.<fmt>`: |H1| seat / floor where the floor is excited, with W_d;
    - `compare_psd.<fmt>`: the seat-frame acceleration PSDs and the floor's;
    - `compare_forces.<fmt>`: the force characteristics by the simulation's laws: spring plus
      buffer force against deflection (each design's ±q_C, ±q_T marked), damper force against
      relative velocity (the laminar-turbulent transition marked), the friction loop.
    Returns the paths written.
    """
    results, labels = list(results), list(labels)
    if len(results) != len(labels) or not results:
        raise SeatrigError(f"{len(labels)} labels given for {len(results)} designs")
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
        _draw_friction(ax_f, p, label, style, color=color)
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


# --- Pareto study (paper Fig. 4) ------------------------------------------------------------

#: The fraction of the transmissibility panel's height kept free of curves at its top, for the legend.
TRANSMISSIBILITY_LEGEND_BAND = 0.4
#: The fraction of the front panel's height kept free of data at its bottom, for the legend.
FRONT_LEGEND_BAND = 0.28


def selected_indices(count: int) -> list[int]:
    """0-based indices of the points 1, u/2 and u of u points (the paper shows 1, 5, 10)."""
    if count < 1:
        return []
    return sorted({0, max(0, math.ceil(count / 2) - 1), count - 1})


def pareto_points(pareto: dict) -> list[dict]:
    """The feasible points of a Pareto result dict, ordered stiff to soft (by travel limit)."""
    points = [pt for pt in pareto.get("points", []) if pt.get("feasible", True)]
    return sorted(points, key=lambda pt: (pt.get("travel_limit") or pt["travel"], pt["travel"]))


def _nominal(pareto: dict) -> dict | None:
    nominal = pareto.get("nominal")
    if nominal is None:
        for pt in pareto.get("points", []):
            if pt.get("nominal"):
                return pt["nominal"]
    return nominal


@_styled
def pareto_figures(pareto: dict, parameters: Parameters, excitation, folder, fmt: str = "png",
                   timestep: float | None = None) -> list[Path]:
    """The paper's Fig. 4 from a Pareto result dict (`ParetoResult.to_dict()`).

    (a) the front, TFE (or the VDV ratio for a `criterion` "vdv" study) vs travel, the nominal design marked and the first, middle and last kept
    points labelled with the study's numbers (`point`, as in pareto.csv);
    (b-d) spring, damper and friction characteristics of those three points and of the
    conventional seat (`parameters`, unless its evaluation failed); (e-f) their
    seat-acceleration PSDs and transmissibilities, simulated here on `excitation` (with
    `timestep`, else the study's recorded `timestep`, else the default step).
    Writes `pareto_front.<fmt>` and `pareto.<fmt>`, and `pareto_hypervolume.<fmt>` (the front's
    HV after n evaluations) when the study has one; returns the paths.
    """
    from .simulation import DEFAULT_TIMESTEP_S, simulate

    check_output(folder, fmt)
    points = pareto_points(pareto)
    if not points:
        raise SeatrigError("the Pareto result has no feasible point to draw")
    chosen = [(i, points[i]) for i in selected_indices(len(points))]
    configs = [parameters.with_design(**pt["design"]) for _, pt in chosen]
    labels = [f"point {pt.get('point', i + 1)}" for i, pt in chosen]  # the study's numbering, as in pareto.csv
    nominal = _nominal(pareto)
    written = []

    # the front is drawn in the criterion the study minimised (--criterion tfe|vdv)
    key, name = ("vdv_ratio", "VDV ratio seat/floor") if pareto.get("criterion") == "vdv" else ("tfe", "TFE")

    def front(ax):
        archive = [r for r in pareto.get("front") or [] if r.get(key) is not None]
        if archive:  # every non-dominated evaluation of the study, as a staircase
            ax.step([r["travel"] * 1e3 for r in archive], [r[key] for r in archive], where="post", color="0.6",
                    lw=1.0, label=f"front ({len(archive)} non-dominated)")
        travel = np.array([pt["travel"] for pt in points]) * 1e3
        value = np.array([pt[key] for pt in points])
        ax.plot(travel, value, "o-", color="C0", label="named points (one per limit)")
        for i, pt in chosen:
            ax.annotate(str(pt.get("point", i + 1)), (pt["travel"] * 1e3, pt[key]), textcoords="offset points",
                        xytext=(6, 4))
        if nominal and nominal.get(key) is not None:  # a failed nominal evaluation has nothing to draw
            ax.plot([nominal["travel"] * 1e3], [nominal[key]], "s", color="C3", ms=8,
                    label=f"conventional: {parameters.seat_name}")
        ax.set(xlabel="suspension travel s_tx (mm)", ylabel=f"{name} (-)", title="(a) Pareto front")
        # A band kept empty below the data holds the legend: in any fixed corner, or where
        # matplotlib found room, it covered a point or the conventional seat on some fronts.
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo - FRONT_LEGEND_BAND * (hi - lo) / (1 - FRONT_LEGEND_BAND), hi)
        ax.legend(loc="lower left", fontsize="small")

    fig, ax = _figure()
    front(ax)
    written.append(save(fig, _target(folder, "pareto_front", fmt)))

    step = timestep or pareto.get("timestep") or DEFAULT_TIMESTEP_S  # the study's own step by default
    if nominal and nominal.get(key) is not None:  # the conventional seat beside the points, in (a)'s colour C3
        configs.append(parameters)
        labels.append(f"conventional ({parameters.seat_name})")
    results = [simulate(p, excitation, timestep=step) for p in configs]
    fig, axes = _figure((15.0, 9.0), 2, 3)
    front(axes[0, 0])
    configuration_axes([axes[0, 1], axes[0, 2], axes[1, 0]], configs, labels)
    for ax, letter in zip((axes[0, 1], axes[0, 2], axes[1, 0]), "bcd"):
        ax.set_title(f"({letter}) {ax.get_title()}")
    _spectrum_axes(axes[1, 1], results, labels)
    axes[1, 1].set_title("(e) power spectral density")
    _transmissibility_axes(axes[1, 2], results, labels)
    axes[1, 2].set_title("(f) transmissibility")
    written.append(save(fig, _target(folder, "pareto", fmt)))
    if (pareto.get("hypervolume") or {}).get("attainment"):
        written.append(attainment_figure(pareto, _target(folder, "pareto_hypervolume", fmt)))
    return written


# --- virtual laboratory (paper Fig. 5) --------------------------------------------------------

#: Line styles of the force laws drawn beside the lab curves (black; one per design).
LAW_STYLES = ("-", "--")


@_styled
def lab_figure(lab_results: Sequence, path, labels: Sequence[str] | None = None) -> Path:
    """The paper's Fig. 5 from `seatrig.lab.LabResult`s: measured force-deflection of the
    suspension (a), force-velocity of the damper (b) and the friction loop (c), each beside
    the force law of the same design (thin black line)."""
    labels = list(labels) if labels is not None else [r.label for r in lab_results]
    fig, axes = _figure((15.0, 5.0), 1, 3)
    for i, (r, label) in enumerate(zip(lab_results, labels)):
        color, p = f"C{i}", r.parameters
        c = r.curves["force_deflection"]
        axes[0].plot(c["u"] * 1e3, c["force"], LINE_STYLES[i % 4], color=color, lw=1.0,
                     label=f"{label}: lab, k = {r.figures['spring_rate']:.0f} N/m")
        u, F = spring_curve(p)
        axes[0].plot(u * 1e3, F, color="k", ls=LAW_STYLES[i % 2], lw=0.7, label=f"{label}: spring law")
        for j, name in enumerate(r.damper_tests):
            c = r.curves[name]
            axes[1].plot(c["w"], c["force"], "o", ms=2.5, mew=0, alpha=0.6, color=color,
                         label=f"{label}: lab" if j == 0 else None)
        w_peak = max(np.max(np.abs(r.curves[n]["w"])) for n in r.damper_tests)
        w, F = damper_curve(p, np.linspace(-w_peak, w_peak, 400))
        # the law in black over the lab points: one colour for both hid the points under the line
        axes[1].plot(w, F, color="k", ls=LAW_STYLES[i % 2], lw=0.8, label=f"{label}: law")
        c = r.curves["friction"]
        axes[2].plot(c["u"] * 1e3, c["friction"], LINE_STYLES[i % 4], color=color,
                     label=f"{label}: sliding {r.figures['sliding_force']:.1f} N, breakaway "
                           f"{r.figures['breakaway_force']:.1f} N")
    axes[0].set(xlabel="deflection u (mm)", ylabel="suspension force (N)",
                title="(a) force-deflection, triangle 0.1 Hz")
    axes[1].set(xlabel="relative velocity w (m/s)", ylabel="damper force (N)",
                title="(b) damper force-velocity, sines")
    axes[2].set(xlabel="deflection u (mm)", ylabel="friction force (N)", title="(c) friction, triangle 1 Hz")
    for ax in axes:
        ax.legend()
    return save(fig, path)


# --- robustness (seatrig robustness) ---------------------------------------------------------

@_styled
def robustness_figures(summary: dict, folder, fmt: str = "png") -> list[Path]:
    """From `seatrig robustness`'s summary: (a) elasticities of TFE and travel to each design
    variable with their uncertainty, (b-c) Monte Carlo histograms of TFE and travel (mm) with
    the nominal value and the travel limit."""
    sens, mc = summary["sensitivities"], summary["monte_carlo"]
    fig, axes = _figure((15.0, 4.8), 1, 3)
    names = list(sens["variables"])
    for k, (criterion, base) in enumerate((("tfe", sens["tfe"]), ("travel", sens["travel"]))):
        el = [sens["variables"][n][criterion] for n in names]
        values = [e["elasticity"] if e else np.nan for e in el]
        errors = [e["uncertainty"] * abs(sens["design"][n]) / base if e and base else 0.0 for e, n in zip(el, names)]
        axes[0].bar(np.arange(len(names)) + (k - 0.5) * 0.38, values, 0.38, yerr=errors, capsize=3,
                    label="TFE" if criterion == "tfe" else "travel s_tx")
    axes[0].set_xticks(np.arange(len(names)), names)
    axes[0].axhline(0.0, color="k", lw=0.6)
    axes[0].set(ylabel="elasticity (x/f) df/dx (-)", title="(a) local sensitivities")
    axes[0].legend()
    values = [v for v in mc["values"] if v["tfe"] is not None]
    tfe = np.array([v["tfe"] for v in values])
    travel = np.array([v["travel"] for v in values]) * 1e3
    axes[1].hist(tfe, bins="auto", color="C0", alpha=0.8)
    axes[1].axvline(sens["tfe"], color="k", ls="--", label="design")
    axes[1].set(xlabel="TFE (-)", ylabel="samples", title=f"(b) TFE under tolerances ({len(values)} samples)")
    axes[2].hist(travel, bins="auto", color="C1", alpha=0.8)
    axes[2].axvline(sens["travel"] * 1e3, color="k", ls="--", label="design")
    if mc.get("travel_limit") is not None:
        p = mc["p_exceed"]
        axes[2].axvline(mc["travel_limit"] * 1e3, color="C3",
                        label=f"limit: P(exceed) = {p['estimate']:.3f} [{p['ci95'][0]:.3f}, {p['ci95'][1]:.3f}]")
    axes[2].set(xlabel="suspension travel s_tx (mm)", ylabel="samples", title="(c) travel under tolerances")
    for ax in axes[1:]:
        ax.legend()
    return [save(fig, _target(folder, "robustness", fmt))]


# --- assess: measured records (matplotlib.figure.Figure: no pyplot state) -------------------

@_styled
def assessment_figures(floor, seat, folder, fmt: str = "png") -> tuple[list[Path], list[str]]:
    """Figures of `seatrig assess` from `seatrig.exposure.RecordEvaluation`s (`floor` may be None):
    the W_d-weighted time histories with the running RMS (tau = 1 s) and the MTVV marked, the
    PSDs of the weighted records, and the H1 transmissibility seat/floor of the weighted
    records (when both are given at one rate and length). Returns (paths, notes)."""
    from . import criteria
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


# --- identification (seatrig identify) -------------------------------------------------------

@_styled
def identification_figure(fit, path) -> Path:
    """Measured against fitted, in the style of the paper's Fig. 5, from a
    `seatrig.identification.SuspensionFit`: (a) force-deflection of the spring records,
    (b) damper force-velocity of the damper records with the fitted law, (c) the friction
    loop of the friction records (force less the fitted spring, buffer and damper).
    """
    from .identification.suspension import model_force

    fig, axes = _figure((15.0, 5.0), 1, 3)
    values = fit.values
    kinds = {"spring": axes[0], "damper": axes[1], "friction": axes[2]}
    drawn = {k: False for k in kinds}
    for i, r in enumerate(fit.records):
        ax, color, name = kinds[r.kind], f"C{i % 10}", Path(r.name).name
        model = model_force(r, values, fit.base)
        if r.kind == "spring":
            ax.plot(r.u * 1e3, r.F, ".", ms=1.0, color=color, alpha=0.5, label=f"{name}: measured")
            ax.plot(r.u_smooth * 1e3, model, "-", lw=0.9, color="k", label="fitted" if not drawn["spring"] else None)
        elif r.kind == "damper":
            ax.plot(r.w, r.F, ".", ms=1.5, color=color, alpha=0.6, label=f"{name}: measured")
        else:
            others = model_force(r, values, fit.base, parts=("spring", "buffer", "damper"))
            ax.plot(r.u * 1e3, r.F - others, ".", ms=1.5, color=color, alpha=0.6, label=f"{name}: measured")
            ax.plot(r.u_smooth * 1e3, model - others, "-", lw=0.9, color="k",
                    label="fitted" if not drawn["friction"] else None)
        drawn[r.kind] = True
    if drawn["damper"]:
        w_peak = max(float(np.max(np.abs(r.w))) for r in fit.records if r.kind == "damper")
        w = np.linspace(-w_peak, w_peak, 400)
        args = fit.base.damper_arguments(d_o=values["d_o"], l_o=values["l_o"])
        axes[1].plot(w, forces.evaluate(forces.damper_force, w, *args), "-", lw=0.9, color="k", label="fitted law")
    axes[0].set(xlabel="deflection u (mm)", ylabel="force (N)", title="(a) force-deflection")
    axes[1].set(xlabel="relative velocity w (m/s)", ylabel="damper force (N)", title="(b) damper force-velocity")
    axes[2].set(xlabel="deflection u (mm)", ylabel="friction force (N)", title="(c) friction loop")
    for kind, ax in kinds.items():
        if drawn[kind]:
            ax.legend(loc="best")
        else:
            ax.text(0.5, 0.5, f"no {kind} record", ha="center", va="center", transform=ax.transAxes)
    return save(fig, path)


@_styled
def front_quality_figure(report: dict, path) -> Path:
    """scripts/front_quality.py's curves: for each excitation, HV (as a fraction of the
    best-known front's) against evaluations and against wall time, one line per run, one
    colour per configuration; the 99.5 % target line and 800 evaluations / 60 s marked. A run
    that was resumed has no wall-time curve (its clock covers only its last part)."""
    names = list(report["excitations"])
    fig, axes = _figure((13.0, 4.6 * len(names)), len(names), 2, squeeze=False)
    for row, name in zip(axes, names):
        data = report["excitations"][name]
        configs = list(data["summary"])
        for run in data["runs"]:
            colour = f"C{configs.index(run['name']) % 10}"
            first = run["seed"] == min(r["seed"] for r in data["runs"] if r["name"] == run["name"])
            # a resumed run's clock covers only its last part: no wall-time curve for it
            panels = [(row[0], run["curve_evaluations"])] + ([] if run.get("resumed") else [(row[1], run["curve_wall_s"])])
            for ax, curve in panels:
                x = [c[0] for c in curve]
                y = [100 * c[1] for c in curve]
                ax.plot(x, y, color=colour, lw=1.2, alpha=0.85, label=run["name"] if first else None)
                ax.plot(x[-1:], y[-1:], "o", color=colour, ms=4)
        for ax, xlabel, mark in ((row[0], "evaluations", 800), (row[1], "wall time (s)", 60)):
            ax.axhline(99.5, color="k", lw=0.8, ls="--")
            ax.axvline(mark, color="k", lw=0.8, ls=":")
            ax.set(xlabel=xlabel, ylabel="HV / best-known HV (%)", ylim=(90, 100.2),
                   title=f"{name} excitation: HV against {xlabel}")
        row[0].legend(fontsize=8, loc="lower right")
    return save(fig, path)


@_styled
def attainment_figure(pareto: dict, path) -> Path:
    """HV of the study's front after n evaluations (`hypervolume.attainment` of a Pareto
    result dict), with the final value marked: how quickly the search reached its front."""
    hv = pareto.get("hypervolume")
    if not hv or not hv.get("attainment"):
        raise SeatrigError("the Pareto result has no hypervolume (the nominal design failed: no reference point)")
    n = [a[0] for a in hv["attainment"]]
    value = [a[1] for a in hv["attainment"]]
    fig, ax = _figure()
    ax.plot(n, value, color="C0")
    ax.axhline(hv["value"], color="0.5", lw=0.8, ls="--", label=f"final HV {hv['value']:.4g} {hv['units']}")
    ref = hv["reference_point"]
    name = "VDV ratio" if pareto.get("criterion") == "vdv" else "TFE"
    ax.set(xlabel="evaluations", ylabel=f"hypervolume ({hv['units']})",
           title=f"front's HV after n evaluations (reference: travel {ref['travel'] * 1e3:.2f} mm, "
                 f"{name} {ref.get('vdv_ratio' if name != 'TFE' else 'tfe'):.4f})")
    ax.legend(loc="lower right")
    return save(fig, path)
