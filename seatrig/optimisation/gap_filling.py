"""Filling the front's gaps: the last stage of a Pareto study.

A front of finitely many designs is a staircase; between two neighbouring non-dominated
designs a and c (travel s_a < s_c, criterion v_a > v_c) it leaves out up to the rectangle
(s_c - s_a) x (v_a - v_c) of hypervolume, and the sum of those rectangles is what separates
a search's archive from a densely known front. The Pareto set of the seat is a connected
curve in the design space (the optimum moves smoothly with the travel limit), so the design
halfway between a and c in the unit box usually lands on the front between them.

`fill_gaps` evaluates, round after round, the midpoints of the `batch` neighbouring pairs
with the largest gaps inside the HV reference box (each pair once), every result going into
the study's archive, until `budget` evaluations are spent, no gap is left, or the study's HV
rule says the front stopped growing. It is deterministic for a given archive (ties go to the
stiffer pair), so a resume replays it from the journal without simulating again.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

from .batch import BatchEvaluator
from .front import FrontArchive, front_progress
from .journal import journal_key
from .loop import run_search
from .objective import from_unit, to_unit
from .protocol import Candidate, SearchMethod
from .records import Evaluation, evaluations_of
from .results import GapFillingSummary
from .settings import SearchSettings
from .stopping import HypervolumeStopping

#: Evaluations of the gap filling by default (from benchmarks/front_quality.py's measurements:
#: docs/optimisation.md, "The Pareto front"), in rounds of the search's population.
DEFAULT_FILL_BUDGET = 96


def gaps(front: list[Evaluation], key: str, reference: tuple[float, float] | None) -> list[tuple[float, int]]:
    """(HV the staircase leaves out between front[i] and front[i + 1] inside the reference box,
    i) for every neighbouring pair with a positive gap, largest first."""
    found = []
    for i, (a, c) in enumerate(zip(front, front[1:])):
        if reference is None:
            width, height = c.travel - a.travel, a.value(key) - c.value(key)
        else:
            width = min(c.travel, reference[0]) - a.travel
            height = min(a.value(key), reference[1]) - c.value(key)
        if width > 0 and height > 0:
            found.append((width * height, i))
    return sorted(found, key=lambda g: (-g[0], g[1]))


class GapFilling(SearchMethod):
    """The gap filling as an ask/tell search (`protocol`): each round asks for the midpoints of
    the `search.popsize` (at most) largest gaps not tried yet; stops when `budget` evaluations
    are spent or no gap is left."""

    def __init__(self, archive: FrontArchive, search: SearchSettings, budget: int,
                 reference: Callable[[], tuple[float, float] | None]):
        self.archive, self.search, self.budget, self.reference = archive, search, budget, reference
        self.since, self.tried, self.records, self.generation = len(archive), set(), [], 0
        self._no_gap = False

    @property
    def evaluations(self) -> int:
        return len(self.archive) - self.since

    def stop(self) -> str | None:
        if self._no_gap:
            return "no gap of the front is left to fill"
        if self.budget - self.evaluations <= 0:
            return "budget"
        return None

    def ask(self) -> list[Candidate]:
        key, bounds, left = self.search.criterion_key, self.search.bounds, self.budget - self.evaluations
        front = self.archive.front
        pairs = []
        for _, i in gaps(front, key, self.reference()):
            pair = (tuple(front[i].design.values()), tuple(front[i + 1].design.values()))
            if pair not in self.tried:
                pairs.append((i, pair))
            if len(pairs) == min(self.search.popsize, left):
                break
        if not pairs:
            self._no_gap = True
            return []
        candidates = []
        for i, pair in pairs:
            self.tried.add(pair)
            x = (to_unit(front[i].design, bounds) + to_unit(front[i + 1].design, bounds)) / 2
            candidates.append(Candidate(from_unit(x, bounds), journal_key("fill", None, x), tuple(float(v) for v in x)))
        return candidates

    def tell(self, candidates, evaluations) -> None:
        self.generation += 1
        for record, c in zip(evaluations_of(evaluations), candidates):
            record = record.updated(kind="fill", generation=self.generation, x=list(c.x))
            self.records.append(record)
            self.archive.add(record)

    def progress(self) -> dict:
        return front_progress(self.archive, self.search, self.generation, self.evaluations, self.budget, "fill",
                              "gap filling")

    def result(self) -> list[Evaluation]:
        return self.records


@dataclasses.dataclass(frozen=True)
class FillOutcome:
    """The gap filling's `summary` and every evaluation it made (`records`, in order)."""

    summary: GapFillingSummary
    records: list[Evaluation]


def fill_gaps(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings, budget: int,
              stopping: HypervolumeStopping, reference: Callable[[], tuple[float, float] | None],
              progress: Callable[[dict], None] | None = None, folder=None) -> FillOutcome:
    """Spend up to `budget` evaluations on the midpoints of the front's largest gaps
    (`GapFilling` through the loop, under the study's HV rule `stopping`)."""
    method = GapFilling(archive, search, budget, reference)
    stop = run_search(method, evaluator, progress=progress, folder=folder,
                      stop_rule=lambda: stopping.reason(archive.sequence, reference(), method.since))
    return FillOutcome(GapFillingSummary(method.evaluations, method.generation, stop), method.result())
