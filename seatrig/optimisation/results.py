"""What a search answers: `OptimisationResult` (one travel limit; `to_dict()` is result.json),
`ParetoResult` (the study; `to_dict()` is pareto_study.json) and its `NamedPoint`s (each
limit's answer; `to_dict()` is its entry in pareto.json)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .. import __version__


@dataclasses.dataclass
class OptimisationResult:
    """The answer of one optimisation; `to_dict()` is what result.json holds.

    `tfe`, `vdv_ratio`, `travel` (m), `max_deflection` (max |u|, m), `buffer_contact` and
    `exposure` (`seatrig.exposure.exposure_of`, 8 h; None from an evaluation without it) are
    those of the final re-simulation of `design`; `criterion` is what was minimised. `feasible` is
    False when no evaluated design met the limit (then `design` is the least-violating one
    and `smallest_travel_seen` says how close the search came). `travel_limit` is the limit
    as given, `effective_travel_limit` = travel_limit - `margin` the one the search held;
    `tolerance` (None without one): the tolerance constraint and the answer's Monte Carlo
    (`cmaes.tolerance_summary`).
    """

    design: dict
    tfe: float
    travel: float
    travel_limit: float | None
    feasible: bool
    evaluations: int
    seed: int
    excitation: dict
    nominal: dict
    bounds: dict
    budget: int
    stop: str
    generations: int
    smallest_travel_seen: float | None
    failed_evaluations: int
    settings: dict
    #: every candidate's `records.Evaluation`, in the order evaluated (not in result.json:
    #: evaluations.csv has them)
    records: list = dataclasses.field(default_factory=list, repr=False)
    cases: list | None = None  # each load case's TFE and travel for the answer (CasesObjective)
    #: evaluations of this call taken from the run's journal instead of simulated (a resume)
    reused_evaluations: int = 0
    criterion: str = "tfe"
    vdv_ratio: float | None = None
    exposure: dict | None = None
    max_deflection: float | None = None
    buffer_contact: bool | None = None
    margin: float = 0.0
    effective_travel_limit: float | None = None
    tolerance: dict | None = None
    #: every parameter of the seat at the answer (SI; the search's base with `design`), as
    #: `Parameters.to_dict()` gives it: what design.toml holds and `--parameters result.json` reads
    parameters: dict | None = None
    #: the seat model searched (`SeatModel.describe()`; None: the horizontal seat)
    model: dict | None = None

    @property
    def engineering(self) -> dict | None:
        """What the answer's design variables stand for (`seatrig.engineering`: spring rate,
        damper force at -/+0.1 m/s, breakaway and sliding friction), or None without `parameters`
        (or for a model without engineering figures)."""
        return _engineering(self.parameters, self.model)

    def to_dict(self) -> dict:
        return {"model": self.model, "design": dict(self.design), "parameters": self.parameters, "engineering": self.engineering,
                "criterion": self.criterion, "tfe": self.tfe,
                "vdv_ratio": self.vdv_ratio, "travel": self.travel,
                "max_deflection": self.max_deflection, "buffer_contact": self.buffer_contact,
                "exposure": self.exposure,
                "travel_limit": self.travel_limit, "margin": self.margin,
                "effective_travel_limit": self.effective_travel_limit, "tolerance": self.tolerance,
                "feasible": self.feasible,
                "evaluations": self.evaluations, "seed": self.seed, "excitation": self.excitation,
                "nominal": dict(self.nominal),
                "change_vs_nominal": change_vs_nominal(self.tfe, self.travel, self.vdv_ratio, self.nominal),
                "bounds": self.bounds, "budget": self.budget, "stop": self.stop,
                "generations": self.generations, "smallest_travel_seen": self.smallest_travel_seen,
                "failed_evaluations": self.failed_evaluations, "reused_evaluations": self.reused_evaluations,
                **({"cases": self.cases} if self.cases is not None else {}),
                "penalty_weight": self.settings.get("penalty"), "popsize": self.settings.get("popsize"),
                "sigma0": self.settings.get("sigma0"), "timestep": self.settings.get("timestep"),
                "units": units(self.model), "versions": _versions()}


#: The units of result.json's (and a named point's) numbers that have one (the horizontal
#: seat's design variables; `units` gives a model's own).
UNITS = {"travel": "m", "travel_limit": "m", "margin": "m", "effective_travel_limit": "m",
         "max_deflection": "m", "vdv_ratio": "-", "d_s": "m", "d_o": "m", "l_o": "m", "delta_f": "-"}


def units(model: dict | None) -> dict:
    """UNITS with the design variables of `model` (`SeatModel.describe()`; None: horizontal)."""
    from ..seat_models import HorizontalModel, model_from
    own = model_from(model).units
    return {**{k: v for k, v in UNITS.items() if k not in HorizontalModel.units}, **own}


def change_vs_nominal(tfe: float, travel: float, vdv_ratio: float | None, nominal: dict) -> dict:
    """An answer's TFE, travel and VDV ratio against the nominal design's (`nominal`, as
    `cmaes.nominal_summary` gives it), in percent; {} when the nominal design failed."""
    nominal_tfe, nominal_travel = nominal.get("tfe"), nominal.get("travel")
    if not (nominal_tfe and nominal_travel):
        return {}
    change = {"tfe_percent": 100.0 * (tfe / nominal_tfe - 1.0), "travel_percent": 100.0 * (travel / nominal_travel - 1.0)}
    nominal_vdv = nominal.get("vdv_ratio")
    if nominal_vdv and vdv_ratio is not None:
        change["vdv_ratio_percent"] = 100.0 * (vdv_ratio / nominal_vdv - 1.0)
    return change


def _engineering(parameters: dict | None, model: dict | None = None) -> dict | None:
    """What a seat's design variables stand for (`SeatModel.engineering`: for the horizontal
    seat `seatrig.engineering`), or None without `parameters`."""
    from ..seat_models import model_from
    return model_from(model).engineering(parameters)


@dataclasses.dataclass(frozen=True)
class PointSearch:
    """The ε-constraint search of one travel limit of a study: its evaluations, why it
    stopped, its generations, and its own answer's design (SI units)."""

    evaluations: int
    stop: str
    generations: int
    design: dict


