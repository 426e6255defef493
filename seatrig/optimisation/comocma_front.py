"""The whole front in one multi-objective search: COMO-CMA-ES (`comocma`, by pycma's authors).

COMO-CMA-ES (Touré, Hansen et al., GECCO 2019) runs `KERNELS` CMA-ES instances ("kernels")
that together maximise the hypervolume of their incumbents: each kernel minimises the
negative *uncrowded* hypervolume improvement of its candidates over the front of the other
kernels, so the kernels spread along the front instead of converging on one point. This
module drives `comocma.Sofomore`'s ask/tell (`ComoSearch`) on the design variables scaled to the unit
box, with the two criteria (travel, the study's criterion) scaled by the search box
`search_box` (the front's stiff end must lie in it: see there).

- Every evaluation goes through the study's `BatchEvaluator` (engine, journal) and into the
  study's `FrontArchive`; a candidate asked twice (kernels that start at the same point) is
  simulated once.
- The search is deterministic for a seed: pycma's and Sofomore's draws come from the
  search's own generator, and the candidates of an iteration are told in ask order whatever
  the number of workers. A resume replays it from the start through the one loop with every
  journaled evaluation reused (no simulation), which restores the search exactly.
- Stopping: the study's HV rule (`stopping.HypervolumeStopping`) over the whole run, with
  its window widened to two rounds of every kernel, the evaluation budget, or all kernels
  stopped (pycma's rules).
"""

from __future__ import annotations

from typing import Callable

import dataclasses

from .batch import BatchEvaluator
from .front import FrontArchive, front_progress, simulated
from .journal import journal_key
from .loop import run_search
from .objective import from_unit
from .protocol import Candidate, SearchMethod, own_generator, pycma_random_options
from .records import Evaluation, evaluations_of
from .results import ComoSummary
from .settings import SearchSettings
from .stopping import HypervolumeStopping

#: Kernels and their start step (unit box), from benchmarks/front_quality.py's measurements
#: (docs/optimisation.md, "The Pareto front"). One kernel is asked per iteration, as in COMO-CMA-ES
#: itself: Sofomore's ask of n > 1 kernels can pick one kernel twice when fewer than n are
#: left in its round (and its tell then fails), and one kernel's popsize candidates plus an
#: incumbent are enough work for a few workers.
KERNELS = 5
SIGMA0 = 0.25
#: Normalised criteria given to a failed (diverged) evaluation: far outside the search box.
FAILED_POINT = (10.0, 10.0)


def search_box(nominal: Evaluation, corners: list[Evaluation], key: str, travel_hi: float | None) -> tuple[float, float]:
    """The box (travel m, criterion) the kernels spread in: the given upper end of the travel
    range, else the largest travel of the nominal and corner designs; the largest criterion
    of those designs (the stiff end of the front has a criterion above the nominal design's,
    so the HV reference point itself would leave it out)."""
    done = [r for r in [nominal] + corners if simulated(r, key)]
    travel = travel_hi if travel_hi is not None else max(r.travel for r in done)
    return float(travel), float(max(r.value(key) for r in done))


class ComoSearch(SearchMethod):
    """COMO-CMA-ES as an ask/tell search (`protocol`): one kernel asked per iteration; the
    candidates a kernel asks again (kernels that start at the same point) are evaluated once;
    every evaluation goes into the study's `archive`. Stops when every kernel has stopped
    (pycma's rules) or the next iteration would exceed `search.budget`."""

    def __init__(self, archive: FrontArchive, search: SearchSettings, x_start, box: tuple[float, float],
                 kernels: int = KERNELS):
        import comocma
        self.archive, self.search, self.box, self.kernels = archive, search, box, kernels
        generator = own_generator(search.seed + 1)
        solvers = comocma.get_cmas(kernels * [list(map(float, x_start))], SIGMA0,
                                   {"bounds": [0.0, 1.0], "popsize": search.popsize,
                                    **pycma_random_options(generator),
                                    "verbose": -9, "verb_log": 0, "verb_disp": 0, "tolx": 1e-4})
        # (Sofomore's default update order draws from numpy's global generator: this one is the search's)
        self.moes = comocma.Sofomore(solvers, [1.0, 1.0], {"verb_log": 0, "verb_disp": 0, "archive": False,
                                                           "update_order": lambda i: generator.rand()})
        self.since, self.seen, self.generation = len(archive), {}, 0
        self._asked, self._out_of_budget = None, False

    @property
    def evaluations(self) -> int:
        return len(self.archive) - self.since

    def stop(self) -> str | None:
        if self._out_of_budget:
            return "budget"
        if self.moes.stop():
            return "every kernel stopped (pycma's rules)"
        return None

    def ask(self) -> list[Candidate]:
        X = self.moes.ask(1)
        keys = [journal_key("comocma", None, x) for x in X]
        new = list(dict.fromkeys(k for k in keys if k not in self.seen))
        if self.evaluations + len(new) > self.search.budget:
            self._out_of_budget = True
            return []
        self._asked = (X, keys)
        x_of = dict(zip(keys, X))
        return [Candidate(from_unit(x_of[k], self.search.bounds), k, tuple(float(v) for v in x_of[k])) for k in new]

    def tell(self, candidates, evaluations) -> None:
        X, keys = self._asked
        key = self.search.criterion_key
        for c, record in zip(candidates, evaluations_of(evaluations)):
            record = record.updated(method="comocma", iteration=self.generation + 1, x=list(c.x))
            self.seen[c.key] = record
            self.archive.add(record)
        travel_box, value_box = self.box
        F = []
        for k in keys:
            r = self.seen[k]
            F.append([r.travel / travel_box, r.value(key) / value_box] if simulated(r, key) else list(FAILED_POINT))
        self.moes.tell(X, F)
        self.generation += 1

    def progress(self) -> dict:
        return front_progress(self.archive, self.search, self.generation, self.evaluations, self.search.budget, None,
                              "COMO-CMA-ES")

    def result(self) -> list[Evaluation]:
        return list(self.seen.values())


@dataclasses.dataclass(frozen=True)
class ComoOutcome:
    """COMO-CMA-ES's `summary` and every evaluation it made (`records`, in order)."""

    summary: ComoSummary
    records: list[Evaluation]


def comocma_search(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings, x_start,
                   box: tuple[float, float], stopping: HypervolumeStopping,
                   reference: Callable[[], tuple[float, float] | None],
                   progress: Callable[[dict], None] | None = None, kernels: int = KERNELS,
                   folder=None) -> ComoOutcome:
    """Run COMO-CMA-ES (`ComoSearch`) through the loop until it stops; every evaluation goes
    into `archive`. `x_start`: the kernels' start in the unit box; `box`: `search_box`;
    `reference()`: the study's present HV reference point (for the stopping rule);
    `search.budget` caps the evaluations of this search, `search.seed` seeds it."""
    method = ComoSearch(archive, search, x_start, box, kernels)
    # COMO-CMA-ES moves one kernel per iteration: the front can rest for a few iterations while
    # the kernels spread (measured: a 24-evaluation window stopped it after 54-216 evaluations
    # at 87.5 % of the best-known HV), so the rule looks back over two rounds of every kernel.
    stopping = dataclasses.replace(stopping, window=max(stopping.window, 2 * kernels * (search.popsize + 1)))
    stop = run_search(method, evaluator, progress=progress, folder=folder,
                      stop_rule=lambda: stopping.reason(archive.sequence, reference(), method.since))
    return ComoOutcome(ComoSummary(kernels=method.kernels, iterations=method.generation, evaluations=method.evaluations,
                                   stop=stop, hv_window=stopping.window), method.result())
