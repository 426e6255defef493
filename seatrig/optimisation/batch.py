"""Evaluating batches of designs on an engine (any `concurrent.futures` executor, see
`seatrig.executors`), journaling each result as it completes and reusing journaled ones.

`BatchEvaluator` is the one batch evaluation of seatrig: the searches (through
`loop.run_search`), the sensitivities and tolerance studies (`seatrig.robustness`), the
report's operator exposure table and the body fit all evaluate through it. It is the one
place that sets up the engine for a run: no executor means this process, and the excitation
reaches the workers the way `executors.share` decides.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
from typing import Callable

from ..errors import SeatrigError
from ..excitation import Excitation
from ..parameters import Parameters
from .interrupts import children_shielded
from .journal import Journal


@dataclasses.dataclass
class BatchEvaluator:
    """Evaluates designs of one run: `evaluation(parameters, excitation, design, timestep)` (the
    signature of `evaluation.evaluate_design`) on `engine`; `reused` counts the evaluations
    taken from `journal` instead of simulated; `broken_hint` ends the message of a broken pool."""

    engine: concurrent.futures.Executor
    evaluation: Callable
    parameters: Parameters
    excitation: object  # what the tasks receive: the excitation or its shared stand-in
    timestep: float
    journal: Journal | None = None
    broken_hint: str = ""
    reused: int = 0
    #: called as each(done, total) after each result of a batch is in, in the batch's order
    each: Callable[[int, int], None] | None = None

    @classmethod
    def on(cls, executor: concurrent.futures.Executor | None, evaluate: Callable, parameters: Parameters,
           excitation: Excitation, timestep: float, journal: Journal | None = None, broken_hint: str = "",
           each: Callable[[int, int], None] | None = None) -> "BatchEvaluator":
        """On `executor` (None: this process, one design after the other)."""
        from ..executors import serial, share
        engine = executor if executor is not None else serial()
        return cls(engine, evaluate, parameters, share(executor, excitation), timestep, journal, broken_hint,
                   each=each)

    def evaluate(self, candidates: list) -> list[dict]:
        """The records of `candidates` (`protocol.Candidate`s, all with the same `full`), in
        their order: `__call__` with their designs, keys and parameters."""
        if not candidates:
            return []
        full = {c.full for c in candidates}
        if len(full) > 1:
            raise ValueError("one batch asks for full records of all its candidates or of none")
        parameters = [c.parameters if c.parameters is not None else self.parameters for c in candidates]
        return self([c.design for c in candidates], [c.key for c in candidates], full=full.pop(),
                    parameters=parameters)

    def __call__(self, designs: list[dict], keys: list[str] | None = None, full: bool = False,
                 parameters: list[Parameters] | None = None) -> list[dict]:
        """The records of `designs`, in their order (`keys`: their journal keys); `reused` counts
        those taken from the journal instead of being simulated. `parameters`: each design's
        own parameters (a tolerance sample's), instead of the run's. `full=True` asks for the full
        record (exposure, max |u|, end-stop contact: see `evaluate_design`): from the evaluation
        itself where it takes `full`, else (a wrapped or stand-in evaluation) from
        `evaluate_design` of the same design on the same engine, so the designs written out
        always carry the exposure of their simulation.

        A design whose key is journaled is not submitted; every other result is journaled as
        soon as its future completes (from the executor's callback, so also while the pool
        shuts down after Ctrl-C). A task that raised gives an infeasible record with the error;
        a broken pool raises SeatrigError.
        """
        engine, journal = self.engine, self.journal
        keys = keys if keys is not None else [None] * len(designs)
        parameters = parameters if parameters is not None else [self.parameters] * len(designs)
        results: list[dict | None] = [None] * len(designs)
        reused = 0
        pending = []
        options = {"full": True} if full and _takes_full(self.evaluation) else {}
        try:
            for i, (design, key, base) in enumerate(zip(designs, keys, parameters)):
                found = journal.get(key) if journal is not None and key is not None else None
                if found is not None:
                    results[i] = found
                    reused += 1
                    continue
                with children_shielded(engine):  # (a Ctrl-C held there is raised once the task is tracked)
                    future = engine.submit(self.evaluation, base, self.excitation, design, self.timestep, **options)
                    pending.append((i, design, key, future))
                    if journal is not None and key is not None:
                        future.add_done_callback(lambda f, key=key: journal.record_future(key, f))
            done = reused
            if self.each is not None and reused:
                self.each(done, len(designs))
            for i, design, key, future in pending:
                try:
                    results[i] = future.result()
                except concurrent.futures.BrokenExecutor as exc:
                    raise SeatrigError(f"the worker pool broke down ({type(exc).__name__}: {exc})"
                                       f"{self.broken_hint}") from None
                except Exception as exc:  # noqa: BLE001 - a task that raised is an infeasible design
                    results[i] = {"design": dict(design), "tfe": None, "travel": None, "diverged": False,
                                  "error": f"{type(exc).__name__}: {exc}", "wall_time_s": None}
                done += 1
                if self.each is not None:
                    self.each(done, len(designs))
        except BaseException:
            for *_, future in pending:
                future.cancel()
            if journal is not None:  # whatever finished is kept (record() ignores keys already there)
                for _, _, key, future in pending:
                    if key is not None:
                        journal.record_future(key, future)
            raise
        if journal is not None:
            # every result is journaled when the batch returns: a future's callback may not have
            # run yet, and a late one would write after the caller moved on (or removed the journal)
            for _, _, key, future in pending:
                if key is not None:
                    journal.record_future(key, future)
            journal.check()
        self.reused += reused
        if full and not options:
            results = self._with_full_records(results)
        return results

    def _with_full_records(self, results: list[dict]) -> list[dict]:
        """`results` with the full-record keys of `evaluate_design(..., full=True)` added to
        each evaluated one (a failure there adds nothing: the record stays as it was)."""
        from ..evaluation import FULL_RECORD_KEYS, evaluate_design
        todo = [i for i, r in enumerate(results) if r.get("tfe") is not None and "exposure" not in r]
        futures = [(i, self.engine.submit(evaluate_design, self.parameters, self.excitation, results[i]["design"],
                                          self.timestep, full=True)) for i in todo]
        results = list(results)
        for i, future in futures:
            try:
                extra = future.result()
            except concurrent.futures.BrokenExecutor as exc:
                raise SeatrigError(f"the worker pool broke down ({type(exc).__name__}: {exc})"
                                   f"{self.broken_hint}") from None
            except Exception:  # noqa: BLE001 - no exposure is no reason to fail the run
                continue
            if extra.get("tfe") is not None:
                results[i] = {**results[i], **{k: extra[k] for k in FULL_RECORD_KEYS}}
        return results


def _takes_full(evaluate: Callable) -> bool:
    """Whether `evaluate` accepts `full=` (evaluate_design and CasesObjective do; a test's
    stand-in evaluation need not)."""
    import inspect
    try:
        return "full" in inspect.signature(evaluate).parameters
    except (TypeError, ValueError):
        return False
