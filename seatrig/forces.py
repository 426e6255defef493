"""The suspension's force laws (docs/model.md §3-§6) as plain functions of their inputs.

Each force law is a scalar function compiled with numba, so the very same code runs inside
the per-step simulation kernel (`seatrig.simulation`), in the figures and lab tests, and in
the tests that check it against the specification's check numbers. Called from Python they
take and return floats. (`spring_rate`, a coefficient computed once per design, is plain
Python.) Sign convention: every force is positive when it resists positive
deflection u or positive relative velocity w.
"""

from __future__ import annotations

import math

import numpy as np

from .compiled import jit

#: The throttle damper's parameters, in the order its laws (`damper_coefficients`,
#: `damper_force`, `damper_tangent`) take them after the velocity: the one list of them
#: (`Parameters.damper_arguments` gives the values; `damper_arguments_at` reads them from a
#: kernel's parameter vector).
DAMPER_PARAMETERS = ("d_o", "l_o", "A_A", "A_B", "alpha_o", "nu", "rho", "zeta_turbulent", "zeta_extra")


def spring_rate(G: float, d_s: float, D_s: float, n: float) -> float:
    """Helical spring rate G d^4 / (8 D^3 n) in N/m for pure torsion of the coils (eq. 5;
    docs/model.md §3). G in N/m^2, wire diameter d_s and mean coil diameter D_s in m.

    The one home of the formula (`Parameters.spring_rate` calls it). Plain Python, not
    compiled: it runs once per design, and numba's x**4 rounds differently from Python's
    in the last bit, which would move every seeded result.
    """
    return G * d_s ** 4 / (8.0 * D_s ** 3 * n)


@jit
def spring_force(u: float, rate: float) -> float:
    """Spring force F_k in N at deflection u (m) for a rate in N/m."""
    return rate * u


@jit
def buffer_force(u: float, k_b1: float, k_b3: float, q_C: float, q_T: float) -> float:
    """End-stop buffer force F_b in N (eq. 6): zero in the free travel |u| <= q_C, linear
    up to q_T, linear plus cubic beyond."""
    a = abs(u)
    if a <= q_C:
        return 0.0
    f = k_b1 * (a - q_C)
    if a > q_T:
        f += k_b3 * (a - q_T) ** 3
    return f if u > 0.0 else -f


@jit
def damper_arguments_at(p, first: int):
    """The damper's arguments (DAMPER_PARAMETERS) from slots first .. first + 8 of a compiled
    kernel's parameter vector `p` (an array), as a tuple to pass on with `*`."""
    return (p[first], p[first + 1], p[first + 2], p[first + 3], p[first + 4], p[first + 5], p[first + 6],
            p[first + 7], p[first + 8])


@jit
def damper_coefficients(w_sign: float, d_o: float, l_o: float, A_A: float, A_B: float, alpha_o: float,
                        nu: float, rho: float, zeta_turbulent: float, zeta_extra: float):
    """(c_lam, k_extra, k_turb) of the throttle damper for the flow direction of w_sign.

    |F_c| = max(c_lam |w| + k_extra w^2, k_turb w^2): the laminar Hagen-Poiseuille loss
    64 l_o / (Re d_o) (+ zeta_extra) floored by the turbulent zeta_turbulent, written
    without dividing by Re, so w = 0 is regular. c_lam = 8 pi rho nu l_o A^2/(alpha^2 A_o^2).
    """
    A = A_B if w_sign > 0.0 else A_A
    A_o = math.pi * d_o * d_o / 4.0
    c_lam = 8.0 * math.pi * rho * nu * l_o * A * A / (alpha_o * alpha_o * A_o * A_o)
    dynamic = 0.5 * rho * A ** 3 / (alpha_o * alpha_o * A_o * A_o)  # rho/2 v_o^2 A per w^2
    return c_lam, dynamic * zeta_extra, dynamic * zeta_turbulent


