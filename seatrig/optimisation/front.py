"""The front of a study: every successful evaluation in one non-dominated archive, and the
hypervolume (HV) that measures it.

Both criteria are minimised: the suspension travel s_tx (m) and the study's criterion (TFE,
or the VDV ratio). A record belongs in the front when it simulated (`simulated`: finite criterion
and travel; `feasible`, in a record, means that it meets its search's travel limit): a
design in the bounds always is one, and every such evaluation of a study,
whichever point's search made it, goes into the `FrontArchive`. The front reported is the
archive's non-dominated records; a Pareto point (one travel limit) is the archive's best
record within its limit (`FrontArchive.best_within`), so work done for one limit is never
lost for another.

The HV of a front is the area, in the (travel, criterion) plane, that its points dominate
inside the box bounded by the *reference point* (travel_ref m, criterion_ref): points
outside the box add nothing. `reference_point` gives the study's default, the upper end of
the travel range and the nominal design's criterion value. The area is computed by
`moarchiving` (by pycma's authors; exact arithmetic), in m x criterion units.
"""

from __future__ import annotations

import math
from typing import Iterable

from .records import Evaluation

#: The attainment curve is saved as HV after every this many evaluations (and after the last).
ATTAINMENT_STEP = 8


def _sorted_list(points, reference=None):
    from moarchiving import BiobjectiveNondominatedSortedList
    return BiobjectiveNondominatedSortedList([list(map(float, p)) for p in points],
                                             reference_point=None if reference is None else list(map(float, reference)))


def hypervolume(points: Iterable[tuple[float, float]], reference: tuple[float, float]) -> float:
    """The area dominated by `points` ((travel, criterion) pairs, both minimised) inside the
    box below `reference` (travel_ref, criterion_ref); 0 for no point inside it."""
    _check_reference(reference)
    front = _sorted_list([p for p in points if all(math.isfinite(v) for v in p)], reference)
    return float(front.hypervolume)


def _check_reference(reference) -> None:
    if len(reference) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in reference):
        raise ValueError(f"reference point {reference!r} must be two finite numbers (travel m, criterion)")


def reference_point(travel_range_hi: float, nominal_value: float | None) -> tuple[float, float]:
    """The study's HV reference point: (upper end of the travel range in m, the nominal
    design's criterion value); ValueError when the nominal design has no value (it failed)."""
    if nominal_value is None or not math.isfinite(nominal_value):
        raise ValueError("the nominal design has no criterion value, so the front has no reference point")
    return float(travel_range_hi), float(nominal_value)


def simulated(record: Evaluation, key: str) -> bool:
    """Whether an evaluation belongs in the front: it simulated (finite travel and
    criterion `key`)."""
    travel, value = record.travel, record.value(key)
    return travel is not None and value is not None and math.isfinite(travel) and math.isfinite(value)


class FrontArchive:
    """The non-dominated feasible evaluations of a study, in the order they were made.

    `add(record)` takes every evaluation (failed ones too: they count as evaluations);
    `front` is the non-dominated feasible records sorted by travel (of two records with
    the same travel and criterion the first is kept); `sequence` the (travel, criterion)
    pair of every evaluation in order (None for a failed one), from which `attainment`
    rebuilds HV after n evaluations for any reference point.
    """

    def __init__(self, key: str = "tfe"):
        self.key = key
        self.sequence: list[tuple[float, float] | None] = []
        self._front = _sorted_list([])  # each kept pair carries its record as moarchiving's `info`

    def __len__(self) -> int:
        """The number of evaluations added (failed ones included)."""
        return len(self.sequence)

    def add(self, record: Evaluation) -> bool:
        """Count `record` as an evaluation; keep it when it is feasible and not dominated
        (nor equal to a kept one). True when it was kept."""
        if not simulated(record, self.key):
            self.sequence.append(None)
            return False
        pair = (float(record.travel), float(record.value(self.key)))
        self.sequence.append(pair)
        return self._front.add(list(pair), info=record) is not None

    def extend(self, records: Iterable[Evaluation]) -> None:
        for record in records:
            self.add(record)

    @property
    def front(self) -> list[Evaluation]:
        """The non-dominated feasible records, by increasing travel (so decreasing criterion)."""
        return list(self._front.infos)

    def best_within(self, travel_limit: float | None) -> Evaluation | None:
        """The record of lowest criterion whose travel is at most `travel_limit` m (None: any
        travel), or None when no feasible record meets the limit. On a non-dominated front,
        that is the one of largest travel within the limit."""
        within = [r for r in self.front if travel_limit is None or r.travel <= travel_limit]
        return within[-1] if within else None

    def hypervolume(self, reference: tuple[float, float]) -> float:
        return hypervolume([(r.travel, r.value(self.key)) for r in self.front], reference)

    def attainment(self, reference: tuple[float, float], step: int = ATTAINMENT_STEP) -> list[tuple[int, float]]:
        """[(n, HV of the first n evaluations)] every `step` evaluations and at the last one."""
        _check_reference(reference)
        from moarchiving import BiobjectiveNondominatedSortedList
        running = BiobjectiveNondominatedSortedList(reference_point=list(map(float, reference)))
        curve = []
        for n, pair in enumerate(self.sequence, start=1):
            if pair is not None:
                running.add(list(pair))
            if n % step == 0 or n == len(self.sequence):
                curve.append((n, float(running.hypervolume)))
        return curve


def front_progress(archive: "FrontArchive", search, generation: int, evaluations: int, budget: int, point,
                   name: str) -> dict:
    """The progress line's information for a search of the whole front (COMO-CMA-ES, the
    surrogate search, the gap filling): its `name` (what the progress line calls it), round,
    evaluations and budget, and the front's best criterion value so far."""
    key = search.criterion_key
    best = min((r.value(key) for r in archive.front), default=None)
    return {"generation": generation, "evaluations": evaluations, "budget": budget,
            "best_feasible_tfe": best if key == "tfe" else None, "criterion": search.criterion,
            "best_feasible_value": best, "point": point, "travel_limit": None, "search": name}
