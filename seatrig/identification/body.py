"""Body identification from a seated test: floor and seat-frame acceleration records.

The parameters named in `names` (any of docs/model.md §2's body parameters, and suspension
parameters if asked) are fitted so that the simulated seat-frame acceleration matches the
measured one. The objective is the mismatch of the measured and simulated transmissibility
(H1 = P_fs / P_ff, `seatrig.criteria.transmissibility`, both from the same Welch settings)
over the band where the measured coherence is >= `MIN_COHERENCE` (and inside
`BAND_HZ`): the mean over that band of |ln H_sim - ln H_meas|^2, i.e. the squared log-
magnitude ratio plus the squared phase difference (rad).

It is minimised with CMA-ES (pycma) over bounded, log-scaled parameters (unit space
[0, 1] = [lower, upper] in ln): `BodyFit`, an ask/tell search run by the optimisation's one
loop (`seatrig.optimisation.loop`), a whole generation evaluated through any executor
(`seatrig.executors`), every finished evaluation journaled (`seatrig.optimisation.Journal`):
a seeded run asks the same samples again, so `resume=True` reuses every journaled
evaluation and finishes with the answer of an uninterrupted run.

How well each parameter is determined: a profile of the objective at the optimum, each
parameter moved by a factor exp(+/-PROFILE_STEP) with the others fixed; the relative rise
of the objective is reported, and a parameter whose rise is below `MIN_PROFILE_RISE` (or
that sits at a bound) is flagged as poorly determined; a negative rise means the search
stopped short of the minimum along that parameter (a larger budget is needed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .. import criteria
from ..errors import SeatrigError, SimulationDiverged
from ..excitation import Excitation
from ..parameters import Parameters
from ..optimisation.journal import journal_key
from ..optimisation.protocol import Candidate, SearchMethod, own_generator, pycma_random_options
from ..simulation import DEFAULT_TIMESTEP_S, simulate

MIN_COHERENCE = 0.8
BAND_HZ = (0.5, 20.0)
#: The transmissibility and its coherence are averaged over at least this many Welch segments
#: (Hann, 50 % overlap): with one segment the coherence is exactly 1 whatever the records are,
#: and unrelated records reach 0.8 at ~1/K of the frequencies for K segments.
MIN_SEGMENTS = 8
#: Shortest Welch segment (s): a frequency resolution of 0.25 Hz or finer at the band's 0.5 Hz.
MIN_SEGMENT_S = 4.0
#: Default bounds: the given value divided and multiplied by this factor.
DEFAULT_RANGE_FACTOR = 4.0
PROFILE_STEP = 0.1
MIN_PROFILE_RISE = 0.02
#: The objective of a simulation that diverged or failed.
FAILED_OBJECTIVE = 1e6
BODY_PARAMETERS = ("m1", "m2", "m3", "c12", "c23", "c2", "k12", "k23", "k2")


def welch_segment(n: int, sample_rate: float) -> int:
    """Samples per Welch segment of a seated record of `n` samples: the criteria's default
    (8.192 s), halved down to MIN_SEGMENT_S until the record holds MIN_SEGMENTS segments;
    a record too short for that is refused."""
    segment = int(2 ** round(math.log2(criteria.WELCH_SEGMENT_S * sample_rate)))
    count = lambda m: (n - m) // (m // 2) + 1 if n >= m else 0  # noqa: E731  (50 % overlap)
    while count(segment) < MIN_SEGMENTS and segment // 2 >= MIN_SEGMENT_S * sample_rate:
        segment //= 2
    if count(segment) < MIN_SEGMENTS:
        needed = segment * (MIN_SEGMENTS + 1) / 2 / sample_rate
        raise SeatrigError(f"the seated records are {n / sample_rate:.4g} s long: too short for an averaged "
                           f"transmissibility estimate ({MIN_SEGMENTS} Welch segments of {segment / sample_rate:.4g} s, "
                           f"50 % overlap, need at least {needed:.4g} s)")
    return segment


def _transmissibility(floor_a: np.ndarray, seat_a: np.ndarray, sample_rate: float):
    return criteria.transmissibility(floor_a, seat_a, sample_rate, welch_segment(floor_a.size, sample_rate))


def measured_target(floor: Excitation, seat_acceleration: np.ndarray) -> dict:
    """The measured transmissibility over the coherent band: {f, H (complex), band}."""
    if seat_acceleration.size != floor.n:
        raise SeatrigError(f"the seat record has {seat_acceleration.size} samples and the floor record {floor.n}: "
                           "they must be sampled together")
    f, h, coh = _transmissibility(floor.a, seat_acceleration, floor.sample_rate)
    band = (f >= BAND_HZ[0]) & (f <= BAND_HZ[1]) & (coh >= MIN_COHERENCE) & np.isfinite(h) & (np.abs(h) > 0)
    if np.count_nonzero(band) < 5:
        raise SeatrigError(f"the floor and seat records are coherent (>= {MIN_COHERENCE}) at only "
                           f"{np.count_nonzero(band)} frequencies in {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz: "
                           "at least 5 are needed to fit")
    return {"f": f[band], "H": h[band], "band": band}


def mismatch(h_sim: np.ndarray, h_meas: np.ndarray) -> float:
    """Mean |ln H_sim - ln H_meas|^2 (log-magnitude ratio and phase difference, wrapped)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.log(h_sim / h_meas)
    if not np.all(np.isfinite(d)):
        return FAILED_OBJECTIVE
    return float(np.mean(d.real ** 2 + d.imag ** 2))


