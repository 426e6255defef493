"""What the search minimises: the penalised objective, the choice of the answer among the
evaluated designs, and the scaling of the design variables to the unit box.

The objective is the exact (linear) penalty  f = TFE + PENALTY_WEIGHT * max(0, s_tx/limit - 1)
(with `--criterion vdv` the VDV ratio takes TFE's place here and below; `key` names it).
TFE changes by less than 0.5 over the whole design space while a 1 % violation costs 0.1, so
the penalised optimum lies on the feasible side; and the answer is in any case the best
*feasible* design evaluated (never an infeasible one). When no evaluated design meets the
limit, the least-violating one is reported with `feasible: false`. A diverged or failed
simulation counts as infeasible with f = FAILED_OBJECTIVE (it is logged with its design, it
never stops the run).

The search works on the variables scaled to [0, 1] by their bounds (0 = lower, 1 = upper).
"""

from __future__ import annotations

import math

import numpy as np

from ..parameters import DesignBounds
from .records import Evaluation
from .settings import PENALTY_WEIGHT

#: Objective of a diverged or failed evaluation (far above any TFE + penalty of a run).
FAILED_OBJECTIVE = 1e3


def penalised(record: Evaluation, travel_limit: float | None, weight: float = PENALTY_WEIGHT,
              key: str = "tfe") -> Evaluation:
    """The evaluation with objective (its criterion `key` plus the penalty), violation
    (relative travel excess) and feasible set.

    An evaluation with a `tolerance` block (`optimisation.tolerance`) is held to the limit
    twice: its nominal travel and its Monte Carlo's quantile travel (measured, or estimated
    for a screened candidate, which is never feasible); the violation is the larger excess. A
    quantile of None (more samples failed than may exceed) is a failed evaluation."""
    tolerance = record.tolerance
    if record.tfe is None or record.value(key) is None or record.travel is None \
            or (tolerance is not None and tolerance.get("travel_quantile") is None):
        return record.updated(objective=FAILED_OBJECTIVE, violation=math.inf, feasible=False)
    violation = 0.0 if travel_limit is None else max(0.0, record.travel / travel_limit - 1.0)
    if tolerance is not None and travel_limit is not None:
        violation = max(violation, tolerance["travel_quantile"] / travel_limit - 1.0)
    feasible = violation == 0.0 and not (tolerance or {}).get("screened")
    return record.updated(objective=record.value(key) + weight * violation, violation=violation, feasible=feasible)


def best_feasible(records: list[Evaluation], key: str = "tfe") -> Evaluation | None:
    """The feasible evaluation of lowest criterion `key` (TFE by default; first one on ties), or None."""
    feasible = [r for r in records if r.feasible]
    return min(feasible, key=lambda r: r.value(key)) if feasible else None


def least_violating(records: list[Evaluation], key: str = "tfe") -> Evaluation | None:
    """The evaluated one closest to feasibility (then lowest criterion `key`), or None if all failed."""
    ok = [r for r in records if r.tfe is not None and r.value(key) is not None]
    return min(ok, key=lambda r: (r.violation, r.value(key))) if ok else None


def to_unit(design: dict, bounds: DesignBounds) -> np.ndarray:
    """Design (SI) -> [0, 1]^n by the bounds (n: the bounds' design variables, `bounds.variables`:
    4 for the horizontal seat, 3 for the vertical one)."""
    return np.array([(design[k] - bounds.lower[k]) / (bounds.upper[k] - bounds.lower[k]) for k in bounds.variables])


def from_unit(x, bounds: DesignBounds) -> dict:
    """[0, 1]^n -> design (SI); values are clipped into the bounds."""
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    return {k: float(bounds.lower[k] + xi * (bounds.upper[k] - bounds.lower[k])) for k, xi in zip(bounds.variables, x)}


def in_bounds(design: dict, bounds: DesignBounds) -> bool:
    return all(bounds.lower[k] <= design[k] <= bounds.upper[k] for k in bounds.variables)


def design_values(design: dict) -> list[float]:
    """The design variables of `design` in its model's order (DESIGN_VARIABLES for the
    horizontal seat; `seat_models.design_variables_of`), SI units."""
    from ..seat_models import design_variables_of
    return [float(design[k]) for k in design_variables_of(design)]
