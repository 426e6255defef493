"""The virtual laboratory seat test after ISO 10326-1 (docs/model.md §18): SEAT values over
independent realisations of a machine class's input, and the damping test with the rigid 75 kg
mass. The acceptance limits are the user's (none is shipped); with limits, a verdict per criterion.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

from ..errors import SeatrigError, finite, shown
from ..excitation import Excitation
from ..excitation.classes import input_class, seat_test_input
from ..excitation.signals import sine
from .occupants import Occupant, occupant as occupant_named
from .parameters import VerticalParameters
from .simulation import DEFAULT_TIMESTEP_S, VerticalResult, simulate_vertical

#: Runs agree when each run's SEAT is within this fraction of their mean (ISO 10326-1's ±5 %).
RUN_AGREEMENT = 0.05
#: Default record length of a SEAT run (s) [choice] and default number of runs.
DEFAULT_DURATION_S = 60.0
DEFAULT_RUNS = 3
#: The damping test [choice]: stepped sines of constant platform displacement, amplitude
#: DAMPING_AMPLITUDE_FRACTION x q_C (peak-to-peak 40 % of the free stroke 2 q_C), over
#: DAMPING_BAND_HZ on a log grid of DAMPING_COARSE_POINTS frequencies, refined around the largest
#: transmissibility by DAMPING_FINE_POINTS more over +/- one coarse step; the peak and its
#: frequency from a parabola through the three highest neighbouring points (in log f).
DAMPING_AMPLITUDE_FRACTION = 0.4
DAMPING_BAND_HZ = (0.5, 5.0)
DAMPING_COARSE_POINTS = 25
DAMPING_FINE_POINTS = 10
#: Each sine: faded in over FADE_PERIODS, left SETTLE_PERIODS to settle, measured over
#: MEASURE_PERIODS (least-squares fit of the fundamental), faded out.
FADE_PERIODS, SETTLE_PERIODS, MEASURE_PERIODS = 2, 6, 6
#: The criteria a limit may be given for: seat (mean SEAT, %, passes at or below), damping
#: (peak transmissibility of the damping test, passes at or below).
LIMIT_NAMES = ("seat", "damping")
NO_LIMITS = "no limits given"


def parse_limits(items) -> dict[str, float]:
    """`NAME=VALUE` strings (--limit seat=PERCENT, --limit damping=RATIO) as {name: value}."""
    limits: dict[str, float] = {}
    for item in items or ():
        m = re.fullmatch(r"\s*([A-Za-z_]+)\s*=\s*(\S+)\s*", str(item))
        if not m:
            raise SeatrigError(f"--limit {shown(item)} is not NAME=VALUE (for example --limit seat=80 or "
                               "--limit damping=2.0)")
        name, text = m.group(1).lower(), m.group(2)
        if name not in LIMIT_NAMES:
            raise SeatrigError(f"--limit {shown(item)}: unknown criterion {name!r}: allowed are {', '.join(LIMIT_NAMES)}")
        try:
            value = float(text.rstrip("%")) if name == "seat" else float(text)
        except ValueError:
            raise SeatrigError(f"--limit {shown(item)}: {text!r} is not a number") from None
        if not (finite(value) and value > 0):
            raise SeatrigError(f"--limit {shown(item)}: the limit must be finite and > 0")
        if name in limits:
            raise SeatrigError(f"--limit {name} is given twice")
        limits[name] = value
    return limits


def runs_agree(values, tolerance: float = RUN_AGREEMENT) -> bool:
    """Whether every value is within `tolerance` (a fraction) of their mean."""
    values = np.asarray(values, float)
    mean = float(np.mean(values))
    return bool(np.all(np.abs(values - mean) <= tolerance * abs(mean)))


def verdict(limits: dict[str, float], seat_percent: float, peak_transmissibility: float):
    """Per criterion with a limit: its value, limit and whether it passes (at or below the
    limit), and `passed` for all of them; None without limits."""
    if not limits:
        return None
    values = {"seat": seat_percent, "damping": peak_transmissibility}
    criteria = {name: {"value": values[name], "limit": limit, "passed": bool(values[name] <= limit)}
                for name, limit in limits.items()}
    return {"criteria": criteria, "passed": all(c["passed"] for c in criteria.values())}


def sine_transmissibility(result: VerticalResult, frequency: float) -> complex:
    """Seat / platform acceleration at `frequency` (complex) over the measured periods of a
    stepped-sine run: least-squares fits of the fundamental (A sin + B cos = Re[(B - jA) e^jwt])."""
    f, t = frequency, result.t
    start = (FADE_PERIODS + SETTLE_PERIODS) / f
    keep = (t >= start) & (t < start + MEASURE_PERIODS / f)
    basis = np.column_stack([np.sin(2 * np.pi * f * t[keep]), np.cos(2 * np.pi * f * t[keep])])
    seat = np.linalg.lstsq(basis, result.seat_a[keep], rcond=None)[0]
    floor = np.linalg.lstsq(basis, result.floor_a[keep], rcond=None)[0]
    return complex(seat[1], -seat[0]) / complex(floor[1], -floor[0])


def stepped_sine(frequency: float, amplitude: float, sample_rate: float) -> Excitation:
    """The platform displacement sine of one damping-test step (faded in and out)."""
    periods = 2 * FADE_PERIODS + SETTLE_PERIODS + MEASURE_PERIODS
    return sine(frequency, amplitude, periods / frequency, sample_rate=sample_rate, fade=FADE_PERIODS / frequency)


@dataclasses.dataclass(frozen=True)
class DampingTest:
    """The damping test's transmissibility curve and its resonance."""

    frequencies: np.ndarray          #: Hz, ascending
    transmissibility: np.ndarray     #: magnitude of seat / platform acceleration at each
    amplitude: float                 #: platform displacement amplitude (m)
    resonance_hz: float
    peak_transmissibility: float

    def to_dict(self) -> dict:
        return {"resonance_hz": self.resonance_hz, "peak_transmissibility": self.peak_transmissibility,
                "occupant": "rigid75", "excitation": {
                    "kind": "stepped sines of constant platform displacement", "amplitude_m": self.amplitude,
                    "band_hz": list(DAMPING_BAND_HZ), "periods": {"fade": FADE_PERIODS, "settle": SETTLE_PERIODS,
                                                                  "measured": MEASURE_PERIODS}},
                "frequencies_hz": self.frequencies.tolist(), "transmissibility": self.transmissibility.tolist()}


