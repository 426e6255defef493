"""The page's live seat: what one design shows (`SeatView`: the numbers `seatrig compare`
prints and the curves the plots draw), and the worker that simulates the newest request off
the server's event loop.

A slider drag asks for many designs in a row; the worker keeps only the newest request
waiting (each carries a generation number), gives up the simulation it is running as soon as
a newer request is made, and the page applies a finished view only if no newer request was
made meanwhile, so a slower older simulation never shows last.
"""

from __future__ import annotations

import dataclasses
import threading
from typing import Callable

import numpy as np

from .. import comparison, iso2631
from ..errors import SeatrigError, SimulationDiverged, one_line
from ..excitation import Excitation
from ..exposure import REFERENCE_HOURS
from ..parameter_files import LoadedParameters
from ..parameters import Parameters
from ..seat_models import HorizontalModel
from ..plots.responses import EXCITED_FRACTION, PSD_DYNAMIC_RANGE, SPECTRUM_MAX_HZ
from ..simulation import Abandoned, abandon_when, simulate

#: Points of the deflection history sent to the browser: a min/max envelope over this many
#: bins keeps every peak of a 60 s record at 1 kHz (60 000 samples) in a few kB.
HISTORY_BINS = 1500


@dataclasses.dataclass(frozen=True, eq=False)
class SeatView:
    """What the page shows for one seat: `summary` (the numbers of `seatrig compare` and
    `simulate --json`: `comparison.design_summary` for the paper's seat, `models.VerticalPage.view`'s
    for the vertical one) and `curves`, {plot: {column: array}} in the plots' units (Hz, mm,
    N, m/s), computed when first asked for (the numbers are shown before), after which the
    simulation's record (MB) is let go; `model`: the seat model (None: the paper's seat)."""

    parameters: Parameters
    label: str
    summary: dict
    result: object = dataclasses.field(default=None, repr=False)
    model: object = None
    # the live worker draws a view while the page may pin it: the curves are computed once,
    # under this lock (the record is let go once they are), whichever thread asks first
    _lock: threading.Lock = dataclasses.field(default_factory=threading.Lock, repr=False)

    @property
    def curves(self) -> dict:
        with self._lock:
            curves = self.__dict__.get("_curves")
            if curves is None:
                curves = curves_of(self.result, self.parameters, self.model)
                object.__setattr__(self, "_curves", curves)
                object.__setattr__(self, "result", None)
            return curves

    def relabelled(self, label: str) -> "SeatView":
        """The same view under another label (a pin's), its curves carried over."""
        with self._lock:
            copy = dataclasses.replace(self, label=label, _lock=threading.Lock())
            if "_curves" in self.__dict__:
                object.__setattr__(copy, "_curves", self.__dict__["_curves"])
            return copy