@dataclasses.dataclass(frozen=True)
class GapFillingSummary:
    """The gap filling after a study's searches: its evaluations, rounds and why it stopped."""

    evaluations: int
    rounds: int
    stop: str

    def to_dict(self) -> dict:
        return {"evaluations": self.evaluations, "rounds": self.rounds, "stop": self.stop}


@dataclasses.dataclass(frozen=True)
class PolishSummary:
    """The named points' polish (`polish`): its evaluations, rounds, why it stopped and each
    travel limit's last trust-region size (standard deviation in the unit box, tightest limit
    first)."""

    evaluations: int
    rounds: int
    stop: str
    step_sizes: list[float]

    def to_dict(self) -> dict:
        return {"evaluations": self.evaluations, "rounds": self.rounds, "stop": self.stop,
                "step_sizes": list(self.step_sizes)}


def _with_stages(out: dict, polish: PolishSummary | None, gap_filling: GapFillingSummary | None) -> dict:
    """A search summary's dict with the polish and the gap filling that followed it, when they ran."""
    if polish is not None:
        out["polish"] = polish.to_dict()
    if gap_filling is not None:
        out["gap_filling"] = gap_filling.to_dict()
    return out


@dataclasses.dataclass(frozen=True)
class EpsilonSummary:
    """What the ε-constraint searches of a study did: the evaluations and the reason to stop
    of each travel limit's search (keyed by the point's number, 1 = the tightest limit)."""

    points_searched: int
    evaluations_per_point: dict[int, int]
    stops: dict[int, str]
    polish: PolishSummary | None = None
    gap_filling: GapFillingSummary | None = None
    method: str = dataclasses.field(default="epsilon", init=False)

    def to_dict(self) -> dict:
        out = {"method": self.method, "points_searched": self.points_searched,
               "evaluations_per_point": {str(i): n for i, n in sorted(self.evaluations_per_point.items())},
               "stops": {str(i): s for i, s in sorted(self.stops.items())}}
        return _with_stages(out, self.polish, self.gap_filling)