@jit
def damper_force(w: float, d_o: float, l_o: float, A_A: float, A_B: float, alpha_o: float,
                 nu: float, rho: float, zeta_turbulent: float, zeta_extra: float) -> float:
    """Hydraulic throttle damper force F_c in N at relative velocity w (m/s), eqs. 7-10.

    w > 0 pushes oil from chamber B to A through piston area A_B, w < 0 from A to B (A_A).
    """
    if w == 0.0:
        return 0.0
    c_lam, k_extra, k_turb = damper_coefficients(w, d_o, l_o, A_A, A_B, alpha_o, nu, rho,
                                                 zeta_turbulent, zeta_extra)
    a = abs(w)
    f = max(c_lam * a + k_extra * a * a, k_turb * a * a)
    return f if w > 0.0 else -f


@jit
def damper_tangent(w: float, d_o: float, l_o: float, A_A: float, A_B: float, alpha_o: float,
                   nu: float, rho: float, zeta_turbulent: float, zeta_extra: float) -> float:
    """dF_c/dw in N s/m at w (the laminar c_lam at w = 0, on the side w approaches from +)."""
    c_lam, k_extra, k_turb = damper_coefficients(w if w != 0.0 else 1.0, d_o, l_o, A_A, A_B, alpha_o,
                                                 nu, rho, zeta_turbulent, zeta_extra)
    a = abs(w)
    if c_lam * a + k_extra * a * a >= k_turb * a * a:
        return c_lam + 2.0 * k_extra * a
    return 2.0 * k_turb * a


@jit
def reynolds_number(w: float, d_o: float, A_A: float, A_B: float, nu: float) -> float:
    """Orifice Reynolds number Re = 4 Q / (pi d_o nu) with Q = A_side |w| (eq. 10)."""
    A = A_B if w > 0.0 else A_A
    return 4.0 * A * abs(w) / (math.pi * d_o * nu)


@jit
def friction_force(w: float, F_fa: float, F_fk: float, delta_f: float, F_fs: float, v_s: float,
                   breakaway_by_velocity: bool, delta_f_scales_static: bool) -> float:
    """Karnopp friction F_f in N (eq. 11) with the Bouc-Wen kinetic force F_fk in the slip branch.

    Inside the stick window |w| <= v_s the friction balances the active force F_fa up to the
    static threshold (so the relative acceleration is zero), beyond it the breakaway force
    acts with the sign of F_fa (or of w, `breakaway_by_velocity`); outside the window the
    kinetic force delta_f F_fk acts.
    """
    if abs(w) > v_s:
        return delta_f * F_fk
    threshold = delta_f * F_fs if delta_f_scales_static else F_fs
    if abs(F_fa) <= threshold:
        return F_fa
    direction = w if breakaway_by_velocity else F_fa
    if direction > 0.0:
        return threshold
    if direction < 0.0:
        return -threshold
    return 0.0


@jit
def active_force(F_k: float, F_b: float, F_c: float, body_force: float, m1: float, floor_acc: float) -> float:
    """F_fa: all but friction that accelerates m1 relative to the floor (docs/model.md §6).

    `body_force` is k12 (q2 - q1) + c12 (q2' - q1'), the body's push on the seat frame.
    """
    return -F_k - F_b - F_c + body_force - m1 * floor_acc


@jit
def bouc_wen_rate(w: float, F_fk: float, k_f: float, beta_f: float, gamma_f: float) -> float:
    """dF_fk/dt = k_f w - beta_f |w| F_fk - gamma_f w |F_fk| in N/s (eq. 12)."""
    return k_f * w - beta_f * abs(w) * F_fk - gamma_f * w * abs(F_fk)


@jit
def _bouc_wen_forward(F0: float, s: float, k_f: float, beta_f: float, gamma_f: float) -> float:
    """Exact Bouc-Wen force after a monotone displacement s >= 0 from F0.

    Along a monotone path dF/du = k_f - beta F - gamma |F|: linear on each side of F = 0,
    so each piece is an exponential relaxation; from F0 < 0 the force first climbs through
    zero (rate beta - gamma) and then relaxes to k_f / (beta + gamma).
    """
    if F0 < 0.0:
        a2 = beta_f - gamma_f
        if a2 > 0.0:
            s0 = math.log1p(-F0 * a2 / k_f) / a2  # displacement to reach F = 0
        else:
            s0 = -F0 / k_f
        if s <= s0:
            if a2 > 0.0:
                f_inf = k_f / a2
                return F0 + (f_inf - F0) * (-math.expm1(-a2 * s))
            return F0 + k_f * s
        s -= s0
        F0 = 0.0
    a1 = beta_f + gamma_f
    f_inf = k_f / a1
    return F0 + (f_inf - F0) * (-math.expm1(-a1 * s))


