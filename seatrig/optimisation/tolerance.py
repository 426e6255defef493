"""The travel limit under manufacturing tolerances (`optimize --tolerance ... --max-exceedance P`).

A design is feasible when its nominal travel meets the limit and a seeded Monte Carlo over
the tolerances (`seatrig.robustness.draw_samples`, the one `seatrig robustness` runs) finds
P(travel > limit) <= P: at most m = floor(P N) of the N samples exceed it. That count is
read off the samples' (m+1)-th largest travel, the *quantile travel* q: at most m samples
exceed the limit exactly when q <= limit. So the penalty can grade the miss continuously
(`objective.penalised`, with q in the travel's place) where the count would only step.

Affordable and deterministic:

- common random numbers: every candidate is perturbed by the same N seeded unit draws (one
  seed, the search's), so the estimates of two candidates differ by the designs, not by
  the luck of their samples, and the search repeats exactly; a tolerance in percent is of
  the candidate's own value, as `seatrig robustness --from result.json` takes it;
- screening: a candidate gets its Monte Carlo only if it could become the answer, i.e. its
  nominal travel meets the limit (else it is infeasible whatever its samples do) and its
  criterion beats the best design found feasible so far (else it cannot be the answer,
  which is the best feasible one). Every other candidate is ranked for CMA-ES as if its
  quantile travel exceeded its nominal one by the largest such excess measured so far in
  the run (a deterministic function of the records: a resume ranks it alike) and is never
  feasible itself. So the answer is always a design whose Monte Carlo was run, and most of
  the samples are spent where the answer is decided (measured on the default floor: the
  candidates that could become the answer were 20 of the 191 within the limit);
- the samples run on the search's engine, each journaled (kind "sample"), so a resume
  simulates none of them again.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import SeatrigError
from ..parameters import DESIGN_VARIABLES, DesignBounds, Parameters
from .records import Evaluation

#: Monte Carlo samples per candidate by default. Each costs a simulation, so a candidate costs
#: 1 + N simulations where it gets one (see the screen above); 16 samples resolve P down to
#: 1/16 (with P = 0.1: at most 1 of the 16 may exceed).
DEFAULT_SAMPLES = 16
DISTRIBUTIONS = ("uniform", "normal")


@dataclasses.dataclass(frozen=True)
class ToleranceConstraint:
    """P(travel > limit) <= `max_exceedance` by a seeded Monte Carlo of `samples` draws.

    `tolerances`: (name, X, relative) each: half-width X in SI units, or in percent of the
    parameter's value when `relative`; `distribution`: "uniform" in +/- X or "normal" with
    X = 3 sigma (as `seatrig robustness`); `seed`: the draws' seed; `screen`: run the Monte
    Carlo only for the candidates that could become the answer (False: for every candidate,
    to measure what the screen changes).
    """

    tolerances: tuple
    max_exceedance: float
    samples: int = DEFAULT_SAMPLES
    seed: int = 0
    distribution: str = "uniform"
    screen: bool = True

    def __post_init__(self):
        p, n = self.max_exceedance, self.samples
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not (0 <= p < 1):
            raise SeatrigError(f"max exceedance {p!r} is not allowed: a probability in [0, 1), e.g. 0.1")
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise SeatrigError(f"samples {n!r} is not allowed: a whole number >= 2 of Monte Carlo samples")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SeatrigError(f"seed {self.seed!r} is not allowed: must be a whole number >= 0")
        if self.distribution not in DISTRIBUTIONS:
            raise SeatrigError(f"distribution {self.distribution!r} is not one of {', '.join(DISTRIBUTIONS)}")
        if not self.tolerances:
            raise SeatrigError("no tolerances given: use --tolerance NAME=±X (for example d_s=±0.02e-3)")
        names = [t[0] for t in self.tolerances]
        if len(set(names)) != len(names):
            raise SeatrigError(f"--tolerance {sorted(n for n in names if names.count(n) > 1)[0]!r} is given twice")
        object.__setattr__(self, "tolerances", tuple(sorted((str(a), float(x), bool(r)) for a, x, r in self.tolerances)))
        object.__setattr__(self, "max_exceedance", float(p))

    @classmethod
    def from_text(cls, texts, parameters: Parameters, max_exceedance: float, **options) -> "ToleranceConstraint":
        """From `--tolerance` texts (`NAME=±X` or `NAME=±X%`, `seatrig robustness`'s syntax)."""
        from ..robustness import parse_tolerance_spec
        return cls(tuple(parse_tolerance_spec(t, parameters) for t in texts), max_exceedance, **options)

    @property
    def allowed(self) -> int:
        """How many of the samples may exceed the limit: floor(P N) (the 1e-9 absorbs rounding:
        0.29 * 100 is 28.999999999999996)."""
        return int(math.floor(self.max_exceedance * self.samples + 1e-9))

    def widths(self, parameters: Parameters) -> dict[str, float]:
        """The absolute half-widths (SI units) at `parameters` (a candidate's own values)."""
        from ..robustness import tolerance_width
        return {name: tolerance_width(parameters, name, x, relative) for name, x, relative in self.tolerances}

    def draw(self, parameters: Parameters) -> list[Parameters]:
        """The N perturbed parameter sets of a candidate: `seatrig.robustness.draw_samples` with
        this seed, the same unit draws for every candidate."""
        from ..robustness import draw_samples
        return draw_samples(parameters, self.widths(parameters), self.samples, self.seed, self.distribution)

    def quantile_travel(self, travels: list) -> float:
        """The (m+1)-th largest of the samples' travels (m), m = `allowed`; a failed sample
        (None) counts as infinitely large: the limit holds for the Monte Carlo exactly when
        this is <= the limit (inf: more than m samples failed)."""
        ordered = sorted((math.inf if s is None else float(s) for s in travels), reverse=True)
        return ordered[self.allowed]

    def check_within(self, parameters: Parameters, bounds: DesignBounds) -> None:
        """SeatrigError, before anything runs, when a tolerance band reaches an impossible value
        somewhere in the search (a design variable at either bound, another parameter at its
        value): a sample there could not be drawn."""
        for name, x, relative in self.tolerances:
            at = [bounds.lower[name], bounds.upper[name]] if name in DESIGN_VARIABLES else [getattr(parameters, name)]
            for value in at:
                base = parameters.replace(**{name: value})
                width = self.widths(base)[name]
                for edge in (value - width, value + width):
                    try:
                        base.replace(**{name: edge})
                    except SeatrigError as exc:
                        where = f"at the bound {name}={value:g}" if name in DESIGN_VARIABLES else f"at {name}={value:g}"
                        raise SeatrigError(f"--tolerance {name}=±{x:g}{'%' if relative else ''} reaches an impossible "
                                           f"value {where} ({' '.join(str(exc).split())}); narrow the tolerance"
                                           + (" or the bounds" if name in DESIGN_VARIABLES else "")) from None

    def to_dict(self) -> dict:
        """As the run's settings and result.json record it (a resume must match it)."""
        return {"tolerances": {name: {"half_width": x, "relative": relative, "unit": "%" if relative else "SI"}
                               for name, x, relative in self.tolerances},
                "max_exceedance": self.max_exceedance, "samples": self.samples, "seed": self.seed,
                "distribution": self.distribution, "allowed_exceedances": self.allowed, "screen": self.screen}

    def describe(self) -> str:
        """One line: the tolerances, the distribution, the samples and the seed."""
        bands = ", ".join(f"{name} ±{x:g}{' %' if relative else ''}" for name, x, relative in self.tolerances)
        return f"{bands}; {self.distribution}, {self.samples} samples, seed {self.seed}"


def measured(travels: list, constraint: ToleranceConstraint, travel_limit: float) -> dict:
    """A candidate's tolerance record from its samples' travels (m; None: failed)."""
    from ..robustness import exceedance
    q = constraint.quantile_travel(travels)
    return {"screened": False, "travels": list(travels), "travel_quantile": q if math.isfinite(q) else None,
            "failed_samples": sum(1 for s in travels if s is None),
            "p_exceed": exceedance(travels, travel_limit), "travel_limit": travel_limit}


#: Why the screen gave a candidate no Monte Carlo.
OVER_THE_LIMIT = "nominal travel over the limit"
NOT_BETTER = "not better than the best feasible design"


def screened(record: Evaluation, excess: float, travel_limit: float, why: str) -> dict:
    """The tolerance record of a candidate the screen gave no Monte Carlo (`why`): its
    quantile travel estimated as the nominal one plus `excess` (m), the largest measured so far."""
    travel = record.travel
    return {"screened": True, "why": why, "travels": None, "failed_samples": None, "p_exceed": None,
            "travel_quantile": None if travel is None else travel + excess, "travel_limit": travel_limit}


def largest_excess(records: list[Evaluation]) -> float:
    """The largest measured (quantile travel - nominal travel), m, of `records`, 0 if none is
    above 0 (a failed quantile does not count)."""
    excesses = [r.tolerance["travel_quantile"] - r.travel for r in records
                if (r.tolerance or {}).get("screened") is False and r.tolerance["travel_quantile"] is not None
                and r.travel is not None]
    return max([0.0, *excesses])


def screen_reason(record: Evaluation, travel_limit: float, constraint: ToleranceConstraint, best: float,
                  key: str = "tfe") -> str | None:
    """Why an evaluated candidate gets no Monte Carlo (None: it gets one): with the screen on,
    its nominal travel exceeds the limit, or its criterion `key` is not below
    `best`, the best feasible value so far (inf: none yet)."""
    if not constraint.screen:
        return None
    if record.travel > travel_limit:
        return OVER_THE_LIMIT
    return None if record.value(key) < best else NOT_BETTER
