"""Suspension identification: the force laws of `seatrig.forces` fitted to laboratory records.

Each record's measured motion (u smoothed, w = du/dt, `records.smoothed_motion`) is replayed
through the model's own laws: F = F_k + F_b + F_c + F_f for the parts the test mounted,
the Bouc-Wen state F_fk integrated exactly over the record from F_fk = 0 at its first
sample (`forces.bouc_wen_step`), and inside the stick window |w| <= v_s the breakaway force
with the sign of the drive (the sign of d2u/dt2, or of w with breakaway_sign = velocity:
a displacement-driven test always breaks away). The force residual of all records together
is minimised by `scipy.optimize.least_squares` over

    spring_rate, q_C, k_b1, k_b3             (spring records; buffer only when reached)
    d_o, l_o                                 (damper records; other constants as given)
    delta_f F_fs, delta_f k_f, beta_f + gamma_f, beta_f - gamma_f   (friction)

log-scaled (beta_f - gamma_f >= 0 linear), for the parts mounted in some record. For a
record that carries friction the samples before its first reversal and at the edges of the
stick window are left out (`fitted_samples`).

Standard errors come from the Jacobian at the optimum, cov = s^2 (J^T J)^-1 with s^2 the
residual variance, carried to derived figures (d_s, damper forces, breakaway and sliding
forces) by the delta method. A parameter whose relative standard error exceeds
`MAX_RELATIVE_SE` is *not determined*: it is held at its given value, the fit is repeated
without it, and it is reported with the reason and no number. delta_f is never separately
determined (only delta_f F_fs and delta_f k_f are): F_fs and k_f are reported for the given
delta_f.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np
from scipy import optimize

from .. import forces
from ..compiled import jit
from ..errors import SeatrigError
from ..parameters import Parameters
from .records import Record

#: A parameter whose standard error exceeds this fraction of its value is not determined.
MAX_RELATIVE_SE = 0.25
#: Velocities (m/s) at which the fitted damper force is quoted, both directions.
DAMPER_VELOCITIES_M_S = (-0.2, -0.1, -0.05, 0.05, 0.1, 0.2)
#: Evaluations allowed per least-squares attempt.
MAX_EVALUATIONS = 2000
#: Fitted quantities: (name, part, scaling) with scaling 'log' or a linear scale factor.
FITTED = (("spring_rate", "spring", "log"), ("q_C", "buffer", "log"), ("k_b1", "buffer", "log"),
          ("k_b3", "buffer", "log"), ("d_o", "damper", "log"), ("l_o", "damper", "log"),
          ("breakaway", "friction", "log"), ("k_f_eff", "friction", "log"),
          ("beta_plus_gamma", "friction", "log"), ("beta_minus_gamma", "friction", 1e3))
NAMES = tuple(f[0] for f in FITTED)
#: Starting values for a fitted quantity whose given value is 0 (no log of 0).
FALLBACK_START = {"k_b1": 1e4, "k_b3": 1e8, "beta_minus_gamma": 0.0}


class IdentificationError(SeatrigError):
    """The records cannot be fitted (the message says why and what was tried)."""


# Kernel parameter vector layout
_RATE, _KB1, _KB3, _QC, _QT, _DO, _LO, _AA, _AB, _AL, _NU, _RHO, _ZT, _ZX, _THR, _KF, _BETA, _GAMMA, _VS, _BYVEL = range(20)


@jit
def replay(u, w, acc_sign, mounted, p):
    """The model's force (N) over a record's motion: mounted = [spring, buffer, damper, friction] flags."""
    n = u.size
    out = np.empty(n)
    F_fk = 0.0
    for i in range(n):
        if i > 0:
            F_fk = forces.bouc_wen_step(F_fk, u[i] - u[i - 1], p[_KF], p[_BETA], p[_GAMMA])
        f = 0.0
        if mounted[0]:
            f += forces.spring_force(u[i], p[_RATE])
        if mounted[1]:
            f += forces.buffer_force(u[i], p[_KB1], p[_KB3], p[_QC], p[_QT])
        if mounted[2]:
            f += forces.damper_force(w[i], *forces.damper_arguments_at(p, _DO))
        if mounted[3]:
            if abs(w[i]) > p[_VS]:
                f += F_fk
            else:
                direction = w[i] if p[_BYVEL] > 0.5 else acc_sign[i]
                if direction > 0.0:
                    f += p[_THR]
                elif direction < 0.0:
                    f -= p[_THR]
        out[i] = f
    return out


def _given_values(base: Parameters) -> dict[str, float]:
    threshold = base.delta_f * base.F_fs if base.delta_f_scales_static else base.F_fs
    return {"spring_rate": base.spring_rate, "q_C": base.q_C, "k_b1": base.k_b1, "k_b3": base.k_b3,
            "d_o": base.d_o, "l_o": base.l_o, "breakaway": threshold,
            "k_f_eff": base.delta_f * base.friction_stiffness, "beta_plus_gamma": base.beta_f + base.gamma_f,
            "beta_minus_gamma": base.beta_f - base.gamma_f}


def kernel_vector(values: dict[str, float], base: Parameters) -> np.ndarray:
    p = np.zeros(20)
    p[[_RATE, _KB1, _KB3, _QC, _THR, _KF]] = [values[k] for k in (
        "spring_rate", "k_b1", "k_b3", "q_C", "breakaway", "k_f_eff")]
    p[_DO:_ZX + 1] = base.damper_arguments(d_o=values["d_o"], l_o=values["l_o"])
    p[_QT] = values["q_C"] + (base.q_T - base.q_C)  # the transition keeps its given distance from q_C
    p[_BETA] = 0.5 * (values["beta_plus_gamma"] + values["beta_minus_gamma"])
    p[_GAMMA] = 0.5 * (values["beta_plus_gamma"] - values["beta_minus_gamma"])
    p[_VS] = base.v_s
    p[_BYVEL] = 1.0 if base.breakaway_sign == "velocity" else 0.0
    return p


def model_force(record: Record, values: dict[str, float], base: Parameters, parts=None) -> np.ndarray:
    """The fitted model's force (N) over `record` (only `parts` of its mounted ones, if given)."""
    mounted = np.array([(c in record.mounted) and (parts is None or c in parts)
                        for c in ("spring", "buffer", "damper", "friction")])
    return replay(record.u_smooth, record.w, record.acceleration_sign, mounted, kernel_vector(values, base))


