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

from typing import Callable

from .batch import BatchEvaluator
from .front import FrontArchive
from .journal import journal_key
from .objective import from_unit, to_unit
from .settings import SearchSettings
from .stopping import HypervolumeStopping

#: Evaluations of the gap filling by default (from scripts/front_quality.py's measurements:
#: README, "The Pareto front"), in rounds of the search's population.
DEFAULT_FILL_BUDGET = 96


def gaps(front: list[dict], key: str, reference: tuple[float, float] | None) -> list[tuple[float, int]]:
    """(HV the staircase leaves out between front[i] and front[i + 1] inside the reference box,
    i) for every neighbouring pair with a positive gap, largest first."""
    found = []
    for i, (a, c) in enumerate(zip(front, front[1:])):
        if reference is None:
            width, height = c["travel"] - a["travel"], a[key] - c[key]
        else:
            width = min(c["travel"], reference[0]) - a["travel"]
            height = min(a[key], reference[1]) - c[key]
        if width > 0 and height > 0:
            found.append((width * height, i))
    return sorted(found, key=lambda g: (-g[0], g[1]))


def fill_gaps(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings, budget: int,
              stopping: HypervolumeStopping, reference: Callable[[], tuple[float, float] | None],
              progress: Callable[[dict], None] | None = None) -> dict:
    """Spend up to `budget` evaluations on the midpoints of the front's largest gaps; returns
    {evaluations, rounds, stop, records}."""
    key, bounds = search.criterion_key, search.bounds
    since, tried, records, rounds, stop = len(archive), set(), [], 0, "budget"
    while True:
        left = budget - (len(archive) - since)
        if left <= 0:
            break
        stop = stopping.reason(archive.sequence, reference(), since)
        if stop:
            break
        front = archive.front
        pairs = []
        for _, i in gaps(front, key, reference()):
            pair = (tuple(front[i]["design"].values()), tuple(front[i + 1]["design"].values()))
            if pair not in tried:
                pairs.append((i, pair))
            if len(pairs) == min(search.popsize, left):
                break
        if not pairs:
            stop = "no gap of the front is left to fill"
            break
        xs = []
        for i, pair in pairs:
            tried.add(pair)
            xs.append((to_unit(front[i]["design"], bounds) + to_unit(front[i + 1]["design"], bounds)) / 2)
        rounds += 1
        evaluated = evaluator([from_unit(x, bounds) for x in xs], [journal_key("fill", None, x) for x in xs])
        for record, x in zip(evaluated, xs):
            record.update(kind="fill", generation=rounds, x=[float(v) for v in x])
            records.append(record)
            archive.add(record)
        if progress is not None:
            best = min((r[key] for r in archive.front), default=None)
            progress({"generation": rounds, "evaluations": len(archive) - since, "budget": budget,
                      "best_feasible_tfe": best if key == "tfe" else None, "criterion": search.criterion,
                      "best_feasible_value": best, "point": "fill", "travel_limit": None})
        stop = "budget"
    return {"evaluations": len(archive) - since, "rounds": rounds, "stop": stop, "records": records}