def _peak(f: np.ndarray, T: np.ndarray) -> tuple[float, float]:
    """(frequency, value) of the largest T, by a parabola in log f through it and its neighbours."""
    i = int(np.argmax(T))
    if i == 0 or i == len(T) - 1:
        return float(f[i]), float(T[i])
    x, y = np.log(f[i - 1:i + 2]), T[i - 1:i + 2]
    a, b, c = np.polyfit(x, y, 2)
    if a >= 0:
        return float(f[i]), float(T[i])
    x0 = -b / (2 * a)
    return float(math.exp(x0)), float(np.polyval([a, b, c], x0))


def damping_test(parameters: VerticalParameters, timestep: float = DEFAULT_TIMESTEP_S,
                 band: tuple[float, float] = DAMPING_BAND_HZ, coarse: int = DAMPING_COARSE_POINTS,
                 fine: int = DAMPING_FINE_POINTS) -> DampingTest:
    """The damping test with the rigid 75 kg mass: transmissibility of stepped sines around the
    suspension's resonance (module constants), its resonance frequency and peak."""
    amplitude = DAMPING_AMPLITUDE_FRACTION * parameters.q_C
    mass = occupant_named("rigid75")
    rate = 1.0 / timestep

    def measure(freqs):
        return [abs(sine_transmissibility(simulate_vertical(parameters, mass, stepped_sine(f, amplitude, rate),
                                                            timestep), f)) for f in freqs]

    f_coarse = np.geomspace(band[0], band[1], coarse)
    T_coarse = measure(f_coarse)
    i = int(np.argmax(T_coarse))
    step = math.log(f_coarse[1] / f_coarse[0])
    f_fine = np.exp(np.linspace(math.log(f_coarse[i]) - step, math.log(f_coarse[i]) + step, fine + 2)[1:-1])
    f_fine = f_fine[(f_fine >= band[0]) & (f_fine <= band[1])]
    freqs = np.concatenate([f_coarse, f_fine])
    T = np.concatenate([T_coarse, measure(f_fine)])
    order = np.argsort(freqs)
    freqs, T = freqs[order], T[order]
    resonance, peak = _peak(freqs, T)
    return DampingTest(freqs, T, amplitude, resonance, peak)


