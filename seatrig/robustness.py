"""Sensitivity and tolerance analysis of a design (beyond the paper).

- `sensitivities`: local derivatives of TFE and travel with respect to each design variable
  by central differences. Stick-slip makes both criteria slightly rough at small scales, so
  the step is a fraction of each variable's range (default 5 %), not a tiny one; the
  estimate is repeated with half the step and the difference is reported as its
  uncertainty (truncation and roughness together).
- `monte_carlo`: the design's parameters drawn within manufacturing tolerances (uniform in
  +/- X by default, or normal with X = 3 sigma), seeded, evaluated in parallel through any
  `concurrent.futures` executor; the distribution of TFE and travel and the probability of
  exceeding a travel limit with its Wilson 95 % interval.
"""

from __future__ import annotations

import math
import re
from typing import Callable

import numpy as np

from .errors import SeatrigError, SimulationDiverged, shown
from .excitation import Excitation
from .parameters import DesignBounds, Parameters
from .simulation import DEFAULT_TIMESTEP_S

DEFAULT_RELATIVE_STEP = 0.05
DISTRIBUTIONS = ("uniform", "normal")


def parse_tolerance(text: str, parameters: Parameters) -> tuple[str, float]:
    """`NAME=±X`, `NAME=+-X` or `NAME=±X%` -> (name, absolute half-width in SI units)."""
    name, value, relative = parse_tolerance_spec(text, parameters)
    return name, tolerance_width(parameters, name, value, relative)


def tolerance_width(parameters: Parameters, name: str, value: float, relative: bool) -> float:
    """The absolute half-width (SI units) of a tolerance of `value` (SI units, or percent of
    the parameter's value at `parameters` when `relative`)."""
    return abs(getattr(parameters, name)) * value / 100.0 if relative else value


