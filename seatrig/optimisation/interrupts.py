"""Ctrl-C (SIGINT) during a search: `OptimisationInterrupted`, holding a Ctrl-C until a file
append is complete, and keeping it out of a process pool's start-up.

Ctrl-C stops a run after the evaluations in flight have finished and been journaled
(`OptimisationInterrupted`); a kill (SIGKILL, power loss) loses at most the evaluations in
flight and a torn last journal line, which is detected by its checksum and ignored. Either
way `resume=True` finishes with exactly the answer of an uninterrupted run.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import signal
import threading
from pathlib import Path

from ..sigint import sigint_held


class OptimisationInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: every evaluation that finished is in the journal in `folder`
    (`folder` None: nothing was saved), and a resume goes on from there. `generation`: the
    generations the search had completed (None for a Pareto study: it runs several searches)."""

    def __init__(self, folder: Path | None, generation: int | None):
        self.folder, self.generation = folder, generation
        where = f"saved in {folder}" if folder else "not saved (no output folder)"
        after = f" after generation {generation}" if generation is not None else ""
        super().__init__(f"interrupted{after}; state {where}")


def interrupts_deferred():
    """Hold a Ctrl-C (SIGINT) that arrives inside the block until its end, so that a file
    append and the bookkeeping that goes with it are never cut in two (`sigint.sigint_held`;
    in a thread other than the main one it does nothing)."""
    return sigint_held()


@contextlib.contextmanager
def children_shielded(engine):
    """Keep Ctrl-C out of a process pool's `submit`, which may start processes (the pool's
    workers, multiprocessing's resource tracker or forkserver are started on demand, inside
    `submit`):

    - SIGINT is blocked in this thread, and the processes started inherit the block, so a
      Ctrl-C sent to the whole process group, as a terminal does, never reaches one of them
      halfway through its start-up (where it would print a traceback);
    - a Ctrl-C that this process had already received is held until the end (see
      `interrupts_deferred`), so it never cuts `submit` between starting a worker and
      handing it its start-up data (a worker that then dies with a traceback).

    The Ctrl-C is raised as soon as the block ends. The resource tracker is started first:
    starting it unblocks SIGINT in the calling thread (CPython's own guard for the tracker),
    which would end the block halfway.
    """
    inner = getattr(engine, "_inner", engine)
    pool = isinstance(inner, concurrent.futures.ProcessPoolExecutor) or getattr(inner, "starts_processes", False)
    if not pool or not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    with interrupts_deferred():
        from multiprocessing import resource_tracker
        resource_tracker.ensure_running()
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            yield
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


def ignore_further_interrupts() -> None:
    """From now on this process ignores SIGINT, and one already pending is discarded: for a
    command that has decided to stop (its state is saved or being saved). Neither a second
    Ctrl-C nor a late delivery of the first may then cut the pool's teardown or the
    interpreter's exit, where Python has put the default disposition back and a SIGINT
    would end the process by the signal (status -2) instead of the promised 130. Not for
    library callers: it lasts until the process ends."""
    if threading.current_thread() is not threading.main_thread():
        return
    while True:
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            return
        except KeyboardInterrupt:  # (signal.signal runs a handler already due first: one more came)
            continue
        except ValueError:  # not the main interpreter
            return