@jit
def bouc_wen_step(F_fk: float, du: float, k_f: float, beta_f: float, gamma_f: float) -> float:
    """F_fk after the deflection changes by du (m), integrated exactly.

    Eq. 12 is rate independent (every term is proportional to w), so over a step in which
    w keeps its sign the state depends only on du = w dt; this is the exact solution,
    consistent with the step the rig simulation takes, for any step size.
    """
    if du >= 0.0:
        return _bouc_wen_forward(F_fk, du, k_f, beta_f, gamma_f)
    return -_bouc_wen_forward(-F_fk, -du, k_f, beta_f, gamma_f)


def evaluate(law, values, *args) -> np.ndarray:
    """Evaluate a scalar force law over an array of its first argument (for figures)."""
    values = np.asarray(values, dtype=float)
    return np.array([law(float(v), *args) for v in values.ravel()]).reshape(values.shape)


# --- the vertical seat's laws (docs/model.md §17) -------------------------------------------

@jit
def preloaded_spring_force(u: float, rate: float, preload: float) -> float:
    """Vertical suspension spring F_k in N at deflection u (m) from mid-stroke, positive
    resisting +u (extension): rate u - preload. The weight adjustment sets `preload` (N),
    the spring's upward push at mid-stroke, to the supported weight, so the occupant rests
    at u = 0 (docs/model.md §17)."""
    return rate * u - preload


@jit
def mounted_damper_force(w: float, ratio: float, d_o: float, l_o: float, A_A: float, A_B: float,
                         alpha_o: float, nu: float, rho: float, zeta_turbulent: float,
                         zeta_extra: float) -> float:
    """The throttle damper (`damper_force`) mounted with a lever ratio: the damper's rod moves
    at ratio w when the seat moves at w, and its force reaches the seat times ratio (virtual
    work), so the seat feels ratio F_c(ratio w). The same as a damper with both piston areas
    times ratio (docs/model.md §17)."""
    return ratio * damper_force(ratio * w, d_o, l_o, A_A, A_B, alpha_o, nu, rho, zeta_turbulent, zeta_extra)


@jit
def mounted_damper_tangent(w: float, ratio: float, d_o: float, l_o: float, A_A: float, A_B: float,
                           alpha_o: float, nu: float, rho: float, zeta_turbulent: float,
                           zeta_extra: float) -> float:
    """d/dw of `mounted_damper_force` in N s/m: ratio^2 dF_c/dw at ratio w."""
    return ratio * ratio * damper_tangent(ratio * w, d_o, l_o, A_A, A_B, alpha_o, nu, rho, zeta_turbulent, zeta_extra)


@jit
def air_spring_force(u: float, gauge_pressure: float, area: float, volume: float, polytropic: float,
                     atmosphere: float) -> float:
    """Air spring F_k in N at deflection u (m) from mid-stroke, positive resisting +u: the gas
    of volume V = volume + area u (m^3; extension grows it) changes polytropically from its
    mid-stroke absolute pressure p0 = gauge_pressure + atmosphere (Pa), p = p0 (volume / V)^n,
    and pushes the seat up with (p - atmosphere) area. Levelling sets gauge_pressure so that the
    push at mid-stroke carries the supported weight (docs/model.md §17). The volume is kept
    above 1 % of its mid-stroke value (the buffers stop the seat long before)."""
    v = max(volume + area * u, 0.01 * volume)
    p = (gauge_pressure + atmosphere) * (volume / v) ** polytropic
    return -(p - atmosphere) * area


@jit
def air_spring_tangent(u: float, gauge_pressure: float, area: float, volume: float, polytropic: float,
                       atmosphere: float) -> float:
    """d/du of `air_spring_force` in N/m: n p area^2 / V (the mid-stroke rate n p0 area^2 / volume)."""
    v = max(volume + area * u, 0.01 * volume)
    p = (gauge_pressure + atmosphere) * (volume / v) ** polytropic
    return polytropic * p * area * area / v