def parse_tolerance_spec(text: str, parameters: Parameters) -> tuple[str, float, bool]:
    """`NAME=±X` or `NAME=±X%` -> (name, X, whether X is in percent of the parameter's value),
    checked (a numeric parameter, X finite and > 0); SeatrigError naming what is allowed."""
    m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(?:±|\+-|\+/-)?\s*([0-9.eE+-]+)\s*(%?)\s*", text)
    if not m:
        raise SeatrigError(f"--tolerance {text!r} is not NAME=±X or NAME=±X% (for example d_s=±0.02e-3 or d_o=±2%)")
    name, number, percent = m.groups()
    if name not in type(parameters).names() or not isinstance(getattr(parameters, name), float):
        raise SeatrigError(f"--tolerance: {name!r} is not a numeric parameter (see 'seatrig parameters')")
    try:
        value = float(number)
    except ValueError:
        raise SeatrigError(f"--tolerance {text!r}: {number!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise SeatrigError(f"--tolerance {text!r}: the half-width must be finite and > 0")
    return name, value, bool(percent)


def _evaluate_all(parameter_sets: list[Parameters], excitation: Excitation, executor, evaluate,
                  timestep: float, progress: Callable[[int, int], None] | None = None, model=None) -> list[tuple]:
    """(TFE, travel in m, failure) of each parameter set simulated with `timestep` (s), on the
    one batch evaluation (`optimisation.batch.BatchEvaluator`): failure None, or where the
    simulation failed (None, None, {"diverged": bool, "error": why}). `evaluate(p) -> (TFE,
    travel)`: a stand-in for the simulation (run in this process). `progress(done, total)`
    after each one (in order). `model`: the `seat_models.SeatModel` simulated (default the
    horizontal seat); its criterion stands where TFE does."""
    from .optimisation.batch import BatchEvaluator
    from .seat_models import HorizontalModel
    if evaluate is not None:
        evaluation, executor = _StandIn(evaluate), None
    else:
        evaluation = (model or HorizontalModel()).evaluation
    evaluator = BatchEvaluator.on(executor, evaluation, parameter_sets[0], excitation, timestep, each=progress)
    records = evaluator([p.design for p in parameter_sets], parameters=list(parameter_sets))
    return [(r["tfe"], r["travel"], None) if r["tfe"] is not None else (None, None, r) for r in records]


class _StandIn:
    """`evaluate(p) -> (TFE, travel)` in the signature of `evaluation.evaluate_design`."""

    def __init__(self, evaluate: Callable[[Parameters], tuple]):
        self.evaluate = evaluate

    def __call__(self, parameters: Parameters, excitation, design: dict, timestep: float) -> dict:
        tfe, travel = self.evaluate(parameters)
        if tfe is None:
            return {"design": dict(design), "tfe": None, "travel": None, "diverged": False,
                    "error": "the evaluation gave no result"}
        return {"design": dict(design), "tfe": tfe, "travel": travel}


def sensitivities(parameters: Parameters, excitation: Excitation, bounds: DesignBounds | None = None,
                  relative_step: float = DEFAULT_RELATIVE_STEP, executor=None,
                  evaluate: Callable[[Parameters], tuple] | None = None,
                  timestep: float = DEFAULT_TIMESTEP_S, progress: Callable[[int, int], None] | None = None,
                  model=None) -> dict:
    """d TFE / d x and d travel / d x (per SI unit of x) and elasticities (x/f df/dx) of
    each design variable at `parameters`' design, with uncertainties (the change of the
    estimate when the step is halved). At a bound the stencil is cut there (one-sided).
    Simulated with `timestep` (s); `progress(done, total)` after each simulation. `model`:
    the `seat_models.SeatModel` (default horizontal; the vertical seat's "tfe" is SEAT/100,
    its variables and default bounds its own)."""
    bounds = bounds or (model.bounds() if model is not None else DesignBounds())
    if not (0 < relative_step <= 0.25):
        raise SeatrigError(f"relative step {shown(relative_step)} must be in (0, 0.25]")
    sets, points = [parameters], {}
    for name in bounds.variables:
        x, h = getattr(parameters, name), relative_step * (bounds.upper[name] - bounds.lower[name])
        for scale in (1.0, 0.5):
            # a stencil that would leave the bounds is cut at the bound (one-sided there)
            hi, lo = min(x + scale * h, bounds.upper[name]), max(x - scale * h, bounds.lower[name])
            for value in (hi, lo):
                try:
                    sets.append(parameters.with_design(**{name: value}))
                except SeatrigError as exc:
                    raise SeatrigError(f"sensitivity step for {name} leaves the allowed range: {exc}") from None
            points[(name, scale)] = (hi, lo, len(sets) - 2)
    values = _evaluate_all(sets, excitation, executor, evaluate, timestep, progress, model)
    base_tfe, base_travel, failure = values[0]
    if base_tfe is None:
        reason = " ".join(str(failure["error"] or "no reason recorded").split())
        if failure["diverged"]:  # reported as a divergence (exit 3), as simulate reports it
            raise SimulationDiverged(f"the design itself diverged, so it has no sensitivities: {reason}")
        raise SeatrigError(f"the design itself could not be simulated, so it has no sensitivities: {reason}")
    out = {"design": parameters.design, "tfe": base_tfe, "travel": base_travel, "relative_step": relative_step,
           "variables": {}}
    for name in bounds.variables:
        x = getattr(parameters, name)
        entry = {"step": points[(name, 1.0)][0] - points[(name, 1.0)][1]}
        for index, criterion, base in ((0, "tfe", base_tfe), (1, "travel", base_travel)):
            slopes = []
            for scale in (1.0, 0.5):
                hi, lo, at = points[(name, scale)]
                f_hi, f_lo = values[at][index], values[at + 1][index]
                slopes.append(None if f_hi is None or f_lo is None else (f_hi - f_lo) / (hi - lo))
            if None in slopes:
                entry[criterion] = None
                continue
            entry[criterion] = {"derivative": slopes[0], "uncertainty": abs(slopes[0] - slopes[1]),
                                "elasticity": slopes[0] * x / base if base else None}
        out["variables"][name] = entry
    return out


def exceedance(travels, travel_limit: float) -> dict:
    """P(travel > travel_limit) (m) of Monte Carlo samples' travels (m; None: a sample that
    failed, which fails the limit): {estimate, ci95 (Wilson), count}."""
    count = sum(1 for s in travels if s is None or s > travel_limit)
    lo, hi = wilson_interval(count, len(travels))
    return {"estimate": count / len(travels) if travels else None, "ci95": [lo, hi], "count": count}


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95 % by default)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def draw_samples(parameters: Parameters, tolerances: dict[str, float], samples: int, seed: int,
                 distribution: str = "uniform") -> list[Parameters]:
    """`samples` parameter sets drawn within the tolerances (seeded). A tolerance that can
    reach an impossible value (delta_f > 1, a negative diameter) is refused with a message
    rather than clipped, which would bias the distribution."""
    if distribution not in DISTRIBUTIONS:
        raise SeatrigError(f"distribution {distribution!r} is not one of {', '.join(DISTRIBUTIONS)}")
    if samples < 2:
        raise SeatrigError(f"samples = {shown(samples)} must be >= 2")
    rng = np.random.default_rng(seed)
    names = sorted(tolerances)
    if distribution == "uniform":
        unit = rng.uniform(-1.0, 1.0, size=(samples, len(names)))
    else:
        unit = rng.standard_normal(size=(samples, len(names))) / 3.0  # X = 3 sigma
    out = []
    for row in unit:
        changes = {n: getattr(parameters, n) + u * tolerances[n] for n, u in zip(names, row)}
        try:
            out.append(parameters.replace(**changes))
        except SeatrigError as exc:
            raise SeatrigError(f"a tolerance reaches an impossible value ({exc}); make it narrower") from None
    return out