@dataclasses.dataclass
class SuspensionFit:
    """What `fit_suspension` found: the values of the fitted quantities, their standard
    errors, the quantities not determined (with the reason), residuals and fit details."""

    base: Parameters
    records: list[Record]
    values: dict[str, float]           # every FITTED name: fitted, or the given value if held
    standard_errors: dict[str, float]  # fitted names only
    not_determined: dict[str, str]     # name -> reason (held at the given value)
    residual_rms: float
    record_rms: dict[str, float]
    details: dict
    covariance: np.ndarray = dataclasses.field(repr=False, default=None)
    free: tuple[str, ...] = ()

    # --- derived figures -----------------------------------------------------------------
    def _derived(self, values: dict[str, float]) -> dict[str, float]:
        b = self.base
        beta = 0.5 * (values["beta_plus_gamma"] + values["beta_minus_gamma"])
        gamma = 0.5 * (values["beta_plus_gamma"] - values["beta_minus_gamma"])
        out = {"spring_rate": values["spring_rate"],
               "d_s": (8.0 * b.D_s ** 3 * b.n * values["spring_rate"] / b.G) ** 0.25,
               "q_C": values["q_C"], "q_T": values["q_C"] + (b.q_T - b.q_C), "k_b1": values["k_b1"],
               "k_b3": values["k_b3"], "d_o": values["d_o"], "l_o": values["l_o"],
               "F_fs": values["breakaway"] / (b.delta_f if b.delta_f_scales_static else 1.0),
               "k_f": values["k_f_eff"] / b.delta_f, "beta_f": beta, "gamma_f": gamma,
               "breakaway_force": values["breakaway"],
               "sliding_force": values["k_f_eff"] / values["beta_plus_gamma"]}
        args = b.damper_arguments(d_o=values["d_o"], l_o=values["l_o"])
        for v in DAMPER_VELOCITIES_M_S:
            out[f"damper_force_{v:+g}"] = forces.damper_force(v, *args)
        return out

    #: which fitted quantities each derived figure depends on
    DEPENDS = {"spring_rate": ("spring_rate",), "d_s": ("spring_rate",), "q_C": ("q_C",), "q_T": ("q_C",),
               "k_b1": ("k_b1",), "k_b3": ("k_b3",), "d_o": ("d_o",), "l_o": ("l_o",),
               "F_fs": ("breakaway",), "k_f": ("k_f_eff",), "beta_f": ("beta_plus_gamma", "beta_minus_gamma"),
               "gamma_f": ("beta_plus_gamma", "beta_minus_gamma"), "breakaway_force": ("breakaway",),
               "sliding_force": ("k_f_eff", "beta_plus_gamma")}

    def figures(self) -> tuple[dict[str, float | None], dict[str, float], dict[str, str]]:
        """(derived values, their standard errors, why some are not given)."""
        derived = self._derived(self.values)
        gradients = _gradients(self._derived, self.values, self.free)
        values, errors, missing = {}, {}, {}
        for name, value in derived.items():
            needs = self.DEPENDS.get(name, ("d_o", "l_o"))
            held = [n for n in needs if n not in self.free]
            if not any(n in self.free for n in needs):
                values[name] = None
                missing[name] = "; ".join(f"{n}: {self.not_determined.get(n, 'not fitted')}" for n in held)
                continue
            values[name] = value
            g = gradients[name]
            used = g != 0  # (0 * inf: a quantity the figure does not depend on adds nothing)
            errors[name] = float(math.sqrt(max(g[used] @ self.covariance[np.ix_(used, used)] @ g[used], 0.0)))
            if held:
                missing[name] = "partly from given values (" + ", ".join(held) + " not determined)"
        return values, errors, missing

    def identified_parameters(self) -> dict[str, float]:
        """The model parameters (docs/model.md names) that the records determined."""
        values, _, _ = self.figures()
        out = {}
        for name in ("d_s", "q_C", "k_b1", "k_b3", "d_o", "l_o", "F_fs", "beta_f", "gamma_f"):
            if values.get(name) is not None:
                out[name] = values[name]
        if values.get("q_C") is not None:
            out["q_T"] = values["q_T"]
        if values.get("k_f") is not None:  # k_f = a_f (m1 + m2 + m3) + b_f: keep a_f, set b_f
            b_f = values["k_f"] - self.base.a_f * self.base.suspended_mass
            out.update(b_f=b_f) if b_f > 0 else out.update(a_f=0.0, b_f=values["k_f"])
        return out


