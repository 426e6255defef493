"""A search started from the page: `seatrig.api.optimize` (the CMA-ES of `seatrig optimize`,
for the page's seat model) under one travel limit, on a thread of its own, reporting each
generation and stoppable between generations through the search loop's stopping rule
(`stop_rule`), so that a cancel leaves no evaluation half done and the page's event loop is
never blocked.
"""

from __future__ import annotations

import threading
from typing import Callable

from .. import api
from ..errors import SeatrigError, SimulationDiverged, one_line
from ..excitation import Excitation
from ..parameters import DesignBounds, Parameters

#: The `stop` of a search the page cancelled.
CANCELLED = "cancelled from the page"


class PageSearch:
    """At most one search at a time. `on_progress(evaluations, budget)` after each
    generation and `on_done(result or message)` at the end are called on the search's
    thread (the page hands them to its document's next tick)."""

    def __init__(self, on_progress: Callable[[int, int], None], on_done: Callable[[object], None]):
        self._on_progress, self._on_done = on_progress, on_done
        self._cancel = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self, parameters: Parameters, excitation: Excitation, travel_limit: float, budget: int,
              timestep: float, bounds: DesignBounds, executor=None, model=None) -> None:
        """Search the design of `parameters`' seat under `travel_limit` (m), starting at its
        design, with `budget` evaluations, on `executor` (an engine of `seatrig.executors`, as
        `optimize` takes it; None: in this search's thread), for `model` (a `SeatModel`, as
        `api.optimize` takes it; None: the paper's seat); SeatrigError if one is running already."""
        if self.running:
            raise SeatrigError("a search is running: cancel it first")
        self._cancel.clear()
        self._thread = threading.Thread(target=self._run, name="seatrig-explore-search", daemon=True,
                                        args=(parameters, excitation, travel_limit, budget, timestep, bounds,
                                              executor, model))
        self._thread.start()

    def cancel(self) -> None:
        self._cancel.set()

    def _run(self, parameters, excitation, travel_limit, budget, timestep, bounds, executor, model) -> None:
        def progress(info: dict) -> None:
            self._on_progress(int(info.get("evaluations", 0)), int(info.get("budget", budget)))

        try:
            result = api.optimize(parameters, excitation, travel_limit, budget=budget, timestep=timestep,
                                  bounds=bounds, progress=progress, executor=executor, model=model,
                                  stop_rule=lambda records: CANCELLED if self._cancel.is_set() else None)
            outcome = CANCELLED if result.stop == CANCELLED else result
        except (SeatrigError, SimulationDiverged) as exc:
            outcome = f"search failed: {one_line(exc)}"
        except Exception as exc:  # one line on the page, never a traceback
            outcome = f"search failed: {type(exc).__name__}: {one_line(exc)}"
        self._on_done(outcome)