def monte_carlo(parameters: Parameters, excitation: Excitation, tolerances: dict[str, float],
                samples: int = 200, seed: int = 0, travel_limit: float | None = None,
                distribution: str = "uniform", executor=None,
                evaluate: Callable[[Parameters], tuple] | None = None,
                timestep: float = DEFAULT_TIMESTEP_S, progress: Callable[[int, int], None] | None = None,
                model=None) -> dict:
    """Distribution of TFE and travel under tolerances, simulated with `timestep` (s);
    P(travel > travel_limit). `progress(done, total)` after each simulation. `model`: as
    for `sensitivities`."""
    if not tolerances:
        raise SeatrigError("no tolerances given: use --tolerance NAME=±X (for example d_s=±0.02e-3)")
    sets = draw_samples(parameters, tolerances, samples, seed, distribution)
    values = _evaluate_all(sets, excitation, executor, evaluate, timestep, progress, model)
    ok = [(t, s) for t, s, _ in values if t is not None]
    diverged = len(values) - len(ok)
    tfe = np.array([t for t, _ in ok])
    travel = np.array([s for _, s in ok])
    stats = lambda a: {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
                       "p05": float(np.percentile(a, 5)), "p50": float(np.percentile(a, 50)),
                       "p95": float(np.percentile(a, 95)), "min": float(a.min()), "max": float(a.max())}
    out = {"design": parameters.design, "tolerances": tolerances, "distribution": distribution, "samples": samples,
           "seed": seed, "diverged": diverged, "tfe": stats(tfe) if tfe.size else None,
           "travel": stats(travel) if travel.size else None,
           "values": [{"tfe": t, "travel": s} for t, s, _ in values]}
    if travel_limit is not None:
        out["travel_limit"] = travel_limit
        out["p_exceed"] = exceedance([s for _, s, _ in values], travel_limit)  # a diverged sample fails the limit
    return out
