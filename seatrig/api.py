"""What a scripted user of seatrig meets first: the six things the command line does, as
functions with typed results (`seatrig.simulate`, `optimize`, `pareto`, `assess`, `compare`,
`identify`). Each is the library function the command itself calls; the modules behind them
(`seatrig.optimisation`, `seatrig.exposure`, `seatrig.comparison`, `seatrig.identification`)
stay available for everything else.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Sequence

import numpy as np

from . import exposure
from .excitation import Excitation
from .parameters import Parameters
from .simulation import DEFAULT_TIMESTEP_S


def optimize(parameters: Parameters, excitation: Excitation, travel_limit: float | None, *, model=None, **options):
    """The best design under a travel limit (m): `seatrig.optimisation.optimize` (CMA-ES),
    an `OptimisationResult`; `options` as there (budget, seed, executor, out_dir, ...).
    `model`: the seat model ("vertical", or a `seatrig.seat_models.SeatModel` such as
    `seat_model("vertical", "wei_griffin")`; default the horizontal seat): its evaluation, and
    its bounds unless `bounds` or `search` is given; `parameters` must be that model's."""
    from .optimisation import optimize as _optimize
    return _optimize(parameters, excitation, travel_limit, **_with_model(model, options))


def pareto(parameters: Parameters, excitation: Excitation, points: int | None = None, *, model=None, **options):
    """The front of TFE against travel and its best design at `points` travel limits:
    `seatrig.optimisation.pareto_study`, a `ParetoResult`; `options` and `model` as for `optimize`."""
    from .optimisation import DEFAULT_POINTS, pareto_study
    return pareto_study(parameters, excitation, DEFAULT_POINTS if points is None else points,
                        **_with_model(model, options))


def _with_model(model, options: dict) -> dict:
    """`options` with the evaluation and the default bounds of `model` (None: as they are)."""
    if model is None:
        return options
    from .seat_models import SeatModel, seat_model
    chosen = model if isinstance(model, SeatModel) else seat_model(model)
    options = {"evaluate": chosen.evaluation, **options}
    if "search" not in options:
        options.setdefault("bounds", chosen.bounds())
    return options


@dataclasses.dataclass(frozen=True, eq=False)
class Assessment:
    """ISO 2631-1 assessment of a seat record (and of its floor's, when given) for `hours` of
    exposure: the records' values (`exposure.RecordEvaluation`: a_w, MTVV, VDV, peak, in
    m/s^2 and m/s^1.75) and SEAT (%, None without a floor). `to_dict()` is what
    `seatrig assess --json` writes."""

    seat: exposure.RecordEvaluation
    floor: exposure.RecordEvaluation | None
    hours: float

    @property
    def seat_percent(self) -> float | None:
        return exposure.seat_percent(self.seat, self.floor) if self.floor is not None else None

    @property
    def seat_percent_vdv(self) -> float | None:
        return exposure.seat_percent_vdv(self.seat, self.floor) if self.floor is not None else None

    @property
    def a8(self) -> float:
        """The seat's daily exposure A(8) (m/s^2, k = 1.4) for `hours`."""
        return exposure.a8(self.seat.a_w, self.hours)

    def to_dict(self) -> dict:
        return exposure.assessment(self.floor, self.seat, self.hours)


def assess(seat_acceleration, sample_rate: float, floor_acceleration=None,
           hours: float = exposure.REFERENCE_HOURS) -> Assessment:
    """Assess a measured (or simulated) fore-aft seat acceleration (m/s^2, sampled at
    `sample_rate` Hz), with the floor's beside it for SEAT, for `hours` of exposure."""
    seat = exposure.evaluate(np.asarray(seat_acceleration, float), sample_rate)
    floor = None if floor_acceleration is None else exposure.evaluate(np.asarray(floor_acceleration, float),
                                                                      sample_rate)
    exposure._check_hours(hours)
    return Assessment(seat, floor, float(hours))


def compare(designs: Sequence[str | Path], excitation: Excitation | None = None,
            timestep: float = DEFAULT_TIMESTEP_S, hours: float = exposure.REFERENCE_HOURS) -> list:
    """Two or more designs (parameters files or result JSONs) simulated on one excitation
    (default: the built-in band-limited noise) and assessed, each a `comparison.ComparedDesign`."""
    from . import comparison
    from .excitation import band_limited_noise
    return comparison.compare(list(designs), excitation if excitation is not None else band_limited_noise(),
                            timestep, hours)


def identify(records: Sequence, base: Parameters | None = None):
    """The suspension (spring, damper, friction) fitted to laboratory records
    (each an `identification.Record`, or a path with its kind: `[("spring.csv", "spring"), ...]`),
    the rest of the seat from `base`: an `identification.SuspensionFit`. (The seated-body fit
    is `seatrig.identification.body.fit_body`.)"""
    from .identification import Record, fit_suspension, read_record
    loaded = [r if isinstance(r, Record) else read_record(*r) for r in records]
    return fit_suspension(loaded, base)