@dataclasses.dataclass(frozen=True)
class ComoSummary:
    """What COMO-CMA-ES did over a study's front: its kernels, iterations, evaluations, why it
    stopped and the HV rule's window (evaluations) it stopped under."""

    kernels: int
    iterations: int
    evaluations: int
    stop: str
    hv_window: int
    polish: PolishSummary | None = None
    gap_filling: GapFillingSummary | None = None
    method: str = dataclasses.field(default="comocma", init=False)

    def to_dict(self) -> dict:
        out = {"method": self.method, "kernels": self.kernels, "iterations": self.iterations,
               "evaluations": self.evaluations, "stop": self.stop, "hv_window": self.hv_window}
        return _with_stages(out, self.polish, self.gap_filling)


@dataclasses.dataclass(frozen=True)
class SurrogateSummary:
    """What the surrogate-assisted search did over a study's front (`surrogate`): its Sobol
    start's size, rounds (the start included), evaluations, why it stopped and the HV rule's
    window (evaluations) it stopped under."""

    initial: int
    rounds: int
    evaluations: int
    stop: str
    hv_window: int
    polish: PolishSummary | None = None
    gap_filling: GapFillingSummary | None = None
    method: str = dataclasses.field(default="surrogate", init=False)

    def to_dict(self) -> dict:
        out = {"method": self.method, "initial": self.initial, "rounds": self.rounds,
               "evaluations": self.evaluations, "stop": self.stop, "hv_window": self.hv_window}
        return _with_stages(out, self.polish, self.gap_filling)


@dataclasses.dataclass(frozen=True)
class NamedPoint:
    """One named point of a Pareto study: the archive's best design within `travel_limit` (m),
    simulated once more in full; `to_dict()` is what pareto.json holds for it (and
    points/NN/result.json), shaped like result.json.

    `tfe`, `vdv_ratio`, `travel` (m), `max_deflection` (m), `buffer_contact`, `exposure`,
    `cases`: the final simulation's; `feasible`: it meets the limit (False: no design did,
    and this is the smallest travel seen); `found_by`: which search evaluated the design
    first; `search`: the limit's own ε-constraint search (None with COMO-CMA-ES, or a limit
    that had none); `removed_because`: why the study removed it (dominated, a repeat), None for
    a kept one. `seed`, `excitation`, `nominal` (`cmaes.nominal_summary`), `bounds`, `budget`,
    `settings` (the journal's header) and `criterion` are the study's."""

    point: int
    travel_limit: float
    design: dict
    tfe: float
    travel: float
    feasible: bool
    found_by: str
    parameters: dict
    seed: int
    excitation: dict
    nominal: dict
    bounds: dict
    budget: int
    settings: dict
    criterion: str = "tfe"
    vdv_ratio: float | None = None
    max_deflection: float | None = None
    buffer_contact: bool | None = None
    exposure: dict | None = None
    cases: list | None = None
    search: PointSearch | None = None
    removed_because: str | None = None

    @property
    def model(self) -> dict | None:
        """The study's seat model (`SeatModel.describe()`, from the settings)."""
        return self.settings.get("model")

    def value(self, key: str):
        """The criterion `key` ("tfe" or "vdv_ratio")."""
        if key not in ("tfe", "vdv_ratio"):
            raise ValueError(f"criterion key {key!r} is not one of tfe, vdv_ratio")
        return getattr(self, key)

    @property
    def engineering(self) -> dict | None:
        """What the point's design variables stand for (as `OptimisationResult.engineering`)."""
        return _engineering(self.parameters, self.model)

    def to_dict(self) -> dict:
        """The point as pareto.json has it: result.json's keys, in its order (the margin is 0,
        the effective limit the limit itself; no tolerance; the counts of evaluations and
        generations, the stop and the smallest travel are the limit's own search's, 0, "" and
        None without one; nothing was reused for the point), then the point's number,
        `found_by` and, for a removed point, `removed_because`."""
        search = self.search
        return {"model": self.model, "design": dict(self.design), "parameters": self.parameters, "engineering": self.engineering,
                "criterion": self.criterion, "tfe": self.tfe, "vdv_ratio": self.vdv_ratio, "travel": self.travel,
                "max_deflection": self.max_deflection, "buffer_contact": self.buffer_contact,
                "exposure": self.exposure, "travel_limit": self.travel_limit, "margin": 0.0,
                "effective_travel_limit": self.travel_limit, "tolerance": None, "feasible": self.feasible,
                "evaluations": search.evaluations if search else 0, "seed": self.seed, "excitation": self.excitation,
                "nominal": dict(self.nominal),
                "change_vs_nominal": change_vs_nominal(self.tfe, self.travel, self.vdv_ratio, self.nominal),
                "bounds": self.bounds, "budget": self.budget, "stop": search.stop if search else "",
                "generations": search.generations if search else 0, "smallest_travel_seen": None,
                "failed_evaluations": 0, "reused_evaluations": 0,
                **({"cases": self.cases} if self.cases is not None else {}),
                "penalty_weight": self.settings.get("penalty"), "popsize": self.settings.get("popsize"),
                "sigma0": self.settings.get("sigma0"), "timestep": self.settings.get("timestep"),
                "units": units(self.model), "versions": _versions(), "point": self.point, "found_by": self.found_by,
                **({"removed_because": self.removed_because} if self.removed_because is not None else {})}


