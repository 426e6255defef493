"""The whole front in one multi-objective search: COMO-CMA-ES (`comocma`, by pycma's authors).

COMO-CMA-ES (Touré, Hansen et al., GECCO 2019) runs `KERNELS` CMA-ES instances ("kernels")
that together maximise the hypervolume of their incumbents: each kernel minimises the
negative *uncrowded* hypervolume improvement of its candidates over the front of the other
kernels, so the kernels spread along the front instead of converging on one point. This
module drives `comocma.Sofomore`'s ask/tell loop on the design variables scaled to the unit
box, with the two criteria (travel, the study's criterion) scaled by the search box
`search_box` (the front's stiff end must lie in it: see there).

- Every evaluation goes through the study's `BatchEvaluator` (engine, journal) and into the
  study's `FrontArchive`; a candidate asked twice (kernels that start at the same point) is
  simulated once.
- The loop is deterministic for a seed: pycma's and Sofomore's draws come from the run's
  own numpy random state, and the candidates of an iteration are told in ask order whatever
  the number of workers. A resume replays the loop from the start with every journaled
  evaluation reused (no simulation), which restores the search exactly: the journal is the
  checkpoint.
- Stopping: the study's HV rule (`stopping.HypervolumeStopping`) over the whole run, with
  its window widened to two rounds of every kernel, the evaluation budget, or all kernels
  stopped (pycma's rules).
"""

from __future__ import annotations

from typing import Callable

import dataclasses

import numpy as np

from .batch import BatchEvaluator
from .checkpoint import random_state
from .front import FrontArchive, is_feasible
from .journal import journal_key
from .objective import from_unit
from .settings import SearchSettings
from .stopping import HypervolumeStopping

#: Kernels and their start step (unit box), from scripts/front_quality.py's measurements
#: (README, "The Pareto front"). One kernel is asked per iteration, as in COMO-CMA-ES
#: itself: Sofomore's ask of n > 1 kernels can pick one kernel twice when fewer than n are
#: left in its round (and its tell then fails), and one kernel's popsize candidates plus an
#: incumbent are enough work for a few workers.
KERNELS = 5
SIGMA0 = 0.25
#: Normalised criteria given to a failed (diverged) evaluation: far outside the search box.
FAILED_POINT = (10.0, 10.0)


def search_box(nominal: dict, corners: list[dict], key: str, travel_hi: float | None) -> tuple[float, float]:
    """The box (travel m, criterion) the kernels spread in: the given upper end of the travel
    range, else the largest travel of the nominal and corner designs; the largest criterion
    of those designs (the stiff end of the front has a criterion above the nominal design's,
    so the HV reference point itself would leave it out)."""
    simulated = [r for r in [nominal] + corners if is_feasible(r, key)]
    travel = travel_hi if travel_hi is not None else max(r["travel"] for r in simulated)
    return float(travel), float(max(r[key] for r in simulated))


def comocma_search(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings, x_start,
                   box: tuple[float, float], stopping: HypervolumeStopping,
                   reference: Callable[[], tuple[float, float] | None],
                   progress: Callable[[dict], None] | None = None, kernels: int = KERNELS) -> dict:
    """Run COMO-CMA-ES until it stops; every evaluation goes into `archive`. `x_start`: the
    kernels' start in the unit box; `box`: `search_box`; `reference()`: the study's present
    HV reference point (for the stopping rule); `search.budget` caps the evaluations of this
    search, `search.seed` seeds it. Returns {evaluations, iterations, stop}."""
    import comocma
    key = search.criterion_key
    state = {"np_random": np.random.RandomState(search.seed).get_state()}
    with random_state(state):
        solvers = comocma.get_cmas(kernels * [list(map(float, x_start))], SIGMA0,
                                   {"bounds": [0.0, 1.0], "popsize": search.popsize, "seed": search.seed + 1,
                                    "verbose": -9, "verb_log": 0, "verb_disp": 0, "tolx": 1e-4})
        moes = comocma.Sofomore(solvers, [1.0, 1.0], {"verb_log": 0, "verb_disp": 0, "archive": False})
    # COMO-CMA-ES moves one kernel per iteration: the front can rest for a few iterations while
    # the kernels spread (measured: a 24-evaluation window stopped it after 54-216 evaluations
    # at 87.5 % of the best-known HV), so the rule looks back over two rounds of every kernel.
    stopping = dataclasses.replace(stopping, window=max(stopping.window, 2 * kernels * (search.popsize + 1)))
    since, seen, iterations, stop = len(archive), {}, 0, None
    travel_box, value_box = box
    while True:
        if moes.stop():
            stop = "every kernel stopped (pycma's rules)"
            break
        stop = stopping.reason(archive.sequence, reference(), since)
        if stop:
            break
        with random_state(state):
            X = moes.ask(1)
        keys = [journal_key("comocma", None, x) for x in X]
        new = list(dict.fromkeys(k for k in keys if k not in seen))
        if len(archive) - since + len(new) > search.budget:
            stop = "budget"
            break
        designs = {k: from_unit(x, search.bounds) for k, x in zip(keys, X)}
        for k, record in zip(new, evaluator([designs[k] for k in new], new)):
            x = np.asarray(X[keys.index(k)])
            record.update(method="comocma", iteration=iterations + 1, x=[float(v) for v in x])
            seen[k] = record
            archive.add(record)
        F = []
        for k in keys:
            r = seen[k]
            F.append([r["travel"] / travel_box, r[key] / value_box] if is_feasible(r, key) else list(FAILED_POINT))
        with random_state(state):
            moes.tell(X, F)
        iterations += 1
        if progress is not None:
            front = archive.front
            best = min((r[key] for r in front), default=None)
            progress({"generation": iterations, "evaluations": len(archive) - since, "budget": search.budget,
                      "best_feasible_tfe": best if key == "tfe" else None, "criterion": search.criterion,
                      "best_feasible_value": best, "point": None, "travel_limit": None})
    return {"evaluations": len(archive) - since, "iterations": iterations, "stop": stop,
            "records": list(seen.values()), "kernels": kernels, "hv_window": stopping.window}

