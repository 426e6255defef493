"""The one search loop: ask, evaluate, tell, until the method or the study's rule stops it.

Every search of seatrig runs here (the `protocol.SearchMethod`s), so the loop is the one
place that

- evaluates: `BatchEvaluator` on the run's engine, journaling each evaluation as it completes
  and taking journaled ones back instead of simulating them again. The journal is the run's
  only storage: a resume runs the same searches again from the start, and every evaluation the
  journal holds comes back from it bit for bit, so the searches (seeded, told in ask order)
  replay exactly and go on where they were cut off;
- asks the stopping rule (the method's own `stop`, then the study's `stop_rule`);
- reports progress (`progress(info)` after each round);
- turns Ctrl-C into `OptimisationInterrupted`, once the evaluations in flight have finished
  and been journaled.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from .interrupts import OptimisationInterrupted
from .protocol import Candidate, FixedDesigns, SearchMethod


def run_search(method: SearchMethod, evaluator, *, stop_rule: Callable[[], str | None] | None = None,
               progress: Callable[[dict], None] | None = None, folder: Path | None = None) -> str:
    """Run `method` to its end on `evaluator` (a `batch.BatchEvaluator`); returns the reason it
    stopped. `stop_rule()`: asked after the method's own `stop`, before each round (the
    study's hypervolume rule); `folder`: where the run's journal is (named by
    `OptimisationInterrupted` on Ctrl-C)."""
    try:
        while True:
            reason = method.stop() or (stop_rule() if stop_rule is not None else None)
            if reason:
                return reason
            candidates = method.ask()
            if not candidates:
                reason = method.stop()
                if not reason:
                    raise RuntimeError(f"{type(method).__name__}.ask gave no candidate and no reason to stop")
                return reason
            evaluations = method.measure(candidates, evaluator.evaluate(candidates), evaluator.evaluate)
            method.tell(candidates, evaluations)
            if progress is not None:
                info = method.progress()
                if info is not None:
                    progress(info)
    except KeyboardInterrupt:
        raise OptimisationInterrupted(folder, getattr(method, "generation", None)) from None


def evaluate_candidates(evaluator, candidates: list[Candidate], folder: Path | None = None,
                        generation: int | None = None, measure=None) -> list:
    """The evaluations of a fixed list of candidates, through the loop (one round; `measure`:
    its second stage, as `SearchMethod.measure`)."""
    method = FixedDesigns(candidates, measure)
    method.generation = generation
    run_search(method, evaluator, folder=folder)
    return method.result()
