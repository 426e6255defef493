"""What a search answers: `OptimisationResult` (one travel limit; `to_dict()` is result.json)
and `ParetoResult` (the study; `to_dict()` is pareto_study.json)."""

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
    (`_CmaesRun.tolerance_summary`).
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

    @property
    def engineering(self) -> dict | None:
        """What the answer's design variables stand for (`seatrig.engineering`: spring rate,
        damper force at -/+0.1 m/s, breakaway and sliding friction), or None without `parameters`."""
        if self.parameters is None:
            return None
        from ..engineering import engineering_figures
        from ..parameters import Parameters
        return engineering_figures(Parameters.from_dict(self.parameters))

    def to_dict(self) -> dict:
        nominal_tfe, nominal_travel = self.nominal.get("tfe"), self.nominal.get("travel")
        change = {}
        if nominal_tfe and nominal_travel:
            change = {"tfe_percent": 100.0 * (self.tfe / nominal_tfe - 1.0),
                      "travel_percent": 100.0 * (self.travel / nominal_travel - 1.0)}
            nominal_vdv = self.nominal.get("vdv_ratio")
            if nominal_vdv and self.vdv_ratio is not None:
                change["vdv_ratio_percent"] = 100.0 * (self.vdv_ratio / nominal_vdv - 1.0)
        return {"design": dict(self.design), "parameters": self.parameters, "engineering": self.engineering,
                "criterion": self.criterion, "tfe": self.tfe,
                "vdv_ratio": self.vdv_ratio, "travel": self.travel,
                "max_deflection": self.max_deflection, "buffer_contact": self.buffer_contact,
                "exposure": self.exposure,
                "travel_limit": self.travel_limit, "margin": self.margin,
                "effective_travel_limit": self.effective_travel_limit, "tolerance": self.tolerance,
                "feasible": self.feasible,
                "evaluations": self.evaluations, "seed": self.seed, "excitation": self.excitation,
                "nominal": dict(self.nominal), "change_vs_nominal": change,
                "bounds": self.bounds, "budget": self.budget, "stop": self.stop,
                "generations": self.generations, "smallest_travel_seen": self.smallest_travel_seen,
                "failed_evaluations": self.failed_evaluations, "reused_evaluations": self.reused_evaluations,
                **({"cases": self.cases} if self.cases is not None else {}),
                "penalty_weight": self.settings.get("penalty"), "popsize": self.settings.get("popsize"),
                "sigma0": self.settings.get("sigma0"), "timestep": self.settings.get("timestep"),
                "units": {"travel": "m", "travel_limit": "m", "margin": "m", "effective_travel_limit": "m",
                          "max_deflection": "m", "vdv_ratio": "-", "d_s": "m", "d_o": "m", "l_o": "m", "delta_f": "-"},
                "versions": _versions()}


@dataclasses.dataclass
class ParetoResult:
    """The Pareto study: `points` (non-dominated result dicts, sorted by travel), `dominated`
    (removed points, each with `removed_because`), `travel_range` (lo, hi) in m, `nominal`."""

    points: list
    dominated: list
    travel_range: tuple
    nominal: dict
    limits: list
    range_source: str
    excitation: dict
    settings: dict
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
    #: what the search method did (evaluations per point and why each stopped, or COMO's iterations)
    search: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"points": self.points, "dominated": self.dominated, "travel_range": list(self.travel_range),
                "travel_limits": list(self.limits), "range_source": self.range_source, "nominal": self.nominal,
                "excitation": self.excitation, "corners": self.corners,
                "method": self.method, "hypervolume": self.hypervolume, "front": self.front,
                "search": self.search, "stopping": self.settings.get("stopping"),
                "evaluations": self.evaluations,
                "reused_evaluations": self.reused_evaluations,
                "criterion": self.settings.get("criterion", "tfe"),
                **{k: self.settings[k] for k in ("bounds", "budget", "seed", "penalty", "timestep")},
                "versions": _versions()}


def _versions() -> dict:
    import cma
    import mujoco
    return {"seatrig": __version__, "cma": cma.__version__, "mujoco": mujoco.__version__, "numpy": np.__version__}