@dataclasses.dataclass(frozen=True)
class SeatTest:
    """The outcome of one virtual seat test."""

    class_name: str
    occupant: Occupant
    runs: list                   #: VerticalResult per run
    seeds: list
    damping: DampingTest
    limits: dict

    @property
    def run_values(self) -> list[float]:
        return [r.seat_percent for r in self.runs]

    @property
    def seat_percent(self) -> float:
        return float(np.mean(self.run_values))

    @property
    def runs_agree(self) -> bool:
        return runs_agree(self.run_values)

    @property
    def verdict(self):
        return verdict(self.limits, self.seat_percent, self.damping.peak_transmissibility)

    def to_dict(self) -> dict:
        cls = input_class(self.class_name)
        v = self.verdict
        return {"class": cls.name, "class_row": {**cls.row(), "label": cls.label},
                "occupant": self.occupant.describe(), "seat_percent": self.seat_percent,
                "weighting": "Wk", "runs": [
                    {"run": k, "seed": seed, "seat_percent": r.seat_percent, "duration_s": r.excitation.duration,
                     "travel_m": r.travel, "buffer_contact": r.buffer_contact, "file": f"run_{k}.csv"}
                    for k, (seed, r) in enumerate(zip(self.seeds, self.runs), start=1)],
                "runs_agree": self.runs_agree, "run_agreement": RUN_AGREEMENT,
                "damping_test": self.damping.to_dict(), "limits": dict(self.limits),
                "verdict": v, "verdict_note": NO_LIMITS if v is None else ("pass" if v["passed"] else "fail"),
                "parameters": self.runs[0].parameters.to_dict()}


def seat_test(parameters: VerticalParameters, class_name: str, occupant: Occupant | str = "giacomin",
              runs: int = DEFAULT_RUNS, duration: float = DEFAULT_DURATION_S, limits: dict | None = None,
              first_seed: int = 1, timestep: float = DEFAULT_TIMESTEP_S, damping: DampingTest | None = None) -> SeatTest:
    """Run the seat test: `runs` independent records of the class's input (seeds first_seed,
    first_seed + 1, ...), each simulated with `occupant` on the seat, and the damping test
    (`damping_test`, unless given). Raises SeatrigError for bad input, SimulationDiverged."""
    cls = input_class(class_name)
    occ = occupant_named(occupant) if isinstance(occupant, str) else occupant
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise SeatrigError(f"runs {shown(runs)} is not allowed: must be a whole number >= 1")
    limits = dict(limits or {})
    unknown = sorted(set(limits) - set(LIMIT_NAMES))
    if unknown:
        raise SeatrigError(f"unknown limit {unknown[0]!r}: allowed are {', '.join(LIMIT_NAMES)}")
    rate = 1.0 / timestep
    seeds = [first_seed + k for k in range(runs)]
    results = [simulate_vertical(parameters, occ, seat_test_input(cls.name, duration, seed, rate), timestep)
               for seed in seeds]
    return SeatTest(cls.name, occ, results, seeds, damping or damping_test(parameters, timestep), limits)
