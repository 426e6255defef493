"""The HV-based stopping rule of a Pareto study's searches.

A search stops when the front has stopped growing: over its last `window` evaluations the
study archive's hypervolume (`front`) grew by no more than `fraction` of its present value
(both HVs taken with the present reference point). Each of the ε-constraint method's
per-limit searches applies it to its own evaluations, and stops only when its own best
design within the limit has settled by the same measure too (`limit_also_settled`), or at
its `budget`; the multi-objective search and the gap filling apply it to their whole run.
The rule is part of the settings a resume must match.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import SeatrigError
from .front import hypervolume

#: Defaults chosen from benchmarks/front_quality.py's measurements (docs/optimisation.md, "The Pareto front").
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

    def limit_also_settled(self, records: list, key: str, reason: str) -> str | None:
        """For one travel limit's search (its `records.Evaluation`s, `feasible` for its limit): `reason`
        with a note when the limit's own best feasible `key` also improved by at most
        `fraction` (relative) over the last `window` evaluations, else None (go on). The
        front's HV alone would stop a stiff limit early: its part of the HV is small (TFE near
        the nominal's), so its optimum would be left unconverged."""
        values = [r.value(key) if r.feasible and r.value(key) is not None else math.inf for r in records]
        now, before = min(values, default=math.inf), min(values[:len(values) - self.window], default=math.inf)
        if not (math.isfinite(now) and math.isfinite(before)) or before - now > self.fraction * now:
            return None  # (no design within the limit yet, or the first came inside the window)
        return f"{reason}; this limit's best improved by {100 * (before - now) / now:.3g} %"

    def to_dict(self) -> dict:
        return {"rule": "hypervolume", "fraction": self.fraction, "window": self.window}