def _envelope(t: np.ndarray, u: np.ndarray, bins: int = HISTORY_BINS) -> tuple[np.ndarray, np.ndarray]:
    """(t, u) reduced to each bin's minimum and maximum, in time order."""
    if u.size <= 2 * bins:
        return t, u
    edges = np.linspace(0, u.size, bins + 1).astype(int)
    lo = np.minimum.reduceat(u, edges[:-1])
    hi = np.maximum.reduceat(u, edges[:-1])
    mid = t[(edges[:-1] + edges[1:]) // 2]
    return np.repeat(mid, 2), np.column_stack([lo, hi]).ravel()


def curves_of(result, p: Parameters, model=None) -> dict:
    """The plots' data of one simulation of `model` (None: the paper's seat): transmissibility
    |H1| where the floor is excited, seat and floor PSDs, the deflection history (mm) and the
    force characteristics (`models.PageModel.spectra`, `characteristics`)."""
    from .models import page_model
    described = page_model(model)
    (f, H, _), (_, floor_psd), (f_psd, seat_psd) = described.spectra(result)
    excited = (f > 0) & (f <= SPECTRUM_MAX_HZ) & (floor_psd >= EXCITED_FRACTION * np.max(floor_psd))
    shown = (f_psd > 0) & (f_psd <= SPECTRUM_MAX_HZ)
    # as the PNG figures: six decades below the peak (the floor's roll-off is not of interest)
    floor_level = PSD_DYNAMIC_RANGE * max(np.max(floor_psd[shown]), np.max(seat_psd[shown]))
    t, u = _envelope(result.t, result.u)
    forces = described.characteristics(p, model)
    (u_elastic, F_elastic), (w, F_damper) = forces["elastic"], forces["damper"]
    return {"transmissibility": {"f": f[excited], "h": np.abs(H[excited])},
            "psd": {"f": f_psd[shown], "seat": np.where(seat_psd >= floor_level, seat_psd, np.nan)[shown],
                    "floor": np.where(floor_psd >= floor_level, floor_psd, np.nan)[shown]},
            "deflection": {"t": t, "u": 1e3 * u},
            "elastic": {"u": 1e3 * u_elastic, "F": F_elastic},
            "damper": {"w": w, "F": F_damper}}


def weighting_curve(curve: str = "Wd") -> dict:
    """|W(f)| of the criterion's weighting `curve` (W_d, W_k) over the spectra's range, drawn
    beside the transmissibility."""
    f = np.linspace(0.1, SPECTRUM_MAX_HZ, 400)
    return {"f": f, "h": np.abs(iso2631.frequency_response(curve, f))}


def seat_view(p: Parameters, excitation: Excitation, timestep: float, label: str = "current",
              hours: float = REFERENCE_HOURS) -> SeatView:
    """Simulate `p` on `excitation` at `timestep` (s) and assess it as `seatrig compare` does."""
    result = simulate(p, excitation, timestep=timestep)
    loaded = LoadedParameters(p, "explore", "the design studio's seat", tuple(p.differences()))
    summary = comparison.design_summary("explore", label, loaded, result, hours)
    return SeatView(p, label, summary, result, HorizontalModel())


class LiveWorker:
    """Computes `compute(parameters)` for the newest request on a thread of its own and hands
    `deliver(generation, view or error message)` the outcome, then (for a view still the
    newest) computes its curves and calls `drawn(generation, view)`; requests made while one
    runs replace each other, and the one running is abandoned (`simulation.abandon_when`)
    within a few milliseconds of a newer request, so the last position of a drag waits for
    its own simulation only. Once a view is drawn and nothing newer is asked, the request's
    `ahead` views are computed (and abandoned alike when a request comes)."""

    def __init__(self, compute: Callable[[Parameters], SeatView], deliver: Callable[[int, object], None],
                 drawn: Callable[[int, SeatView], None] | None = None):
        self._compute, self._deliver, self._drawn = compute, deliver, drawn
        self._wake = threading.Condition()
        self._pending: tuple[int, Parameters, tuple] | None = None
        self._closed = False
        self.generation = 0  # the newest request's number
        self._thread = threading.Thread(target=self._loop, name="seatrig-explore-live", daemon=True)
        self._thread.start()

    def request(self, p: Parameters, ahead=()) -> int:
        """Ask for `p`'s view; returns its generation (what `deliver` is called with). `ahead`:
        what the page will likely ask for next (a slider's next steps), computed after `p`'s
        view is drawn while nothing newer is asked (the views are kept by the page's cache),
        and given up as soon as something is."""
        with self._wake:
            self.generation += 1
            self._pending = (self.generation, p, tuple(ahead))
            self._wake.notify()
            return self.generation

    def is_current(self, generation: int) -> bool:
        return generation == self.generation

    def _idle(self) -> bool:
        return self._pending is None and not self._closed

    def _asks_for(self, p) -> bool:
        pending = self._pending
        return not self._closed and pending is not None and pending[1] == p

    def close(self) -> None:
        with self._wake:
            self._closed = True
            self._wake.notify()

    def _loop(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
                generation, p, ahead = self._pending
                self._pending = None
            if self._show(generation, p):
                self._compute_ahead(ahead)

    def _show(self, generation: int, p) -> bool:
        """Compute `p`'s view, deliver it and draw it while `generation` is the newest; True
        when all of that was done."""
        try:
            with abandon_when(lambda: not self.is_current(generation)):
                outcome = self._compute(p)
        except Abandoned:  # a newer request came meanwhile: simulate that one now
            return False
        except (SeatrigError, SimulationDiverged) as exc:
            outcome = one_line(exc)
        except Exception as exc:  # shown on the page in one line, never a traceback
            outcome = f"{type(exc).__name__}: {one_line(exc)}"
        if not self.is_current(generation):  # (the page checks again when it applies it)
            return False
        self._deliver(generation, outcome)
        if self._drawn is not None and isinstance(outcome, SeatView) and self.is_current(generation):
            try:
                outcome.curves
            except Exception as exc:  # numbers shown, plots not: say why in one line
                self._deliver(generation, f"plots not drawn: {type(exc).__name__}: {one_line(exc)}")
                return False
            self._drawn(generation, outcome)
        return self.is_current(generation)

    def _compute_ahead(self, ahead) -> None:
        """Compute the views of `ahead` in turn while no request waits (nothing is delivered: the
        page's cache keeps them). Their curves too, so that a kept view holds no record. One
        asked for while it is computed is finished, not given up: the request finds it ready."""
        for q in ahead:
            if not self._idle():
                return
            try:
                with abandon_when(lambda: not self._idle() and not self._asks_for(q)):
                    view = self._compute(q)
                if isinstance(view, SeatView):
                    view.curves
            except Abandoned:
                return
            except Exception:  # its error is shown if the page asks for it
                continue
