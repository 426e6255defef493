"""Progress of a long run on stderr.

On a terminal: one self-rewriting status line. Off a terminal (a log file, a pipe), where a
rewritten line would arrive only at the end as one long run of `\\r`s: plain lines, each
flushed, at most one every `interval` seconds (LINE_INTERVAL_S, or SEATRIG_PROGRESS_INTERVAL),
and one at each new phase (a new label: the next Pareto point, the gap filling) whatever the
clock says, with the last state of the phase before; `finish()` always writes the last state.
`quiet=True` (the commands' --quiet) silences both. The clock is injected (`clock=`) so that
what is written can be tested without waiting.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Callable

from .errors import SeatrigError

#: Seconds between two progress lines off a terminal: often enough to see a run is alive, rare
#: enough that a 5-minute Pareto study writes some 60 lines, not thousands.
LINE_INTERVAL_S = 5.0
#: Environment variable overriding LINE_INTERVAL_S (seconds >= 0; 0: a line at every update).
INTERVAL_ENV = "SEATRIG_PROGRESS_INTERVAL"


def line_interval() -> float:
    """Seconds between progress lines off a terminal: SEATRIG_PROGRESS_INTERVAL if set, else
    LINE_INTERVAL_S (SeatrigError for a value that is not a number of seconds >= 0)."""
    text = os.environ.get(INTERVAL_ENV)
    if text is None or not text.strip():
        return LINE_INTERVAL_S
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value >= 0 and value != float("inf")):
        raise SeatrigError(f"{INTERVAL_ENV}={text!r} is not allowed: seconds between progress lines, a number >= 0")
    return value


class Progress:
    """A bar of `done` out of `total` `unit`s (frames, evaluations) after `label`, with a
    free `detail` text; updated by `step()` (one more unit) or `show()`.

    `mode`: "bar" (the status line: on a terminal, or forced with enabled=True), "lines"
    (plain lines: off a terminal) or None (nothing: enabled=False or quiet=True).
    `clock()`: seconds (default time.monotonic); `interval`: seconds between plain lines
    (default `line_interval()`).
    """

    WIDTH = 30

    def __init__(self, total: int = 0, stream=None, enabled: bool | None = None, label: str = "",
                 unit: str = "frames", *, quiet: bool = False, clock: Callable[[], float] | None = None,
                 interval: float | None = None):
        self.total, self.stream, self.label, self.unit = total, stream or sys.stderr, label, unit
        terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        if quiet or enabled is False:
            self.mode = None
        else:
            self.mode = "bar" if enabled or terminal else "lines"
        self.enabled = self.mode is not None
        self.clock = clock or time.monotonic
        if interval is None:  # (the environment is read only where it is used)
            interval = line_interval() if self.mode == "lines" else LINE_INTERVAL_S
        self.interval = float(interval)
        self.start = self.clock()
        self.done = 0
        self._line_at: float | None = None  # clock of the last plain line
        self._phase: str | None = None  # label of the last plain line
        self._pending: str | None = None  # the newest state not written yet

    def step(self) -> None:
        """One more unit done; redrawn about 200 times over the total on a terminal (a plain
        line when the interval has passed off one), with the rate and time left."""
        self.done += 1
        if self.mode == "lines" or (self.mode == "bar"
                                    and (self.done == self.total or self.done % max(1, self.total // 200) == 0)):
            rate = self.rate
            eta = (self.total - self.done) / rate if rate > 0 else 0.0
            self.show(self.done, self.total, f"{rate:5.1f} {self.unit}/s  {eta:4.0f} s left")

    def show(self, done: int, total: int, detail: str = "", label: str | None = None) -> None:
        """The state `done` of `total`: the bar redrawn, or a plain line when it is due."""
        if self.mode is None:
            return
        self.done, self.total = done, total
        label = self.label if label is None else label
        if self.mode == "bar":
            filled = int(self.WIDTH * min(1.0, done / max(1, total)))
            self.stream.write(f"\r{label + ' ' if label else ''}[{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                              f"{done}/{total} {self.unit}  {detail} ")
            self.stream.flush()
            return
        text = f"progress: {label + ': ' if label else ''}{done}/{total} {self.unit}  {detail}".rstrip()
        now = self.clock()
        if label != self._phase:
            self._write_pending()  # where the phase before ended
        elif self._line_at is not None and now - self._line_at < self.interval:
            self._pending = text
            return
        self._write(text)
        self._line_at, self._phase = now, label

    def finish(self) -> None:
        """End the bar's line (the next output starts on a fresh one), or write the last
        state as a plain line if it was not written yet."""
        if self.mode == "bar":
            self.stream.write("\n")
            self.stream.flush()
        elif self.mode == "lines":
            self._write_pending()

    def _write_pending(self) -> None:
        if self._pending is not None:
            self._write(self._pending)

    def _write(self, text: str) -> None:
        self._pending = None
        try:
            self.stream.write(text + "\n")
            self.stream.flush()
        except OSError:  # stderr closed (a pipe whose reader left): progress is never a reason to stop a run
            self.mode, self.enabled = None, False

    @property
    def elapsed(self) -> float:
        """Seconds since the start, by the clock."""
        return self.clock() - self.start

    @property
    def rate(self) -> float:
        """Units per second since the start."""
        elapsed = self.elapsed
        return self.done / elapsed if elapsed > 0 else 0.0
