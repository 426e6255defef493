"""Ctrl-C in the commands that run many evaluations (optimize, pareto, report): say what was
kept and how to continue, exit with status 130, and let nothing after the first Ctrl-C end
the process by the signal.

Once a Ctrl-C has come, SIGINT is ignored until the process exits: before the engine waits
for the evaluations in flight (which the journal keeps) and shuts down, and through the
interpreter's exit. Otherwise a second Ctrl-C, or the first one delivered late (Python runs a
handler only when the main thread next checks, and a signal that found SIGINT blocked in
every thread waits), could end the process by the signal (status -2) after the resume hint
was printed.
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from typing import Callable


def _optimisation():
    from .. import optimisation
    return optimisation


def interrupted(folder, generation, command: str) -> int:
    """Ctrl-C: say what was kept (`folder`: where, None: nothing) and how to continue; exit status 130."""
    if folder is None:
        print(f"\nseatrig: interrupted before anything was saved; run 'seatrig {command}' again", file=sys.stderr)
    else:
        after = f" after generation {generation}" if generation else ""
        print(f"\nseatrig: interrupted; state saved{after} in {folder} (a journal of the finished "
              f"evaluations); to continue, run the same 'seatrig {command}' command again with --resume",
              file=sys.stderr)
    return 130


def resumable_folder(folder, holds: Callable[[Path], bool] | None = None):
    """`folder` if it holds an optimisation or a Pareto study to resume from (or what `holds`
    accepts), else None: for a run stopped outside the optimiser's own handler."""
    if folder is None or not Path(folder).is_dir():
        return None
    folder_path = Path(folder)
    if holds is not None:
        return folder if holds(folder_path) else None
    return folder if _optimisation().resumable(folder_path) else None


def stopping_cleanly(command: Callable, args, name: str, holds: Callable[[Path], bool] | None = None) -> int:
    """Run `command(args)`; a Ctrl-C anywhere (also one while the workers stop, or one while
    the figures are drawn) ends with the resume hint and status 130, and SIGINT is ignored
    from then on. `holds(folder)`: whether args.out holds a run to resume (default: an
    optimisation or a Pareto study)."""
    try:
        return command(args)
    except KeyboardInterrupt as exc:
        _optimisation().interrupts.ignore_further_interrupts()
        if isinstance(exc, _optimisation().OptimisationInterrupted) and holds is None:
            return interrupted(exc.folder, exc.generation, name)
        return interrupted(resumable_folder(args.out, holds), None, name)


@contextlib.contextmanager
def engine_stopping_cleanly(engine):
    """`with engine:` where a Ctrl-C stops the run for good (see the module docstring)."""
    with engine:
        try:
            yield engine
        except KeyboardInterrupt:
            _optimisation().interrupts.ignore_further_interrupts()
            raise