def _gradients(function, values: dict[str, float], free: Sequence[str]) -> dict[str, np.ndarray]:
    """d(derived)/d(x) by central differences in the fit's scaled coordinates x."""
    base = function(values)
    grads = {k: np.zeros(len(free)) for k in base}
    for j, name in enumerate(free):
        up, down = dict(values), dict(values)
        step = 1e-6
        up[name], down[name] = _from_x(name, _to_x(name, values[name]) + step), _from_x(name, _to_x(name, values[name]) - step)
        fu, fd = function(up), function(down)
        for k in base:
            grads[k][j] = (fu[k] - fd[k]) / (2 * step)
    return grads


def _scaling(name: str):
    return dict((f[0], f[2]) for f in FITTED)[name]


def _to_x(name: str, value: float) -> float:
    s = _scaling(name)
    return math.log(value) if s == "log" else value / s


def _from_x(name: str, x: float) -> float:
    s = _scaling(name)
    return math.exp(x) if s == "log" else x * s


def _free_quantities(records: list[Record], base: Parameters) -> tuple[list[str], dict[str, str]]:
    """The quantities the records can speak to, and reasons for the others."""
    mounted = {c for r in records for c in r.mounted}
    free, reasons = [], {}
    for name, part, _ in FITTED:
        if part not in mounted:
            reasons[name] = f"no record mounts the {part}"
            continue
        if part == "buffer":
            reach = max((float(np.max(np.abs(r.u))) for r in records if "buffer" in r.mounted), default=0.0)
            limit = base.q_T if name == "k_b3" else base.q_C
            if reach <= limit:
                what = "transition travel q_T" if name == "k_b3" else "free travel q_C"
                reasons[name] = (f"the records never pass the given {what} = {limit * 1e3:g} mm "
                                 f"(max |u| {reach * 1e3:.3g} mm): the buffer is not reached")
                continue
        free.append(name)
    return free, reasons


