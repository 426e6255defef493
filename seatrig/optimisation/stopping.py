"""The HV-based stopping rule of a Pareto study's searches.

A search stops when the front has stopped growing: over its last `window` evaluations the
study archive's hypervolume (`front`) grew by no more than `fraction` of its present value
(both HVs taken with the present reference point). Each of the ε-constraint method's
per-limit searches applies it to its own evaluations (plus its `budget` cap); the
multi-objective search applies it to the whole run. The rule is part of the settings a
resume must match.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import SeatrigError
from .front import hypervolume

#: Defaults chosen from scripts/front_quality.py's measurements (README, "The Pareto front").
DEFAULT_HV_FRACTION = 1e-3
DEFAULT_HV_WINDOW = 24


@dataclasses.dataclass(frozen=True)
class HypervolumeStopping:
    """Stop when HV grew by at most `fraction` (of the present HV) over the last `window`
    evaluations; `fraction` 0 turns the rule off (only the budget stops a search)."""

    fraction: float = DEFAULT_HV_FRACTION
    window: int = DEFAULT_HV_WINDOW

    def __post_init__(self):
        if not (isinstance(self.fraction, (int, float)) and math.isfinite(self.fraction) and 0 <= self.fraction < 1):
            raise SeatrigError(f"HV stopping fraction {self.fraction!r} is not allowed: must be in [0, 1) "
                               "(0 turns the rule off)")
        if isinstance(self.window, bool) or not isinstance(self.window, int) or self.window < 1:
            raise SeatrigError(f"HV stopping window {self.window!r} is not allowed: must be a whole number of "
                               "evaluations >= 1")

    @property
    def active(self) -> bool:
        return self.fraction > 0

    def reason(self, sequence: list, reference: tuple[float, float] | None, since: int) -> str | None:
        """Why the search that began at evaluation `since` of a study should stop now, or None
        (also when the rule is off, no reference point exists, or the search has made fewer
        than `window` evaluations). `sequence`: the study's evaluations so far as
        `FrontArchive.sequence` holds them ((travel, criterion) pairs, None for a failure)."""
        if not self.active or reference is None or len(sequence) - since < self.window:
            return None
        now = hypervolume([p for p in sequence if p is not None], reference)
        before = hypervolume([p for p in sequence[:len(sequence) - self.window] if p is not None], reference)
        if now <= 0:
            return None
        if now - before <= self.fraction * now:
            return (f"hypervolume grew by {100 * (now - before) / now:.3g} % over the last {self.window} "
                    f"evaluations (rule: at most {100 * self.fraction:g} %)")
        return None

    def to_dict(self) -> dict:
        return {"rule": "hypervolume", "fraction": self.fraction, "window": self.window}