def evaluate_body(parameters: Parameters, excitation, names: Sequence[str], values: Sequence[float],
                  target_H: np.ndarray, band: np.ndarray, timestep: float = DEFAULT_TIMESTEP_S) -> dict:
    """One evaluation (a worker runs it): the objective of `parameters` with names = values;
    never raises for a bad candidate (a failed simulation is FAILED_OBJECTIVE)."""
    if hasattr(excitation, "resolve"):
        excitation = excitation.resolve()
    try:
        p = parameters.replace(**dict(zip(names, (float(v) for v in values))))
        result = simulate(p, excitation, timestep=timestep)
        _, h, _ = _transmissibility(excitation.a, result.a1, excitation.sample_rate)
        return {"objective": mismatch(h[band], target_H), "failed": None}
    except (SeatrigError, SimulationDiverged) as exc:
        return {"objective": FAILED_OBJECTIVE, "failed": str(exc)}


def default_bounds(base: Parameters, names: Sequence[str]) -> dict[str, tuple[float, float]]:
    bounds = {}
    for n in names:
        v = getattr(base, n)
        if not isinstance(v, float) or not v > 0:
            raise SeatrigError(f"--fit {n}: only parameters with a positive given value can be fitted "
                               f"(log-scaled); {n} = {v!r}")
        bounds[n] = (v / DEFAULT_RANGE_FACTOR, v * DEFAULT_RANGE_FACTOR)
    return bounds


class BodyObjective:
    """The evaluation of one candidate of the body fit in the signature every batch evaluation
    has (`optimisation.batch.BatchEvaluator`): (parameters, excitation, design, timestep),
    with `design` the fitted parameters' values by name (picklable: workers run it)."""

    def __init__(self, names: Sequence[str], target_H: np.ndarray, band: np.ndarray):
        self.names, self.target_H, self.band = list(names), target_H, band

    def __call__(self, parameters: Parameters, excitation, design: dict, timestep: float = DEFAULT_TIMESTEP_S) -> dict:
        return evaluate_body(parameters, excitation, self.names, [design[n] for n in self.names], self.target_H,
                             self.band, timestep)


class BodyFit(SearchMethod):
    """The body fit's CMA-ES as an ask/tell search (`optimisation.protocol`): pycma on the
    log-scaled unit box, drawing from its own generator, until pycma's rules stop it."""

    def __init__(self, names: list[str], x0, lo: np.ndarray, hi: np.ndarray, budget: int, seed: int, sigma0: float):
        import cma

        self.names, self.lo, self.hi, self.budget = names, lo, hi, budget
        # pycma needs two dimensions or more: a single parameter gets a second, inert coordinate
        start = list(x0) + ([0.5] if len(names) == 1 else [])
        # pycma's seed 0 means "seed from the clock": seed + 1 keeps every --seed reproducible (as optimize does)
        self.es = cma.CMAEvolutionStrategy(start, sigma0, {"bounds": [0.0, 1.0], "maxfevals": budget, "verbose": -9,
                                                           **pycma_random_options(own_generator(seed + 1)),
                                                           "tolfun": 1e-9, "tolx": 1e-5})
        self.history: list[dict] = []
        self.generation = 0
        self._asked = None

    def values(self, x) -> list[float]:
        """Unit box -> the fitted parameters' values (SI)."""
        return [float(math.exp(l + (h - l) * xi)) for xi, l, h in zip(x[:len(self.names)], self.lo, self.hi)]

    def stop(self) -> str | None:
        reasons = self.es.stop()
        return ", ".join(f"{k}" for k in reasons) if reasons else None

    def ask(self) -> list[Candidate]:
        self._asked = self.es.ask()
        return [Candidate(dict(zip(self.names, v)), journal_key("candidate", None, v))
                for v in (self.values(x) for x in self._asked)]

    def measure(self, candidates, evaluations, evaluate) -> list[dict]:
        return [r if "objective" in r else {"objective": FAILED_OBJECTIVE, "failed": r.get("error")}
                for r in evaluations]

    def tell(self, candidates, evaluations) -> None:
        self.es.tell(self._asked, [r["objective"] for r in evaluations])
        self.generation += 1
        self.history += [{"values": dict(c.design), **r} for c, r in zip(candidates, evaluations)]

    def progress(self) -> dict:
        return {"generation": self.es.countiter, "evaluations": len(self.history), "budget": self.budget,
                "best": min(r["objective"] for r in self.history)}

    def result(self) -> dict:
        return min(self.history, key=lambda r: r["objective"])