def fitted_samples(record: Record, v_s: float) -> np.ndarray:
    """Boolean mask of the samples a record's residual uses.

    With friction mounted: none before the first reversal (the Bouc-Wen state there depends
    on what came before the record), and none at the edges of the stick window (a sample
    inside |w| <= v_s next to one outside, and that neighbour): a sampled record cannot say
    on which side of the window edge the motion was during that sample, and the breakaway
    and kinetic forces differ there by far more than the noise.
    """
    mask = np.ones(record.F.size, dtype=bool)
    if "friction" not in record.mounted:
        return mask
    mask[:record.first_reversal()] = False
    inside = np.abs(record.w) <= v_s
    change = np.flatnonzero(inside[1:] != inside[:-1])
    mask[change] = False
    mask[change + 1] = False
    return mask


#: A log-scaled quantity is fitted within exp(+/-LOG_RANGE) of its given value (about 1e13
#: either way): beyond it the laws overflow or divide by a stiffness that underflowed to 0.
LOG_RANGE = 30.0


def _bounds(free: Sequence[str], given: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the fit's scaled coordinates (beta - gamma >= 0; log quantities within LOG_RANGE)."""
    lower = [_to_x(n, given[n]) - LOG_RANGE if _scaling(n) == "log" else 0.0 for n in free]
    upper = [_to_x(n, given[n]) + LOG_RANGE if _scaling(n) == "log" else np.inf for n in free]
    return np.array(lower), np.array(upper)


def _residuals(records, base, masks):
    def fun(x, free, held_values):
        values = dict(held_values)
        for name, xi in zip(free, x):
            values[name] = _from_x(name, xi)
        res = []
        for r, mask in zip(records, masks):
            res.append(model_force(r, values, base)[mask] - r.F[mask])
        return np.concatenate(res)
    return fun


def _regression_start(records: list[Record], given: dict[str, float]) -> dict[str, float]:
    """A second start: the spring rate from a straight line through the spring records' free
    travel, the breakaway and k_f scaled to the friction records' force level."""
    start = dict(given)
    u = np.concatenate([r.u_smooth for r in records if "spring" in r.mounted] or [np.zeros(1)])
    F = np.concatenate([r.F for r in records if "spring" in r.mounted] or [np.zeros(1)])
    inside = np.abs(u) <= 0.8 * given["q_C"]
    if np.count_nonzero(inside) > 10 and np.ptp(u[inside]) > 0:
        rate = float(np.polyfit(u[inside], F[inside], 1)[0])
        if rate > 0:
            start["spring_rate"] = rate
    return start


def fit_suspension(records: Sequence[Record], base: Parameters | None = None) -> SuspensionFit:
    """Fit the suspension's laws to `records` (see the module docstring)."""
    base = base or Parameters.nominal()
    records = list(records)
    if not records:
        raise IdentificationError("no records to fit: give --spring, --damper and/or --friction records")
    given = _given_values(base)
    for name, value in FALLBACK_START.items():
        if given[name] <= 0 and _scaling(name) == "log":
            given[name] = value
    free, not_determined = _free_quantities(records, base)
    masks = [fitted_samples(r, base.v_s) for r in records]
    fun = _residuals(records, base, masks)
    starts = {"the given parameters": given, "a linear-regression start": _regression_start(records, given)}
    tried: list[str] = []
    current = dict(given)
    while True:
        # Every start is tried and the lowest cost kept: the first start that converges may have
        # converged to a flat place (a damper orifice so wide that its force vanishes), and which
        # start gets there first changes with the last bits of the arithmetic (BLAS, CPU).
        result, start_name = None, None
        held = {n: current[n] for n in NAMES if n not in free}
        for name, start in starts.items():
            x0 = np.array([_to_x(n, start[n]) for n in free])
            lower, upper = _bounds(free, given)
            x0 = np.clip(x0, lower, upper)
            try:
                attempt = optimize.least_squares(fun, x0, bounds=(lower, upper), args=(free, held),
                                                 method="trf", x_scale=1.0, max_nfev=MAX_EVALUATIONS)
            except (ValueError, FloatingPointError, ZeroDivisionError, OverflowError) as exc:
                tried.append(f"from {name}: {exc}")
                continue
            if attempt.status > 0 and np.isfinite(attempt.cost):
                if result is None or attempt.cost < result.cost:
                    result, start_name = attempt, name
                continue
            tried.append(f"from {name}: {attempt.message} after {attempt.nfev} evaluations")
        if result is None:
            raise IdentificationError("the suspension fit did not converge: tried scipy least_squares (trf, "
                                      f"log-scaled, {len(free)} quantities: {', '.join(free)}) "
                                      + "; ".join(tried))
        values = dict(held)
        values.update({n: _from_x(n, xi) for n, xi in zip(free, result.x)})
        m, k = result.fun.size, len(free)
        variance = 2.0 * result.cost / max(m - k, 1)
        cov = _covariance(result.jac, variance)
        se_x = np.sqrt(np.clip(np.diag(cov), 0.0, np.inf))
        relative = {}
        for j, n in enumerate(free):
            if _scaling(n) == "log":
                relative[n] = se_x[j]  # SE of log(value): the relative error
            else:  # beta - gamma: judged against beta + gamma
                relative[n] = se_x[j] * _scaling(n) / values["beta_plus_gamma"]
        worst = max(free, key=lambda n: relative[n]) if free else None
        if worst is not None and not (relative[worst] <= MAX_RELATIVE_SE):
            not_determined[worst] = (f"not determined by these records (relative standard error "
                                     f"{relative[worst]:.3g} > {MAX_RELATIVE_SE:g}); held at the given value")
            free = [n for n in free if n != worst]
            current = dict(values)
            current[worst] = given[worst]
            starts = {"the previous optimum": current, "the given parameters": given,
                      "a linear-regression start": _regression_start(records, given)}
            continue
        break
    errors = {n: float(se_x[j] * (values[n] if _scaling(n) == "log" else _scaling(n))) for j, n in enumerate(free)}
    residual = result.fun
    rms, offset = {}, 0
    for r, mask in zip(records, masks):
        size = int(np.count_nonzero(mask))
        rms[r.name] = float(np.sqrt(np.mean(residual[offset:offset + size] ** 2)))
        offset += size
    details = {"method": "scipy.optimize.least_squares (trf)", "start": start_name, "evaluations": int(result.nfev),
               "message": str(result.message), "samples": int(m), "fitted": list(free), "failed_attempts": tried,
               "residual_standard_deviation": float(math.sqrt(variance))}
    return SuspensionFit(base, records, values, errors, not_determined, float(np.sqrt(np.mean(residual ** 2))),
                         rms, details, cov, tuple(free))


def _covariance(jac: np.ndarray, variance: float) -> np.ndarray:
    """s^2 (J^T J)^-1 by the SVD of J; a direction J does not see gets infinite variance."""
    if jac.shape[1] == 0:
        return np.zeros((0, 0))
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    tiny = s <= s.max() * 1e-12 if s.size and s.max() > 0 else np.ones_like(s, dtype=bool)
    seen = vt[~tiny]
    cov = (seen.T / s[~tiny] ** 2) @ seen
    # A direction J does not see makes every quantity with a share in it unbounded; a quantity
    # with no share in it (an exact 0 in that singular vector) keeps its finite variance (inf * 0
    # would make it NaN, and so 'not determined', with the unseen quantity).
    unseen = np.any(np.abs(vt[tiny]) > 1e-9, axis=0) if np.any(tiny) else np.zeros(jac.shape[1], dtype=bool)
    cov[unseen, :] = np.inf
    cov[:, unseen] = np.inf
    return cov * variance


def summary(fit: SuspensionFit) -> dict:
    """The identified figures as `DIR/identify.json` holds them (SI units; a figure the
    records do not determine is null, with its reason under `not_determined`)."""
    values, errors, missing = fit.figures()
    base = fit.base
    velocity_reach = max((float(np.max(np.abs(r.w))) for r in fit.records if "damper" in r.mounted), default=0.0)
    out: dict = {k: values[k] for k in ("spring_rate", "d_s", "q_C", "q_T", "k_b1", "k_b3", "d_o", "l_o",
                                         "F_fs", "k_f", "beta_f", "gamma_f", "breakaway_force", "sliding_force")}
    damper = [[v, values[f"damper_force_{v:+g}"]] for v in DAMPER_VELOCITIES_M_S
              if values[f"damper_force_{v:+g}"] is not None]
    out["damper_force"] = damper
    out["damper_force_extrapolated"] = [v for v, _ in damper if abs(v) > velocity_reach]
    out["delta_f"] = None
    not_determined = {k: v for k, v in missing.items() if values.get(k) is None and not k.startswith("damper_force")}
    if any(r for r in fit.records if "friction" in r.mounted):
        not_determined["delta_f"] = (f"not separately determined: the records give delta_f F_fs and delta_f k_f; "
                                     f"F_fs and k_f are for the given delta_f = {base.delta_f:g}")
    notes = {k: v for k, v in missing.items() if values.get(k) is not None}
    if "beta_minus_gamma" in fit.free and fit.values["beta_minus_gamma"] <= 1e-9 * fit.values["beta_plus_gamma"]:
        for k in ("beta_f", "gamma_f"):  # an optimum on a bound: the Jacobian's errors are one-sided at best
            notes[k] = ("beta_f - gamma_f is at its bound 0 (|gamma_f| <= beta_f): the records ask for "
                        "gamma_f >= beta_f; the standard error assumes an interior optimum")
    standard_errors = {k: errors[k] for k in out if k in errors}
    standard_errors["damper_force"] = [[v, errors[f"damper_force_{v:+g}"]] for v, _ in damper]
    out.update({
        "standard_errors": standard_errors,
        "not_determined": not_determined,
        "notes": notes,
        "residual_rms": fit.residual_rms,
        "record_residual_rms": fit.record_rms,
        "records": [{"file": r.name, "kind": r.kind, "mounted": list(r.mounted), "samples": int(r.F.size),
                     "sample_rate": r.sample_rate, "max_deflection": float(np.max(np.abs(r.u))),
                     "peak_velocity": float(np.max(np.abs(r.w)))} for r in fit.records],
        "fit": fit.details,
        "identified_parameters": fit.identified_parameters(),
        "given_parameters": base.to_dict(),
    })
    return out
