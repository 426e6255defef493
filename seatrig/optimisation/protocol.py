"""The ask/tell protocol every search of seatrig implements (as pycma's `OOOptimizer`).

A search method proposes candidates (`ask`), is told their evaluations in the order it asked
(`tell`), says when and why it is done (`stop`) and what it found (`result`). It never
evaluates anything itself: `loop.run_search` owns the evaluation (the engine and the journal),
the progress lines, the study's stopping rule and Ctrl-C. The methods: the ε-constraint CMA-ES
of one travel limit (`cmaes.CmaesSearch`), COMO-CMA-ES (`comocma_front.ComoSearch`), the
surrogate-assisted search (`surrogate.SurrogateSearch`), the gap
filling (`gap_filling.GapFilling`), the seated-body fit (`identification.body.BodyFit`) and a
fixed list of designs (`FixedDesigns`: the nominal and corner designs, the named points).

Each method draws its random numbers from its own `numpy.random.RandomState` (pycma's `randn`
option; the surrogate search: its own `numpy.random.Generator`), never from numpy's global state, so two searches in one process cannot disturb each
other and a seeded search gives the same candidates wherever it runs.
"""

from __future__ import annotations

import abc
import dataclasses

import numpy as np

from .journal import journal_key


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One design to evaluate: `design` (SI units; for the body fit the fitted parameters'
    values by name), its journal `key` (`journal.journal_key`), the unit-box sample `x` the
    method drew (None for designs given in SI units), the `parameters` to evaluate it with
    when they are not the run's own (a tolerance sample's), and whether the full record is
    wanted (`full`: exposure, max |u|, end-stop contact)."""

    design: dict
    key: str | None = None
    x: tuple | None = None
    parameters: object | None = None
    full: bool = False


class SearchMethod(abc.ABC):
    """ask / tell / stop / result; see the module docstring."""

    #: completed ask/tell rounds (generations, iterations); OptimisationInterrupted names it
    generation: int = 0

    @abc.abstractmethod
    def stop(self) -> str | None:
        """Why the search is done (a sentence), or None to go on. Asked before each `ask`."""

    @abc.abstractmethod
    def ask(self) -> list[Candidate]:
        """The next candidates. An empty list only when the method has just decided to stop
        (its `stop` then says why)."""

    @abc.abstractmethod
    def tell(self, candidates: list[Candidate], evaluations: list[dict]) -> None:
        """The evaluations of the last `ask`, in its order."""

    def measure(self, candidates: list[Candidate], evaluations: list[dict], evaluate) -> list[dict]:
        """A second stage of evaluation before `tell` (the tolerance Monte Carlo of the
        candidates that pass its screen); `evaluate(candidates)` evaluates more designs on the
        same engine and journal. The default: the evaluations as they are."""
        return evaluations

    def progress(self) -> dict | None:
        """What the progress line shows after a round (None: nothing)."""
        return None

    @abc.abstractmethod
    def result(self):
        """What the search found, once `stop` gave a reason."""


class FixedDesigns(SearchMethod):
    """A given list of candidates, evaluated in one round (the study's nominal and corner
    designs, the named points' final simulations): so that every evaluation of seatrig, also
    a single one, goes through the one loop."""

    def __init__(self, candidates: list[Candidate], measure=None):
        self.candidates = list(candidates)
        self.evaluations: list | None = None
        self._measure = measure  # a second stage (the nominal design's tolerance Monte Carlo), or None

    def measure(self, candidates, evaluations, evaluate):
        return self._measure(candidates, evaluations, evaluate) if self._measure else evaluations

    def stop(self) -> str | None:
        return "evaluated" if self.evaluations is not None or not self.candidates else None

    def ask(self) -> list[Candidate]:
        return self.candidates

    def tell(self, candidates, evaluations) -> None:
        self.evaluations = list(evaluations)

    def result(self) -> list[dict]:
        return self.evaluations or []


def designs_as_candidates(kind: str, point, designs: list[dict], values, full: bool = False) -> list[Candidate]:
    """Candidates of `designs` keyed (`journal_key(kind, point, values(design))`)."""
    return [Candidate(dict(d), journal_key(kind, point, values(d)), full=full) for d in designs]


def own_generator(seed: int) -> np.random.RandomState:
    """The random generator of one search: pycma's `seed` option would seed numpy's global
    generator with `seed`; this is the same stream, but the search's own (seatrig passes
    seed + 1 to pycma, whose seed 0 means "from the clock")."""
    return np.random.RandomState(seed)


def pycma_random_options(generator: np.random.RandomState) -> dict:
    """pycma options that make it draw from `generator` and leave numpy's global state alone
    (`seed` NaN: "do nothing"; `randn`: its one source of samples)."""
    return {"seed": float("nan"), "randn": generator.randn}