def fit_body(base: Parameters, floor: Excitation, seat_acceleration: np.ndarray, names: Sequence[str],
             out_dir, engine=None, budget: int = 240, seed: int = 1, sigma0: float = 0.25,
             resume: bool = False, timestep: float = DEFAULT_TIMESTEP_S, bounds=None,
             progress: Callable[[dict], None] | None = None) -> dict:
    """CMA-ES fit of `names` (see the module docstring); returns the result dictionary.
    `progress(info)` after each generation: generation, evaluations, budget, best (objective)."""
    from ..optimisation.batch import BatchEvaluator
    from ..optimisation.journal import Journal
    from ..optimisation.loop import evaluate_candidates, run_search

    names = list(names)
    unknown = [n for n in names if n not in Parameters.names()]
    if unknown:
        raise SeatrigError(f"--fit {unknown[0]!r} is not a parameter: allowed are {', '.join(Parameters.names())}")
    if not names or len(set(names)) != len(names):
        raise SeatrigError("--fit needs one or more different parameter names, e.g. --fit m2,k12,c12")
    bounds = bounds or default_bounds(base, names)
    target = measured_target(floor, seat_acceleration)
    lo = np.array([math.log(bounds[n][0]) for n in names])
    hi = np.array([math.log(bounds[n][1]) for n in names])
    x0 = np.clip((np.array([math.log(getattr(base, n)) for n in names]) - lo) / (hi - lo), 0.0, 1.0)
    out = Path(out_dir)
    settings = {"kind": "body", "names": names, "bounds": {n: list(bounds[n]) for n in names}, "seed": seed,
                "sigma0": sigma0, "budget": budget, "timestep": timestep, "floor": floor.fingerprint,
                "target": [[float(z.real), float(z.imag)] for z in target["H"]], "base": base.to_dict()}
    journal = Journal.opened(out / "journal.jsonl", settings, resume)
    reused = len(journal.entries)
    evaluator = BatchEvaluator.on(engine, BodyObjective(names, target["H"], target["band"]), base, floor, timestep,
                                  journal, broken_hint="; the fit can be continued with --resume")
    method = BodyFit(names, x0, lo, hi, budget, seed, sigma0)
    run_search(method, evaluator, progress=progress, folder=out)
    history, evaluations = method.history, len(method.history)
    best = min(history, key=lambda r: r["objective"])
    best_values = [best["values"][n] for n in names]
    # profile of the objective around the optimum
    moves = []
    for j in range(len(names)):
        for sign in (-1.0, 1.0):
            v = list(best_values)
            v[j] *= math.exp(sign * PROFILE_STEP)
            moves.append(v)
    profile_results = evaluate_candidates(evaluator, [Candidate(dict(zip(names, v)), journal_key("profile", None, v))
                                                      for v in moves], out)
    profile = {}
    for j, n in enumerate(names):
        down, up = profile_results[2 * j]["objective"], profile_results[2 * j + 1]["objective"]
        rise = (min(down, up) - best["objective"]) / max(best["objective"], 1e-12)
        at_bound = any(abs(math.log(best_values[j]) - b) < 1e-3 * (hi[j] - lo[j]) for b in (lo[j], hi[j]))
        curvature = (down + up - 2 * best["objective"]) / PROFILE_STEP ** 2
        profile[n] = {"objective_down": down, "objective_up": up, "relative_rise": rise,
                      "determined": bool(rise >= MIN_PROFILE_RISE and not at_bound), "at_bound": at_bound,
                      "at_minimum": bool(rise >= 0),  # False: the search stopped short (raise --budget)
                      # ln-scale half-width where the objective rises by 10 % (a curvature estimate)
                      "relative_half_width_10pct": (math.sqrt(0.2 * best["objective"] / curvature)
                                                    if curvature > 0 else None)}
    return {"names": names, "values": dict(zip(names, best_values)), "objective": best["objective"],
            "evaluations": evaluations, "reused_from_journal": reused, "profile": profile,
            "band_hz": [float(target["f"][0]), float(target["f"][-1])], "band_frequencies": int(target["f"].size),
            "bounds": settings["bounds"], "stop": {k: str(v) for k, v in method.es.stop().items()},
            "failed_evaluations": sum(1 for r in history if r.get("failed"))}


def predictive_check(p: Parameters, floor: Excitation, seat_acceleration: np.ndarray,
                     timestep: float = DEFAULT_TIMESTEP_S) -> dict:
    """The fitted model on a record it did not see: measured and simulated TFE, and their
    transmissibility mismatch."""
    if seat_acceleration.size != floor.n:
        raise SeatrigError(f"the check seat record has {seat_acceleration.size} samples and its floor record "
                           f"{floor.n}: they must be sampled together")
    result = simulate(p, floor, timestep=timestep)
    measured = criteria.transmissibility_factor(seat_acceleration, floor.a, floor.sample_rate)
    target = measured_target(floor, seat_acceleration)
    _, h, _ = _transmissibility(floor.a, result.a1, floor.sample_rate)
    return {"tfe_measured": measured, "tfe_predicted": result.tfe,
            "tfe_error": result.tfe / measured - 1.0, "objective": mismatch(h[target["band"]], target["H"])}