@dataclasses.dataclass
class ParetoResult:
    """The Pareto study: `points` (the non-dominated `NamedPoint`s, sorted by travel),
    `dominated` (the removed ones, each with `removed_because`), `travel_range` (lo, hi) in m,
    `nominal`; `to_dict()` is pareto_study.json."""

    points: list
    dominated: list
    travel_range: tuple
    nominal: dict
    limits: list
    range_source: str
    excitation: dict
    settings: dict
    #: the evaluation (`records.Evaluation`) of each of the bounds' 16 corner designs
    corners: list = dataclasses.field(default_factory=list)
    #: evaluations taken from the study's journals instead of simulated (a resume)
    reused_evaluations: int = 0
    method: str = "epsilon"
    #: {value, reference_point, reference_source, units, attainment: [[n, HV after n evaluations]]}
    #: (None when the nominal design failed: no reference point)
    hypervolume: dict | None = None
    #: the non-dominated feasible evaluations: [{travel, tfe, vdv_ratio, design}] by travel
    front: list = dataclasses.field(default_factory=list)
    #: every simulation of the searches (nominal and corners included; not the final re-simulations)
    evaluations: int = 0
    #: what the search method did (`EpsilonSummary`: evaluations per point and why each stopped;
    #: `ComoSummary`: COMO-CMA-ES's iterations), with the polish's `PolishSummary` and the gap
    #: filling's `GapFillingSummary`
    search: "EpsilonSummary | ComoSummary | SurrogateSummary | None" = None
    #: `front_measures.front_measures`: the best 10-, 20-, 50-point subsets' HV, and with a
    #: reference front its HV fraction and the staircase gap (None when the nominal design failed)
    front_measures: dict | None = None

    def to_dict(self) -> dict:
        return {"model": self.settings.get("model"), "points": [p.to_dict() for p in self.points], "dominated": [p.to_dict() for p in self.dominated],
                "travel_range": list(self.travel_range),
                "travel_limits": list(self.limits), "range_source": self.range_source, "nominal": self.nominal,
                "excitation": self.excitation, "corners": [c.to_record() for c in self.corners],
                "method": self.method, "hypervolume": self.hypervolume, "front_measures": self.front_measures,
                "front": self.front,
                "search": self.search.to_dict() if self.search is not None else {}, "stopping": self.settings.get("stopping"),
                "evaluations": self.evaluations,
                "reused_evaluations": self.reused_evaluations,
                "criterion": self.settings.get("criterion", "tfe"),
                **{k: self.settings[k] for k in ("bounds", "budget", "seed", "penalty", "timestep")},
                "versions": _versions()}


def _versions() -> dict:
    import cma
    import mujoco
    return {"seatrig": __version__, "cma": cma.__version__, "mujoco": mujoco.__version__, "numpy": np.__version__}
