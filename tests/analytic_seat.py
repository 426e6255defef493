"""An analytic stand-in for the seat's simulation, shared by the tests of the searches.

Over the unit box x of the default design bounds (0..1 per variable): TFE = 0.5 + |x - 0.9|^2
and travel = 5 mm + 10 mm mean(x). Within a travel limit L the best design is x_i =
(L - 5 mm) / 10 mm for every i (at most 0.9), of TFE `best_within(L)`: under 10 mm, x_i = 0.5
and TFE 1.14."""

from __future__ import annotations

import numpy as np

from seatrig.optimisation.objective import to_unit
from seatrig.parameters import DesignBounds

BOUNDS = DesignBounds()


def analytic(parameters, excitation, design, timestep=None) -> dict:
    """The evaluation record of `design` (SI units), as `evaluate_design` returns one."""
    x = to_unit(design, BOUNDS)
    return {"design": dict(design), "tfe": float(0.5 + np.sum((x - 0.9) ** 2)),
            "travel": float(0.005 + 0.01 * np.mean(x)), "diverged": False, "error": None, "wall_time_s": 0.0}


def best_within(limit: float) -> float:
    """The lowest TFE of a design whose travel is at most `limit` m."""
    m = min((limit - 0.005) / 0.01, 0.9)
    return 0.5 + 4 * (0.9 - m) ** 2
