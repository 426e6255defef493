"""The whole front by a surrogate: `pareto --method surrogate`.

A space-filling start, then rounds of: fit a surrogate of both criteria, find the front the
surrogate predicts, simulate where the prediction adds the most hypervolume (HV), refit.

- Start: `initial_size(budget)` scrambled Sobol points (`scipy.stats.qmc.Sobol`) over the
  unit box of the design variables (`INITIAL`, 64, for a budget of 128 or more), simulated in
  one batch.
- Surrogate: one `scipy.interpolate.RBFInterpolator` (thin-plate spline, quadratic polynomial)
  of (travel, criterion) over the unit box, fitted on every simulated design of the study
  (the nominal when it is in the bounds, the 16 corners and this search's own), both
  criteria scaled by the search box (`comocma_front.search_box`, as COMO-CMA-ES's are).
- The predicted front: the surrogate at a pool of `GLOBAL_POOL` Sobol points and
  `LOCAL_POOL` points around the archive's non-dominated designs (Gaussian steps of
  `LOCAL_STEPS`, and the midpoints of neighbouring ones): cheap to evaluate by thousands.
- Each round (`search.popsize` designs): greedily the pool point whose predicted pair adds
  the most HV to the archive's front (in the search box, the picks of the round counted as
  predicted), then `EXPLORE` of exploration: the pool point the predicted front holds (within
  `EXPLORE_TOLERANCE` of it) farthest from every simulated design, where the surrogate knows
  least; and one step of a (1+1)-ES at the soft end (`SOFT_SIGMA0`): a Gaussian step from the
  lowest-criterion design simulated so far, on the simulations themselves, since the
  surrogate is least right at the box's edges, where the soft end's optimum lies. Every
  simulation goes into the study's archive; the next round refits on it.

Every evaluation runs through the one loop (`loop.run_search`), its engine and journal. The
search's randomness is its own `numpy.random.Generator` (`numpy.random.default_rng(seed)`);
the designs of a round depend on the evaluations told so far, in ask order, alone, so a
seeded search is the same with any number of workers, and a resume replays it from the
journal exactly. Stopping: the budget, or the study's HV rule (not over the Sobol start: it
is no search yet), with its window widened to `HV_WINDOW_ROUNDS` rounds.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from .batch import BatchEvaluator
from .front import FrontArchive, front_progress, simulated
from .journal import journal_key
from .loop import run_search
from .objective import from_unit, in_bounds, to_unit
from .protocol import Candidate, SearchMethod
from .records import Evaluation, evaluations_of
from .results import SurrogateSummary
from .settings import SearchSettings
from .stopping import HypervolumeStopping

#: The Sobol start (a power of 2, as Sobol points balance best), and the prediction's pool:
#: Sobol points over the box and points around the archive's front (Gaussian steps of
#: these sizes, unit box), re-drawn each round.
INITIAL = 64
GLOBAL_POOL = 512
LOCAL_POOL = 1536
LOCAL_STEPS = (0.01, 0.04, 0.12)
#: Exploration designs per round, and how near the predicted front (scaled criterion) a pool
#: point must be predicted to be a candidate for it.
EXPLORE = 1
EXPLORE_TOLERANCE = 0.01
#: The surrogate's polynomial: quadratic. Measured on the shock floor's soft end, whose optimum
#: sits at a corner of the box (the softest spring, the longest orifice, the least friction):
#: fitted on one search's 713 designs, the linear one predicted TFE 0.920 there against the
#: simulated 0.901 (mean error 0.0015 over 400 designs of the best-known runs), the quadratic
#: one 0.912 (0.0009); with it that search (seed 0, no HV rule) went from 98.3 to 99.8 % of the
#: best-known front's HV.
POLYNOMIAL_DEGREE = 2
#: Pool points closer than this (unit box) to a simulated design are not asked again.
MIN_DISTANCE = 1e-6
#: The soft end's own step, one design per round: a (1+1)-ES on the simulations themselves
#: from the lowest-criterion design simulated so far, its step size (unit box) starting at
#: `SOFT_SIGMA0`, times `SOFT_UP` after a step that lowered the criterion and `SOFT_UP ** -0.25`
#: after one that did not (the 1/5 success rule), kept within `SOFT_SIGMA_RANGE`; a step that
#: would land on a simulated design (clipped back onto a corner) is drawn again, `SOFT_DRAWS`
#: times at most, then the round does without it.
SOFT_SIGMA0 = 0.1
SOFT_UP = 1.5
SOFT_SIGMA_RANGE = (0.002, 0.3)
SOFT_DRAWS = 8
#: The HV rule looks back over at least this many rounds: the surrogate's progress comes in
#: bursts (on the shock floor, 3 seeds: over three rounds the searches stopped after 425-481
#: evaluations at 98.6-99.4 % of the best-known HV, over eight after 569-641 at 99.1-99.7 %).
HV_WINDOW_ROUNDS = 8


def initial_size(budget: int) -> int:
    """The Sobol start of a search of `budget` evaluations: `INITIAL`, or the largest power of
    2 at most half the budget (Sobol points balance best in powers of 2), at least 1."""
    size = 1
    while size * 2 <= min(INITIAL, budget // 2):
        size *= 2
    return size


def hv_improvements(front: np.ndarray, points: np.ndarray, reference: tuple[float, float]) -> np.ndarray:
    """The HV each of `points` ((m, 2), both minimised) would add to `front` ((n, 2), non-dominated,
    by increasing first coordinate) inside the box below `reference`: the box between the point
    and the reference, less what the front already dominates of it."""
    rx, ry = reference
    px, py = points[:, :1], points[:, 1:]
    box = np.clip(rx - px[:, 0], 0.0, None) * np.clip(ry - py[:, 0], 0.0, None)
    if len(front) == 0:
        return box
    # the front clipped to the point's box: a staircase of strips (x_i, x_i+1) x (y_i, ry)
    fx = np.minimum(np.maximum(front[None, :, 0], px), rx)
    fy = np.minimum(np.maximum(front[None, :, 1], py), ry)
    after = np.concatenate([fx[:, 1:], np.full((len(points), 1), rx)], axis=1)
    overlap = np.sum((after - fx) * (ry - fy), axis=1)
    inside = (px[:, 0] < rx) & (py[:, 0] < ry)
    return np.where(inside, np.clip(box - overlap, 0.0, None), 0.0)


def non_dominated_rows(pairs: np.ndarray) -> np.ndarray:
    """The non-dominated rows of `pairs` ((n, 2), both minimised; of equal rows one), by
    increasing first coordinate."""
    if len(pairs) == 0:
        return pairs.reshape(0, 2)
    order = np.lexsort((pairs[:, 1], pairs[:, 0]))
    kept, best = [], np.inf
    for i in order:
        if pairs[i, 1] < best:
            kept.append(i)
            best = pairs[i, 1]
    return pairs[kept]


def fit(x: np.ndarray, y: np.ndarray):
    """The RBF surrogate of `y` ((n, 2)) over unit-box designs `x` ((n, d)): thin-plate
    spline with a quadratic polynomial (`POLYNOMIAL_DEGREE`; linear while there are fewer
    designs than a quadratic has terms), interpolating; a tiny smoothing where the
    interpolation matrix is singular (designs that nearly repeat)."""
    from scipy.interpolate import RBFInterpolator
    d = x.shape[1]
    degree = POLYNOMIAL_DEGREE if len(x) >= (d + 1) * (d + 2) // 2 else 1
    try:
        return RBFInterpolator(x, y, kernel="thin_plate_spline", degree=degree)
    except np.linalg.LinAlgError:
        return RBFInterpolator(x, y, kernel="thin_plate_spline", degree=degree, smoothing=1e-9)


class SurrogateCore:
    """The method on plain numbers: designs in the unit box of `dimensions`, told their two
    criteria (already scaled: the reference box is (1, 1)) or None for a failure; `ask(n)`
    gives the next n designs. `generator`: its own numpy Generator. Kept apart from the study
    so it can run on any two-objective function (the tests' analytic one)."""

    def __init__(self, dimensions: int, generator: np.random.Generator, initial: int = INITIAL,
                 prior_x=(), prior_y=()):
        self.dimensions, self.generator = dimensions, generator
        self.x: list[np.ndarray] = [np.asarray(v, float) for v in prior_x]
        self.y: list[np.ndarray | None] = [None if v is None else np.asarray(v, float) for v in prior_y]
        self._start = list(self._sobol(initial)) if initial else []
        self.rounds = 0
        self.soft_sigma, self._soft = SOFT_SIGMA0, None

    def _sobol(self, n: int) -> np.ndarray:
        """`n` points of a Sobol sequence scrambled afresh from the generator (each draw a
        whole sequence's first n, so a power of 2 keeps its balance)."""
        from scipy.stats import qmc
        return qmc.Sobol(self.dimensions, scramble=True, seed=self.generator).random(n)

    def tell(self, x, y) -> None:
        for xi, yi in zip(x, y):
            if self._soft is not None and np.array_equal(np.asarray(xi, float), self._soft[0]):
                success = yi is not None and yi[1] < self._soft[1]
                self.soft_sigma = float(np.clip(self.soft_sigma * (SOFT_UP if success else SOFT_UP ** -0.25),
                                                *SOFT_SIGMA_RANGE))
                self._soft = None
            self.x.append(np.asarray(xi, float))
            self.y.append(None if yi is None else np.asarray(yi, float))

    def front(self) -> np.ndarray:
        ok = [y for y in self.y if y is not None]
        return non_dominated_rows(np.array(ok).reshape(-1, 2))

    def ask(self, n: int) -> list[np.ndarray]:
        """The next `n` designs: the Sobol start first (all of it in one round), then the
        surrogate's picks."""
        self.rounds += 1
        if self._start:
            start, self._start = self._start, []
            return [np.asarray(v, float) for v in start]
        done = [(x, y) for x, y in zip(self.x, self.y) if y is not None]
        X = np.array([x for x, _ in done])
        Y = np.array([y for _, y in done])
        model = fit(X, Y)
        pool = self._pool(X, Y)
        # no design asked twice, none nearer a simulated one than MIN_DISTANCE
        from scipy.spatial import cKDTree
        asked = cKDTree(np.array(self.x))
        soft = self._soft_step(X, Y, asked) if n >= 3 else None
        if soft is not None:
            n -= 1
        near, _ = asked.query(pool)
        pool, distance = pool[near > MIN_DISTANCE], near[near > MIN_DISTANCE]
        predicted = model(pool)
        front = non_dominated_rows(Y)
        picks, free = [], np.ones(len(pool), dtype=bool)
        exploit = max(n - EXPLORE, 1) if n > 1 else 1
        for _ in range(exploit):
            gain = np.where(free, hv_improvements(front, predicted, (1.0, 1.0)), -1.0)
            i = int(np.argmax(gain))
            if gain[i] <= 0:
                break
            picks.append(i)
            free[i] = False
            front = non_dominated_rows(np.vstack([front, predicted[i]]))
        # exploration: near the predicted front, far from what was simulated
        loose = non_dominated_rows(np.vstack([non_dominated_rows(Y), predicted]))
        while len(picks) < n and free.any():
            slack = hv_improvements(loose - [0.0, EXPLORE_TOLERANCE], predicted, (1.0, 1.0)) > 0
            eligible = free & slack
            if not eligible.any():
                eligible = free
            i = int(np.argmax(np.where(eligible, distance, -1.0)))
            picks.append(i)
            free[i] = False
            distance = np.minimum(distance, np.sqrt(((pool - pool[i]) ** 2).sum(axis=1)))
        return [pool[i] for i in picks] + ([soft] if soft is not None else [])

    def _soft_step(self, X: np.ndarray, Y: np.ndarray, asked) -> np.ndarray | None:
        """One step of the soft end's (1+1)-ES: a Gaussian step of `soft_sigma` from the
        lowest-criterion design simulated so far, clipped to the box; None when `SOFT_DRAWS`
        draws all land on an asked design."""
        best = int(np.argmin(Y[:, 1]))
        for _ in range(SOFT_DRAWS):
            step = np.clip(X[best] + self.soft_sigma * self.generator.standard_normal(self.dimensions), 0.0, 1.0)
            if asked.query(step)[0] > MIN_DISTANCE:
                self._soft = (step, float(Y[best, 1]))
                return step
        return None

    def _pool(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Where the surrogate is looked at this round: Sobol points over the box, Gaussian
        steps around the non-dominated simulated designs, and their neighbours' midpoints."""
        g = self.generator
        on_front = _front_indices(Y)
        centres = X[on_front]
        steps = np.array(LOCAL_STEPS)[g.integers(len(LOCAL_STEPS), size=LOCAL_POOL)]
        local = centres[g.integers(len(centres), size=LOCAL_POOL)] + \
            steps[:, None] * g.standard_normal((LOCAL_POOL, self.dimensions))
        midpoints = (centres[1:] + centres[:-1]) / 2 if len(centres) > 1 else np.empty((0, self.dimensions))
        pool = np.vstack([self._sobol(GLOBAL_POOL), np.clip(local, 0.0, 1.0), midpoints])
        return pool


def _front_indices(Y: np.ndarray) -> list[int]:
    """The indices of `Y`'s non-dominated rows, by increasing first coordinate."""
    order = np.lexsort((Y[:, 1], Y[:, 0]))
    kept, best = [], np.inf
    for i in order:
        if Y[i, 1] < best:
            kept.append(int(i))
            best = Y[i, 1]
    return kept


class SurrogateSearch(SearchMethod):
    """The surrogate-assisted search as an ask/tell search (`protocol`): the Sobol start in
    one round, then rounds of `search.popsize` designs; every evaluation goes into the study's
    `archive`. Stops when `search.budget` evaluations are spent (the last round cut to what is
    left) or the surrogate finds no design to ask."""

    def __init__(self, archive: FrontArchive, search: SearchSettings, box: tuple[float, float],
                 prior: list[Evaluation] = (), initial: int | None = None):
        self.archive, self.search, self.box = archive, search, box
        key = search.criterion_key
        known = [r for r in prior if in_bounds(r.design, search.bounds)]
        self.initial = initial_size(search.budget) if initial is None else min(initial, search.budget)
        self.core = SurrogateCore(len(search.bounds.variables), np.random.default_rng(search.seed), self.initial,
                                  [to_unit(r.design, search.bounds) for r in known],
                                  [self._scaled(r) if simulated(r, key) else None for r in known])
        self.since, self.records, self.generation = len(archive), [], 0
        self._done = None

    def _scaled(self, record: Evaluation):
        return (record.travel / self.box[0], record.value(self.search.criterion_key) / self.box[1])

    @property
    def evaluations(self) -> int:
        return len(self.archive) - self.since

    def stop(self) -> str | None:
        if self._done:
            return self._done
        if self.search.budget - self.evaluations <= 0:
            return "budget"
        return None

    def ask(self) -> list[Candidate]:
        left = self.search.budget - self.evaluations
        X = self.core.ask(min(self.search.popsize, left))[:left]
        if not X:
            self._done = "the surrogate found no design to ask"
            return []
        return [Candidate(from_unit(x, self.search.bounds), journal_key("surrogate", None, x),
                          tuple(float(v) for v in x)) for x in X]

    def tell(self, candidates, evaluations) -> None:
        key = self.search.criterion_key
        self.generation += 1
        told = []
        for c, record in zip(candidates, evaluations_of(evaluations)):
            record = record.updated(method="surrogate", iteration=self.generation, x=list(c.x))
            self.records.append(record)
            self.archive.add(record)
            told.append(self._scaled(record) if simulated(record, key) else None)
        self.core.tell([c.x for c in candidates], told)

    def progress(self) -> dict:
        return front_progress(self.archive, self.search, self.generation, self.evaluations, self.search.budget, None,
                              "surrogate")

    def result(self) -> list[Evaluation]:
        return self.records


@dataclasses.dataclass(frozen=True)
class SurrogateOutcome:
    """The surrogate search's `summary` and every evaluation it made (`records`, in order)."""

    summary: SurrogateSummary
    records: list[Evaluation]


def surrogate_search(evaluator: BatchEvaluator, archive: FrontArchive, search: SearchSettings,
                     box: tuple[float, float], stopping: HypervolumeStopping,
                     reference: Callable[[], tuple[float, float] | None], prior: list[Evaluation] = (),
                     progress: Callable[[dict], None] | None = None, folder=None,
                     initial: int | None = None) -> SurrogateOutcome:
    """Run `SurrogateSearch` through the loop until it stops; every evaluation goes into
    `archive`. `box`: `comocma_front.search_box`; `prior`: the study's nominal and corner
    evaluations (the surrogate's first data besides the Sobol start); `reference()`: the
    study's present HV reference point (for the stopping rule); `search.budget` caps this
    search's evaluations, `search.seed` seeds it; `initial`: the Sobol start's size (None:
    `initial_size(search.budget)`)."""
    method = SurrogateSearch(archive, search, box, prior, initial)
    stopping = dataclasses.replace(stopping, window=max(stopping.window, HV_WINDOW_ROUNDS * search.popsize))
    # the Sobol start is no search yet: the rule looks only at the rounds after it
    stop = run_search(method, evaluator, progress=progress, folder=folder,
                      stop_rule=lambda: stopping.reason(archive.sequence, reference(), method.since + method.initial))
    return SurrogateOutcome(SurrogateSummary(initial=method.initial, rounds=method.generation,
                                             evaluations=method.evaluations, stop=stop, hv_window=stopping.window),
                            method.result())
