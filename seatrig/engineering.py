"""The engineering figures a seat's parameters stand for: the spring rate, the damper force
at a test velocity and the friction forces, in the SI units a seat engineer reads off a data
sheet or a test bench, beside the wire and orifice diameters the optimiser varies.

`engineering_figures(p)` gives, under these keys:

- `spring_rate_N_per_m`: the helical spring's rate G d_s^4 / (8 D_s^3 n) (docs/model.md §3);
- `damper_force_N_at_-0.1_m_per_s` and `damper_force_N_at_+0.1_m_per_s`: the throttle
  damper's force at the relative velocity w = -0.1 and +0.1 m/s, by the law the simulation
  applies (`forces.damper_force`, §5), signed like every suspension force (positive when it
  resists +w), so the first is negative; side A (w < 0) and side B (w > 0) differ;
- `breakaway_friction_force_N`: the static threshold a stuck guide breaks away at,
  delta_f F_fs, or F_fs when `delta_f_scales_static` is false (the Karnopp window, §6);
- `sliding_friction_force_N`: the steady sliding friction delta_f k_f / (beta_f + gamma_f)
  with k_f = a_f (m1 + m2 + m3) + b_f (§6; `Parameters.sliding_friction_force`).
"""

from __future__ import annotations

from . import forces
from .parameters import Parameters

#: The relative velocity (m/s) at which the damper force is quoted, each way: inside the
#: band of a seat's relative velocities and, at nominal values, near the laminar-turbulent
#: transition (w_t ~ 0.10 m/s on side B, docs/model.md §5).
DAMPER_TEST_VELOCITY_M_S = 0.1

SPRING_RATE = "spring_rate_N_per_m"
DAMPER_FORCE_NEGATIVE = f"damper_force_N_at_-{DAMPER_TEST_VELOCITY_M_S:g}_m_per_s"
DAMPER_FORCE_POSITIVE = f"damper_force_N_at_+{DAMPER_TEST_VELOCITY_M_S:g}_m_per_s"
BREAKAWAY_FRICTION = "breakaway_friction_force_N"
SLIDING_FRICTION = "sliding_friction_force_N"
#: The vertical seat's spring preload (`seatrig.vertical.engineering`), named here beside the others.
PRELOAD = "preload_N"
#: Every key of `engineering_figures`, in the order they are printed.
KEYS = (SPRING_RATE, DAMPER_FORCE_NEGATIVE, DAMPER_FORCE_POSITIVE, BREAKAWAY_FRICTION, SLIDING_FRICTION)


def breakaway_friction_force(p: Parameters) -> float:
    """The static friction threshold (N) of the Karnopp window, as `forces.friction_force`
    applies it: delta_f F_fs, or F_fs when delta_f does not scale the static force."""
    return p.delta_f * p.F_fs if p.delta_f_scales_static else p.F_fs


def damper_force(p: Parameters, w: float) -> float:
    """The throttle damper force (N) of `p` at relative velocity `w` (m/s), by the simulation's law."""
    return forces.damper_force(float(w), *p.damper_arguments())


def engineering_figures(p: Parameters) -> dict[str, float]:
    """The spring rate (N/m), the damper force (N) at -/+ DAMPER_TEST_VELOCITY_M_S and the
    breakaway and sliding friction forces (N) of `p` (keys: `KEYS`; module docstring)."""
    return {SPRING_RATE: p.spring_rate,
            DAMPER_FORCE_NEGATIVE: damper_force(p, -DAMPER_TEST_VELOCITY_M_S),
            DAMPER_FORCE_POSITIVE: damper_force(p, DAMPER_TEST_VELOCITY_M_S),
            BREAKAWAY_FRICTION: breakaway_friction_force(p),
            SLIDING_FRICTION: p.sliding_friction_force}


def format_engineering(fig: dict[str, float]) -> str:
    """`engineering_figures` on one line, e.g. 'spring 4959 N/m; damper -161.9 N at -0.1 m/s,
    +131.1 N at +0.1 m/s; friction breakaway 150.0 N, sliding 90.3 N'; the vertical seat's
    (`vertical.engineering`) with its preload and without the sliding force it does not have:
    'spring 10000 N/m, preload 883.5 N; damper ...; friction breakaway 45.0 N'."""
    v = DAMPER_TEST_VELOCITY_M_S
    preload = f", preload {fig[PRELOAD]:.1f} N" if PRELOAD in fig else ""
    sliding = f", sliding {fig[SLIDING_FRICTION]:.1f} N" if SLIDING_FRICTION in fig else ""
    return (f"spring {fig[SPRING_RATE]:.0f} N/m{preload}; damper {fig[DAMPER_FORCE_NEGATIVE]:+.1f} N at -{v:g} m/s, "
            f"{fig[DAMPER_FORCE_POSITIVE]:+.1f} N at +{v:g} m/s; friction breakaway {fig[BREAKAWAY_FRICTION]:.1f} N"
            f"{sliding}")
