"""The settings of a design search (`SearchSettings`), checked once, and their defaults.

One optimisation and every point of a Pareto study share them; what differs per run (the
travel limit, the start design, the output folder) is passed beside them.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import SeatrigError, finite, shown
from ..parameters import DESIGN_VARIABLES, DesignBounds
from ..simulation import DEFAULT_TIMESTEP_S

#: Evaluations per optimisation (one Pareto point) by default: 30 generations of pycma's
#: default 8 candidates in 4 dimensions. The default 10-point study is then 2400 60-s
#: simulations (about 0.13 s each on one core, two workers on a 2-core machine). Measured on
#: the default study: the best feasible TFE of each point improves by at most 0.3 % over its
#: last 80 evaluations, so a larger budget buys little.
DEFAULT_BUDGET = 240
DEFAULT_POINTS = 10
#: Penalty per relative travel violation (TFE units per 100 % over the limit).
PENALTY_WEIGHT = 10.0
#: Initial step of a cold start and of a warm start, in units of each variable's range.
SIGMA0 = 0.25
WARM_SIGMA0 = 0.08
#: The weighting the objective uses (TFE is a ratio of W_d-weighted RMS accelerations).
OBJECTIVE_WEIGHTING = "Wd"
#: What a search may minimise (`--criterion`) -> the evaluation record's key holding it:
#: TFE (the paper's: seat / floor W_d-weighted RMS) or the VDV ratio (seat / floor W_d-weighted
#: VDV, which the fourth power makes react to end-stop impacts that the RMS averages away).
CRITERIA = {"tfe": "tfe", "vdv": "vdv_ratio"}
DEFAULT_CRITERION = "tfe"


def default_popsize(dimensions: int = len(DESIGN_VARIABLES)) -> int:
    """pycma's default population, 4 + floor(3 ln n): 8 candidates for the 4 design variables."""
    return 4 + int(3 * math.log(dimensions))


def lowest_sample_rate_hz(curve: str = OBJECTIVE_WEIGHTING) -> float:
    """The sample rate (Hz) the ISO 2631-1 weighting `curve` must exceed: its digital filter
    (`iso2631.digital_filter`) needs the band limit f2 well below Nyquist, rate > 4 f2."""
    from .. import iso2631
    return 4.0 * iso2631.weighting(curve).f2


def check_timestep(timestep, name: str = "timestep") -> float:
    """The simulation step (s) as a float, or SeatrigError naming what is allowed: the step
    must give a sample rate above the W_d weighting's lowest (400 Hz: a step below 2.5 ms) and
    at most the excitations' highest (100 kHz: a step of at least 10 us)."""
    if isinstance(timestep, bool) or not isinstance(timestep, (int, float)) or not finite(timestep) \
            or timestep <= 0:
        raise SeatrigError(f"{name} {shown(timestep)} s is not allowed: must be a finite number of seconds > 0")
    from ..excitation import MAX_SAMPLE_RATE_HZ
    if 1.0 / timestep > MAX_SAMPLE_RATE_HZ:  # (a CSV floor resampled to 1e7 Hz ran out of memory)
        raise SeatrigError(f"{name} {shown(timestep)} s is not allowed: the step must be at least "
                           f"{1.0 / MAX_SAMPLE_RATE_HZ:g} s (a sample rate of at most {MAX_SAMPLE_RATE_HZ:g} Hz)")
    floor_hz = lowest_sample_rate_hz()
    if 1.0 / timestep <= floor_hz:
        raise SeatrigError(f"{name} {shown(timestep)} s is not allowed: TFE's W_d weighting needs a sample rate above "
                           f"{floor_hz:g} Hz, so the step must be below {1.0 / floor_hz:g} s "
                           f"(default {DEFAULT_TIMESTEP_S:g})")
    return float(timestep)


@dataclasses.dataclass(frozen=True)
class SearchSettings:
    """What decides a seeded search's answer besides the model, the excitation and the limit.

    `bounds`: the design box (a `DesignBounds`, or the vertical seat's `VerticalDesignBounds`:
    its `variables` are the search's); `budget`: evaluations per optimisation (whole generations);
    `seed`: pycma's seed is seed + 1; `penalty`: TFE units per 100 % travel excess;
    `popsize`: candidates per generation (None: pycma's default, 8); `sigma0`: start step in
    units of each range (None: SIGMA0); `timestep`: simulation step in s; `criterion`: what is
    minimised, "tfe" or "vdv" (the VDV ratio; see CRITERIA). Checked here, once,
    with a one-line SeatrigError for each bad value.
    """

    bounds: DesignBounds = DesignBounds()
    budget: int = DEFAULT_BUDGET
    seed: int = 0
    penalty: float = PENALTY_WEIGHT
    popsize: int | None = None
    sigma0: float | None = None
    timestep: float = DEFAULT_TIMESTEP_S
    criterion: str = DEFAULT_CRITERION

    def __post_init__(self):
        if not hasattr(self.bounds, "variables") or not hasattr(self.bounds, "to_dict"):
            raise SeatrigError(f"bounds {self.bounds!r} are not allowed: must be a seatrig.DesignBounds "
                               "(or the vertical seat's VerticalDesignBounds)")
        popsize = self.popsize or default_popsize(len(self.bounds.variables))
        budget, seed, penalty = self.budget, self.seed, self.penalty
        if isinstance(budget, bool) or not isinstance(budget, int) or budget < popsize:
            raise SeatrigError(f"budget {shown(budget)} is not allowed: must be a whole number of evaluations >= {popsize} "
                               "(one generation of the search)")
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise SeatrigError(f"seed {shown(seed)} is not allowed: must be a whole number >= 0")
        if not (isinstance(penalty, (int, float)) and finite(penalty) and penalty > 0):
            raise SeatrigError(f"penalty weight {shown(penalty)} is not allowed: must be finite and > 0")
        sigma0 = SIGMA0 if self.sigma0 is None else self.sigma0
        if not (finite(sigma0) and 0 < sigma0 <= 1):
            raise SeatrigError(f"sigma0 {shown(sigma0)} is not allowed: must be in (0, 1] (fraction of each range)")
        sigma0 = float(sigma0)
        if not isinstance(self.criterion, str) or self.criterion not in CRITERIA:
            raise SeatrigError(f"criterion {self.criterion!r} is not allowed: use one of {', '.join(CRITERIA)}")
        object.__setattr__(self, "popsize", popsize)
        object.__setattr__(self, "sigma0", sigma0)
        object.__setattr__(self, "penalty", float(penalty))
        object.__setattr__(self, "timestep", check_timestep(self.timestep))

    @classmethod
    def from_options(cls, search: "SearchSettings | None", options: dict) -> "SearchSettings":
        """`search`, or settings made from keyword `options` (bounds=, budget=, ...); not both."""
        unknown = sorted(set(options) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise TypeError(f"unexpected keyword argument {unknown[0]!r}")
        if search is None:
            return cls(**options)
        if options:
            raise TypeError(f"give the search settings either as `search` or as keywords, not both "
                            f"({', '.join(sorted(options))})")
        return search

    @property
    def criterion_key(self) -> str:
        """The evaluation record's key of the minimised criterion ("tfe" or "vdv_ratio")."""
        return CRITERIA[self.criterion]

    def with_sigma0(self, sigma0: float | None) -> "SearchSettings":
        return dataclasses.replace(self, sigma0=sigma0)
