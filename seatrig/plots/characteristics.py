"""Force characteristics, each the force the rig applies: the spring, buffer and damper curves
by the very functions of `seatrig.forces` that the simulation kernel calls, the friction loop
(path-dependent) from the rig itself, run as the virtual lab's test machine; and the paper's
Fig. 2, the design variables swept over their bounds."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import forces, lab
from ..errors import SeatrigError
from ..parameters import DesignBounds, Parameters
from .canvas import LINE_STYLES, WIDE_SIZE, _figure, _styled, _target, check_output, save

#: Deflection range of the spring and buffer characteristics (m).
DEFLECTION_RANGE_M = 15e-3
#: Velocity range of the damper characteristics (m/s).
VELOCITY_RANGE_M_S = 0.3
#: Friction loops: amplitude (m) and frequency (Hz) of the sine of deflection, the lab's friction test's.
FRICTION_LOOP_AMPLITUDE_M = lab.FRICTION_TEST_AMPLITUDE_M
FRICTION_LOOP_FREQUENCY_HZ = lab.FRICTION_TEST_FREQUENCY_HZ
#: Values per design variable in the design-variable sweep (paper Fig. 2).
SWEEP_VALUES = 5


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


def friction_loop_designs(parameters_list, sweep: bool = True, bounds: DesignBounds | None = None) -> list[Parameters]:
    """The parameter sets whose friction loops `force_characteristics` draws, in the order it
    takes them: each configuration of `parameters_list`, then (with `sweep`) the SWEEP_VALUES
    values of delta_f over `bounds` around the first. The loops are simulations
    (`seatrig.lab.friction_loops`): the caller runs them, the figure draws them."""
    parameters_list = [parameters_list] if isinstance(parameters_list, Parameters) else list(parameters_list)
    designs = list(parameters_list)
    if sweep and parameters_list:
        bounds = bounds or DesignBounds()
        designs += [parameters_list[0].with_design(delta_f=float(v))
                    for v in np.linspace(bounds.lower["delta_f"], bounds.upper["delta_f"], SWEEP_VALUES)]
    return designs


def _draw_spring(ax, p, label, style):
    u, F = spring_curve(p)
    ax.plot(u * 1e3, F, style, label=label)


def _draw_damper(ax, p, label, style, color=None, mark_transition=True):
    """The damper's force at the seat of `p` (either seat model's: `seats.seat_figures`), its
    laminar-turbulent transitions marked."""
    from .seats import seat_figures
    seat = seat_figures(p)
    w, F = seat.damper_curve(p)
    line, = ax.plot(w, F, style, label=label, color=color)
    if mark_transition:
        for wt, Ft in seat.damper_transitions(p):
            ax.plot([wt], [Ft], "o", color=line.get_color(), ms=5)


def _draw_friction(ax, loop, label, style, color=None):
    """A friction loop (u in m, F_f in N), as `seatrig.lab.friction_loop` gives it."""
    u, F = loop
    ax.plot(u * 1e3, F, style, label=label, color=color)


def _label_axes(ax, kind: str, seat=None):
    """Labels and title of a characteristic's panel (`seat`: its model's `seats.SeatFigures`,
    the horizontal seat's by default)."""
    if kind == "spring":
        ax.set(xlabel="deflection u (mm)", ylabel="spring force F_k (N)", title="helical spring")
    elif kind == "damper":
        from .seats import HORIZONTAL
        ax.set(xlabel="relative velocity w (m/s)", ylabel="damper force F_c (N)",
               title=(seat or HORIZONTAL).damper_title)
    elif kind == "friction":
        ax.set(xlabel="deflection u (mm)", ylabel="friction force F_f (N)",
               title=f"friction on the rig, sine {FRICTION_LOOP_AMPLITUDE_M * 1e3:g} mm, {FRICTION_LOOP_FREQUENCY_HZ:g} Hz")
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


def configuration_axes(axes, parameters_list: Sequence[Parameters], labels: Sequence[str], friction_loops) -> None:
    """Draw spring, damper and friction characteristics of several configurations on 3 axes
    (`friction_loops`: each configuration's, `seatrig.lab.friction_loop`)."""
    for i, (p, label, loop) in enumerate(zip(parameters_list, labels, friction_loops)):
        style = LINE_STYLES[i % len(LINE_STYLES)]
        color = f"C{i}"
        ax_s, ax_d, ax_f = axes
        u, F = spring_curve(p)
        ax_s.plot(u * 1e3, F, style, color=color, label=label)
        _draw_damper(ax_d, p, label, style, color=color)
        _draw_friction(ax_f, loop, label, style, color=color)
    for ax, kind in zip(axes, ("spring", "damper", "friction")):
        _label_axes(ax, kind)
        ax.legend(loc="best", fontsize="small")


@_styled
def force_characteristics(parameters_list, folder, fmt: str = "png", labels: Sequence[str] | None = None,
                          sweep: bool = True, bounds: DesignBounds | None = None, *, friction_loops) -> list[Path]:
    """Force-characteristic figures: the spring, damper and buffer drawn by the laws of
    `seatrig.forces`, the friction loops as the rig's simulation gave them (`friction_loops`:
    `seatrig.lab.friction_loops` of `friction_loop_designs(parameters_list, sweep, bounds)`,
    in that order).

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
    friction_loops = list(friction_loops)
    expected = len(friction_loop_designs(parameters_list, sweep, bounds))
    if len(friction_loops) != expected:
        raise SeatrigError(f"force_characteristics draws the friction loops of friction_loop_designs(): "
                           f"{expected} expected, {len(friction_loops)} given")
    check_output(folder, fmt)
    written = []
    fig, axes = _figure(WIDE_SIZE, 2, 2)
    own = friction_loops[:len(parameters_list)]
    configuration_axes([axes[0, 0], axes[0, 1], axes[1, 0]], parameters_list, labels, own)
    _label_axes(axes[1, 1], "buffer")
    _draw_buffer(axes[1, 1], parameters_list[0])
    written.append(save(fig, _target(folder, "force_characteristics", fmt)))
    if sweep:
        written.append(design_variable_figure(parameters_list[0], _target(folder, "design_variables", fmt),
                                              bounds or DesignBounds(),
                                              friction_loops=friction_loops[len(parameters_list):]))
    return written


@_styled
def design_variable_figure(base: Parameters, path, bounds: DesignBounds = DesignBounds(), *,
                           friction_loops) -> Path:
    """The paper's Fig. 2: each design variable swept over its bounds around `base`
    (`friction_loops`: the rig's loops of the SWEEP_VALUES delta_f values, in the order of
    `friction_loop_designs(base, True, bounds)[1:]`)."""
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
                _draw_friction(ax, friction_loops[i], label, style, color=f"C{i}")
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
