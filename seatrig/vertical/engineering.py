"""The vertical seat's engineering figures and force characteristics (docs/model.md §17), by
the laws its simulation applies (`seatrig.forces`, with the values
`vertical.simulation.kernel_parameters` gives them), for a seat and the occupant on it (the
weight adjustment sets the spring's preload to the supported weight).

`engineering_figures(p, occupant)` gives, under these keys:

- `spring_rate_N_per_m`: the spring's rate at mid-stroke with the occupant on it
  (`VerticalParameters.mid_stroke_rate`: `spring_rate` for the coil, n p0 A^2 / V0 for the
  levelled air spring);
- `preload_N`: the spring's push at mid-stroke that carries the seat and its occupant,
  (m_frame + M) g (`VerticalParameters.preload`);
- `damper_force_N_at_-0.1_m_per_s`, `damper_force_N_at_+0.1_m_per_s`: the mounted damper's
  force at the seat's relative velocity w = -0.1 and +0.1 m/s (`forces.mounted_damper_force`),
  signed like every suspension force (positive when it resists +w);
- `breakaway_friction_force_N`: the static threshold a stuck guide breaks away at, the force
  `forces.friction_force` holds it with when pushed beyond any threshold (delta_f F_fs: delta_f
  scales the static force on the vertical seat, docs/model.md §6).

The keys the horizontal seat shares (`seatrig.engineering`) mean the same there.
"""

from __future__ import annotations

import math

import numpy as np

from .. import forces
from ..engineering import (BREAKAWAY_FRICTION, DAMPER_FORCE_NEGATIVE, DAMPER_FORCE_POSITIVE,
                           DAMPER_TEST_VELOCITY_M_S, PRELOAD, SPRING_RATE)
from .occupants import Occupant
from .parameters import VerticalParameters

#: Every key of `engineering_figures`, in the order they are shown.
KEYS = (SPRING_RATE, PRELOAD, DAMPER_FORCE_NEGATIVE, DAMPER_FORCE_POSITIVE, BREAKAWAY_FRICTION)
#: The force characteristics' ranges: the deflection over this multiple of q_T each way (the
#: free travel, the buffer and its cubic term), the relative velocity over +/- this (m/s).
DEFLECTION_SPAN_OF_Q_T = 1.2
VELOCITY_RANGE_M_S = 0.3


def supported_mass(p: VerticalParameters, occupant: Occupant) -> float:
    """What the spring carries (kg): the seat frame and the whole occupant."""
    return p.m_frame + occupant.total_mass


def damper_force(p: VerticalParameters, w: float) -> float:
    """The mounted damper's force (N) at the seat's relative velocity `w` (m/s)."""
    return forces.mounted_damper_force(float(w), p.mounting_ratio, *p.damper_arguments())


def breakaway_friction_force(p: VerticalParameters) -> float:
    """The guide's static threshold (N), as the simulation's friction law applies it (the
    vertical kernel's `friction_force(..., False, True)`: delta_f scales the static force)."""
    return forces.friction_force(0.0, math.inf, 0.0, p.delta_f, p.F_fs, p.v_s, False, True)


def engineering_figures(p: VerticalParameters, occupant: Occupant) -> dict[str, float]:
    """The figures of the module docstring (keys: `KEYS`) for seat `p` with `occupant` on it."""
    mass = supported_mass(p, occupant)
    return {SPRING_RATE: float(p.mid_stroke_rate(mass)), PRELOAD: p.preload(mass),
            DAMPER_FORCE_NEGATIVE: damper_force(p, -DAMPER_TEST_VELOCITY_M_S),
            DAMPER_FORCE_POSITIVE: damper_force(p, DAMPER_TEST_VELOCITY_M_S),
            BREAKAWAY_FRICTION: breakaway_friction_force(p)}


def spring_curve(p: VerticalParameters, occupant: Occupant, u=None):
    """(u in m, F_k in N) of the spring with its preload (the coil's or the levelled air
    spring's, by `spring_type`), over +/- DEFLECTION_SPAN_OF_Q_T q_T by default."""
    u = np.linspace(-1, 1, 481) * DEFLECTION_SPAN_OF_Q_T * p.q_T if u is None else np.asarray(u, float)
    mass = supported_mass(p, occupant)
    if p.spring_type == "air":
        return u, forces.evaluate(forces.air_spring_force, u, p.air_gauge_pressure(mass), p.air_area, p.air_volume,
                                  p.polytropic_index, p.atmosphere)
    return u, forces.evaluate(forces.preloaded_spring_force, u, p.spring_rate, p.preload(mass))


def buffer_curve(p: VerticalParameters, u):
    """(u in m, F_b in N) of the end-stop buffers at both ends of the stroke."""
    u = np.asarray(u, float)
    return u, forces.evaluate(forces.buffer_force, u, p.k_b1, p.k_b3, p.q_C, p.q_T)


def damper_curve(p: VerticalParameters, w=None):
    """(w in m/s, F_c in N) of the mounted damper at the seat, both flow directions."""
    w = np.linspace(-VELOCITY_RANGE_M_S, VELOCITY_RANGE_M_S, 1201) if w is None else np.asarray(w, float)
    return w, forces.evaluate(forces.mounted_damper_force, w, p.mounting_ratio, *p.damper_arguments())
