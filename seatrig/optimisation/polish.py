"""Polishing the named points: a short search at each travel limit, on the simulations themselves.

A search of the whole front (the surrogate's, COMO-CMA-ES's) spreads its evaluations along
the front by HV; a named point is the archive's best design within one travel limit, so it
is as good as the front happens to be just below that limit. The surrogate's criteria are
right to about 0.1 % TFE, the size of the named points' remaining shortfall, so the last
word at each limit goes to real simulations: one design per limit and round, all of them in
one batch per round.

Each round, for each limit (the softest first): `DRAWS` Gaussian draws of that limit's trust
region (standard deviation in the unit box, `SIGMA0` at first) around the archive's best design
within the limit (whichever search made it; the centre moves as any design finds a better
one), clipped to the box, less those within `surrogate.MIN_DISTANCE` of a design simulated or
picked already; the surrogate (`surrogate.fit`, refitted each round on every simulation so far)
predicts each draw's travel and criterion, and the draw predicted to meet the limit at the
lowest criterion is simulated (the first draw when none is predicted to meet it). A design is
a success when it meets the limit below its centre's criterion: the region widens by `UP`
after a success and narrows by `DOWN` otherwise, within `SIGMA_RANGE`. Every design goes into
the study's archive, so one polished for a limit can serve the next. (A plain (1+1)-ES step
without the surrogate's screen found almost no better design in 8 steps per limit.)

Deterministic for a given archive and seed (its own `numpy.random.Generator`), so a resume
replays it from the journal and a seeded study is the same with any number of workers.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .batch import BatchEvaluator
from .front import FrontArchive, front_progress, simulated
from .journal import journal_key
from .loop import run_search
from .objective import from_unit, in_bounds, to_unit
from .protocol import Candidate, SearchMethod
from .records import Evaluation, evaluations_of
from .results import PolishSummary
from .settings import SearchSettings
from .surrogate import MIN_DISTANCE, fit

#: Evaluations per travel limit by default (the study's 10 limits: 80 in all, within the
#: default study's 800 with the surrogate's 600 and the gap filling's 96).
DEFAULT_POLISH_PER_LIMIT = 8
#: The trust region of each limit (the standard deviation of its draws, unit box): the first,
#: the factors after a success and a failure, its range; and the draws the surrogate screens.
SIGMA0 = 0.03
UP = 1.5
DOWN = 0.6
SIGMA_RANGE = (0.002, 0.2)
DRAWS = 256
#: Which stream of the study's seed the polish draws from (the surrogate's is the seed itself).
STREAM = 7


class LimitPolish(SearchMethod):
    """The named points' polish as an ask/tell search (`protocol`): each round one design per
    travel limit of `limits` (m, the study's), until `budget` evaluations are spent (the last
    round cut to what is left, from the softest limit down) or no limit has a design within
    it. `prior`: every evaluation of the study so far (the surrogate's data)."""

    def __init__(self, archive: FrontArchive, search: SearchSettings, limits: list[float], budget: int,
                 prior: list[Evaluation] = ()):
        self.archive, self.search, self.limits, self.budget = archive, search, list(limits), budget
        self.generator = np.random.default_rng([search.seed, STREAM])
        self.sigma = [SIGMA0] * len(self.limits)
        self.since, self.records, self.generation = len(archive), [], 0
        key = search.criterion_key
        known = [r for r in prior if in_bounds(r.design, search.bounds) and simulated(r, key)]
        self.x = [to_unit(r.design, search.bounds) for r in known]
        self.y = [(r.travel, r.value(key)) for r in known]
        self._pending: list[tuple[int, float]] = []  # (limit index, its centre's criterion) of each candidate
        self._nothing = False

    @property
    def evaluations(self) -> int:
        return len(self.archive) - self.since

    def stop(self) -> str | None:
        if self._nothing:
            return "no design meets any travel limit"
        if self.budget - self.evaluations <= 0:
            return "budget"
        return None

    def ask(self) -> list[Candidate]:
        from scipy.spatial import cKDTree
        key, bounds = self.search.criterion_key, self.search.bounds
        left = self.budget - self.evaluations
        model = fit(np.array(self.x), np.array(self.y))
        candidates, picked, self._pending = [], [], []
        for i in reversed(range(len(self.limits))):  # the softest limit first
            if len(candidates) == left:
                break
            centre = self.archive.best_within(self.limits[i])
            if centre is None:
                continue
            c = to_unit(centre.design, bounds)
            draws = np.clip(c + self.sigma[i] * self.generator.standard_normal((DRAWS, len(c))), 0.0, 1.0)
            near, _ = cKDTree(np.vstack([self.x, picked]) if picked else np.array(self.x)).query(draws)
            draws = draws[near > MIN_DISTANCE]
            if len(draws) == 0:
                continue
            travel, value = model(draws).T
            value = np.where(travel <= self.limits[i], value, np.inf)
            x = draws[int(np.argmin(value))] if np.isfinite(value).any() else draws[0]
            picked.append(x)
            self._pending.append((i, centre.value(key)))
            candidates.append(Candidate(from_unit(x, bounds), journal_key("polish", i + 1, x),
                                        tuple(float(v) for v in x)))
        if not candidates:
            self._nothing = True
        return candidates

    def tell(self, candidates, evaluations) -> None:
        key = self.search.criterion_key
        self.generation += 1
        for c, record, (i, centre_value) in zip(candidates, evaluations_of(evaluations), self._pending):
            record = record.updated(kind="polish", point=i + 1, generation=self.generation, x=list(c.x))
            ok = simulated(record, key)
            success = ok and record.travel <= self.limits[i] and record.value(key) < centre_value
            self.sigma[i] = float(np.clip(self.sigma[i] * (UP if success else DOWN), *SIGMA_RANGE))
            if ok:
                self.x.append(np.asarray(c.x, float))
                self.y.append((record.travel, record.value(key)))
            self.records.append(record)
            self.archive.add(record)

    def progress(self) -> dict:
        return front_progress(self.archive, self.search, self.generation, self.evaluations, self.budget, "polish",
                              "limit polish")

    def result(self) -> list[Evaluation]:
        return self.records


@dataclasses.dataclass(frozen=True)
class PolishOutcome:
    """The polish's `summary` and every evaluation it made (`records`, in order)."""

    summary: PolishSummary
    records: list[Evaluation]


def polish_limits(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings, limits: list[float],
                  budget: int, prior: list[Evaluation] = (), progress=None, folder=None) -> PolishOutcome:
    """Spend up to `budget` evaluations polishing the archive's best design within each of
    `limits` (`LimitPolish` through the loop); every evaluation goes into `archive`."""
    method = LimitPolish(archive, search, limits, budget, prior)
    stop = run_search(method, evaluator, progress=progress, folder=folder)
    return PolishOutcome(PolishSummary(method.evaluations, method.generation, stop,
                                       [round(s, 6) for s in method.sigma]), method.result())
