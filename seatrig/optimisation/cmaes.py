"""One optimisation: CMA-ES search of the design under one travel limit (docs/model.md §11).

`optimize` minimises TFE(x_d) (or, with `SearchSettings.criterion == "vdv"`, the VDV ratio
seat/floor) over the four design variables x_d = (d_s, d_o, l_o, delta_f) subject to
s_tx(x_d) <= travel_limit and the bounds:

- `CmaesSearch`: pycma's ask/tell (`cma.CMAEvolutionStrategy`) on the variables scaled to
  [0, 1] by their bounds (see `objective`), bounded by pycma's `bounds` option, drawing from
  its own generator; start at the given design (default: the parameters' own, clipped into the
  bounds), step sigma0 in those units (default SIGMA0, a quarter of every range);
- the objective is the penalised TFE of `objective.penalised`; the answer is the best
  feasible design evaluated (else the least-violating one, with `feasible: false`);
- every evaluation runs through the one loop (`loop.run_search`): a whole generation is
  evaluated on the engine before it is told to pycma in ask order, so a seeded run gives the
  same answer with any number of workers, and after any number of interruptions and resumes
  (the journal is the run's only storage: a resume runs the search again, taking every
  journaled evaluation back instead of simulating it);
- stopping: the evaluation budget (at most that many evaluations, in whole generations) and
  pycma's own rules (tolfun TOLFUN on TFE, tolx TOLX in scaled units, stagnation, ...);
- the answer is simulated once more at the end and those numbers are reported, with the
  operator's exposure (`seatrig.exposure.exposure_of`) of the answer and of the nominal
  design (only for those two: the candidates' records stay small).

Files in `out_dir`: journal.jsonl (`journal`), and result.json, design.toml and
evaluations.csv (`outputs`), which are derived from it.
"""

from __future__ import annotations

import concurrent.futures
import math
from pathlib import Path
from typing import Callable

import numpy as np

from .. import __version__, files
from ..errors import SeatrigError, SimulationDiverged, finite, shown
from ..evaluation import evaluate_design
from ..excitation import Excitation
from ..parameters import Parameters
from .batch import BatchEvaluator
from .interrupts import OptimisationInterrupted, interrupts_deferred
from .journal import JOURNAL_NAME, Journal, journal_key, run_folder
from .loop import evaluate_candidates, run_search
from .protocol import Candidate, SearchMethod, own_generator, pycma_random_options
from .records import Evaluation, evaluations_of
from .objective import best_feasible, design_values, from_unit, in_bounds, least_violating, penalised, to_unit
from .outputs import write_evaluations, write_optimisation_files
from .results import OptimisationResult
from .settings import SearchSettings
from .tolerance import NOT_BETTER, OVER_THE_LIMIT, ToleranceConstraint, largest_excess, measured, screen_reason, screened

#: pycma stopping tolerances: change of f (TFE) and of x (fraction of each range).
TOLFUN = 1e-5
TOLX = 1e-4


def optimize(parameters: Parameters, excitation: Excitation, travel_limit: float | None,
             search: SearchSettings | None = None, *, executor: concurrent.futures.Executor | None = None,
             out_dir=None, resume: bool = False, progress: Callable[[dict], None] | None = None,
             x0: dict | None = None, evaluate: Callable = evaluate_design, margin: float = 0.0,
             tolerance: ToleranceConstraint | None = None,
             stop_rule: Callable[[list[Evaluation]], str | None] | None = None, **search_options) -> OptimisationResult:
    """Minimise TFE (or the VDV ratio: `criterion="vdv"`) over the design variables subject
    to travel <= `travel_limit` - `margin` (m: the effective limit; `margin` 0 by default).

    `search`: the `SearchSettings` (bounds, budget, seed, penalty, popsize, sigma0, timestep,
    criterion), or give those as keywords instead (`bounds=..., budget=...`).
    `travel_limit=None` searches without a limit. `executor`: any
    `concurrent.futures.Executor` (see `seatrig.executors`); None evaluates in this process.
    `out_dir`: where journal.jsonl, evaluations.csv, result.json and design.toml go (None:
    nothing is written, and nothing can be resumed). `resume`: continue the run whose journal
    is in `out_dir` (same settings required); the answer equals an uninterrupted run.
    `progress(info)`: called after each generation with generation, evaluations, budget,
    best_feasible_tfe. `x0`: start design (SI; default the parameters' design clipped into
    the bounds). `evaluate`: the function that evaluates a design (signature of
    `evaluate_design`; a `CasesObjective` for load cases). `tolerance`: a
    `ToleranceConstraint`; a design is then feasible only if its nominal travel meets the
    effective limit and its seeded Monte Carlo over the tolerances gives P(travel > effective
    limit) <= its max_exceedance (see `optimisation.tolerance`; the samples run on
    `executor` and are journaled; `budget` counts the candidates, not them).
    `stop_rule(records)`: asked before each generation with the evaluations so far; a reason
    (a string) ends the search there with the best design found (its `stop`), e.g. a cancel.

    With `out_dir`, every finished evaluation is journaled as it completes (`Journal`,
    out_dir/journal.jsonl), and the journal is all a resume needs: the run starts again and
    takes every journaled result instead of simulating it (`reused_evaluations` counts them).
    Ctrl-C raises `OptimisationInterrupted` (a KeyboardInterrupt) once the evaluations in
    flight have finished and been journaled.
    """
    travel_limit = _checked_limit(travel_limit)
    margin = checked_margin(margin, travel_limit)
    search = SearchSettings.from_options(search, search_options)
    if tolerance is not None:
        if not isinstance(tolerance, ToleranceConstraint):
            raise SeatrigError(f"tolerance {tolerance!r} is not allowed: must be a ToleranceConstraint")
        if travel_limit is None:
            raise SeatrigError("a tolerance constraint needs a travel limit")
        if getattr(evaluate, "fingerprint", None) is not None:
            raise SeatrigError("tolerances and load cases do not go together (yet): give --tolerance or --cases")
        tolerance.check_within(parameters, search.bounds)
    x_start = start_point(parameters, x0, search)
    folder, new_outputs = run_folder(out_dir, resume, "run")
    settings = run_settings(parameters, excitation, travel_limit, search, x_start, evaluate, margin, tolerance)
    journal = Journal.opened(folder / JOURNAL_NAME, settings, resume) if folder is not None else None
    evaluator = BatchEvaluator.on(executor, evaluate, parameters, excitation, search.timestep, journal,
                                  broken_hint="; the run can be continued with --resume")
    on_generation = None if folder is None else (lambda records: write_evaluations(folder / "evaluations.csv", records))
    result = search_limit(parameters, excitation, evaluator, x_start, search, settings, travel_limit=travel_limit,
                          margin=margin, progress=progress, tolerance=tolerance, folder=folder,
                          on_generation=on_generation, new_outputs=new_outputs, stop_rule=stop_rule)
    if folder is not None:
        try:
            with interrupts_deferred():
                write_optimisation_files(folder, result.records, result.to_dict())
        except KeyboardInterrupt:
            raise OptimisationInterrupted(folder, result.generations) from None
    return result


def start_point(parameters: Parameters, x0: dict | None, search: SearchSettings) -> np.ndarray:
    """The search's start in the unit box: `x0` (SI; default the parameters' design), clipped
    into the bounds."""
    start = dict(parameters.design if x0 is None else x0)
    variables = search.bounds.variables
    unknown = sorted(set(start) - set(variables))
    if unknown:
        raise SeatrigError(f"unknown design variable {unknown[0]!r} in x0: allowed are {', '.join(variables)}")
    return np.clip(to_unit({**parameters.design, **start}, search.bounds), 0.0, 1.0)


def _checked_limit(travel_limit) -> float | None:
    if travel_limit is None:
        return None
    if isinstance(travel_limit, bool) or not isinstance(travel_limit, (int, float)) \
            or not finite(travel_limit) or travel_limit <= 0:
        raise SeatrigError(f"travel limit {shown(travel_limit)} m is not allowed: must be finite and > 0 (in metres)")
    return float(travel_limit)


def checked_margin(margin, travel_limit: float | None, name: str = "margin") -> float:
    """The margin (m) below the travel limit as a float: finite, >= 0 and below the limit (0
    without a limit); SeatrigError naming what is allowed."""
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not math.isfinite(margin) or margin < 0:
        raise SeatrigError(f"{name} {margin!r} m is not allowed: must be a finite number of metres >= 0")
    if travel_limit is None:
        if margin:
            raise SeatrigError(f"{name} {margin!r} m is not allowed without a travel limit")
        return 0.0
    if margin >= travel_limit:
        raise SeatrigError(f"{name} {margin!r} m is not allowed: must be below the travel limit {travel_limit!r} m "
                           "(the search holds the travel to the limit minus the margin)")
    return float(margin)


def run_settings(parameters: Parameters, excitation: Excitation, travel_limit: float | None,
                 search: SearchSettings, x_start, evaluate: Callable, margin: float = 0.0,
                 tolerance: ToleranceConstraint | None = None) -> dict:
    """Everything that decides the run's answer, as its journal's header records it (a
    resume must match every entry): the seat model too (`seat_models.model_of(evaluate)`),
    so that a journal of the other model is refused."""
    from ..seat_models import model_of
    return {"model": model_of(evaluate).describe(), "travel_limit": travel_limit, "margin": margin,
            "tolerance": None if tolerance is None else tolerance.to_dict(),
            "bounds": search.bounds.to_dict(), "budget": search.budget,
            "seed": search.seed, "penalty": search.penalty, "popsize": search.popsize, "sigma0": search.sigma0,
            "x0": [float(v) for v in x_start], "timestep": float(search.timestep),
            "parameters": parameters.to_dict(), "excitation": excitation.fingerprint,
            "cases": getattr(evaluate, "fingerprint", None), "criterion": search.criterion, "seatrig": __version__,
            "kind": "optimize"}


class CmaesSearch(SearchMethod):
    """The ε-constraint CMA-ES of one travel limit, as an ask/tell search (`protocol`): pycma
    on the unit box, drawing from its own generator; the penalised objective of each
    candidate (with its tolerance Monte Carlo, when there is a constraint) told in ask order.

    `travel_limit` is the limit the search holds (the stated one minus the margin); `nominal`
    the nominal design's evaluation (set before the first `ask`)."""

    def __init__(self, parameters: Parameters, x_start, search: SearchSettings, travel_limit: float | None,
                 point: int | None = None, tolerance: ToleranceConstraint | None = None):
        import cma
        self.parameters, self.search, self.travel_limit = parameters, search, travel_limit
        self.point, self.tolerance = point, tolerance
        self.es = cma.CMAEvolutionStrategy(
            list(x_start), search.sigma0,
            {"bounds": [0.0, 1.0], **pycma_random_options(own_generator(search.seed + 1)),
             "popsize": search.popsize, "maxfevals": search.budget,
             "tolfun": TOLFUN, "tolx": TOLX, "verbose": -9, "verb_log": 0, "verb_disp": 0})
        self.records: list[Evaluation] = []
        self.nominal: Evaluation | None = None
        self.generation = 0
        self._asked = None

    def stop(self) -> str | None:
        """pycma's own rules (their names), else "budget" when the next generation would exceed it."""
        reasons = self.es.stop()
        if reasons:
            return ", ".join(f"{k}" for k in reasons)
        if len(self.records) + self.search.popsize > self.search.budget:
            return "budget"
        return None

    def ask(self) -> list[Candidate]:
        self._asked = self.es.ask()
        bounds = self.search.bounds
        return [Candidate(from_unit(x, bounds), journal_key("candidate", self.point, x), tuple(float(v) for v in x))
                for x in self._asked]

    def measure(self, candidates, evaluations, evaluate) -> list[Evaluation]:
        return self.with_tolerance(evaluations_of(evaluations), "sample", [c.x for c in candidates], evaluate)

    def tell(self, candidates, evaluations: list[Evaluation]) -> None:
        """The evaluations `measure` gave, penalised, told to pycma; kept with where they came from."""
        evaluated = [self.penalised(r) for r in evaluations]
        self.es.tell(self._asked, [r.objective for r in evaluated])
        self.generation += 1
        self.records.extend(r.updated(generation=self.generation, candidate=i, point=self.point, x=list(c.x))
                            for i, (r, c) in enumerate(zip(evaluated, candidates)))

    def progress(self) -> dict:
        search = self.search
        best = best_feasible(self.candidates_seen(), search.criterion_key)
        info = {"generation": self.generation, "evaluations": len(self.records),
                "budget": search.budget, "best_feasible_tfe": best.tfe if best else None,
                "criterion": search.criterion,
                "best_feasible_value": best.value(search.criterion_key) if best else None,
                "point": self.point, "travel_limit": self.travel_limit}
        if self.tolerance is not None:
            info["tolerance_samples"] = _samples_simulated(self.records)
        return info

    def result(self) -> tuple[Evaluation | None, bool]:
        """(the answer's evaluation, whether it is feasible): the best feasible candidate seen,
        else the least-violating one (None when every evaluation failed)."""
        seen, key = self.candidates_seen(), self.search.criterion_key
        answer = best_feasible(seen, key)
        if answer is not None:
            return answer, True
        return least_violating(seen, key), False

    def candidates_seen(self) -> list[Evaluation]:
        """Every evaluated candidate, and the nominal design when it lies in the bounds."""
        nominal = self.nominal
        in_box = in_bounds(nominal.design, self.search.bounds) and nominal.tfe is not None
        return self.records + ([self.penalised(nominal)] if in_box else [])

    def penalised(self, record: Evaluation) -> Evaluation:
        """`record` with the objective of this run's criterion, travel limit and penalty."""
        return penalised(record, self.travel_limit, self.search.penalty, self.search.criterion_key)

    def with_tolerance(self, records: list[Evaluation], kind: str, key_values, evaluate) -> list[Evaluation]:
        """`records` with their `tolerance` block (optimisation.tolerance): each evaluated
        candidate that passes the screen gets its Monte Carlo, all samples of the batch at once
        on the engine (`evaluate(candidates)`), each journaled under (kind, the candidate's key
        values, the sample's index); the screened ones get their estimated quantile travel.
        Unchanged without a constraint."""
        constraint, limit, key = self.tolerance, self.travel_limit, self.search.criterion_key
        if constraint is None:
            return records
        best = best_feasible(self.candidates_seen(), key) if self.nominal is not None else None
        best = math.inf if best is None else best.value(key)
        out = list(records)
        samples, owners, why = [], [], {}
        for i, r in enumerate(out):
            if r.tfe is None or r.value(key) is None or r.travel is None:
                continue  # a failed evaluation: infeasible as it is
            why[i] = screen_reason(r, limit, constraint, best, key)
            if why[i] is not None:
                continue
            try:
                drawn = constraint.draw(self.parameters.with_design(**r.design))
            except SeatrigError as exc:  # a sample the tolerances cannot reach here: no result, not a crash
                out[i] = r.updated(tolerance={"screened": False, "travels": None, "travel_quantile": None,
                                              "p_exceed": None, "travel_limit": limit, "error": str(exc)})
                continue
            for j, p in enumerate(drawn):
                samples.append(Candidate(p.design, journal_key(kind, self.point, [*key_values[i], j]), parameters=p))
                owners.append(i)
        travels: dict[int, list] = {}
        for i, r in zip(owners, evaluations_of(evaluate(samples)) if samples else []):
            travels.setdefault(i, []).append(r.travel if r.tfe is not None else None)
        for i, values in travels.items():
            out[i] = out[i].updated(tolerance=measured(values, constraint, limit))
        excess = largest_excess(self.records + ([self.nominal] if self.nominal else []) + out)
        for i, reason in why.items():
            if reason is not None:
                out[i] = out[i].updated(tolerance=screened(out[i], excess, limit, reason))
        return out


def search_limit(parameters: Parameters, excitation: Excitation, evaluator: BatchEvaluator, x_start,
                 search: SearchSettings, settings: dict, *, travel_limit: float | None, margin: float = 0.0,
                 point: int | None = None, nominal: Evaluation | None = None,
                 progress: Callable[[dict], None] | None = None,
                 stop_rule: Callable[[list[Evaluation]], str | None] | None = None, resimulate: bool = True,
                 tolerance: ToleranceConstraint | None = None, folder: Path | None = None,
                 on_generation: Callable[[list[Evaluation]], None] | None = None,
                 new_outputs: files.NewOutputs | None = None) -> OptimisationResult:
    """One ε-constraint search to its answer on `evaluator` (its engine and journal), every
    evaluation through `loop.run_search`: the nominal design (unless `nominal` is given), the
    CMA-ES generations, the answer's final re-simulation (unless `resimulate` is False).
    `travel_limit` is the stated limit (None: no limit), held to `travel_limit - margin`;
    `on_generation(records)` after each generation (optimize rewrites evaluations.csv);
    `new_outputs`: what a fresh standalone run created, taken back when it has nothing to
    show. Writes no result file: see `optimize`."""
    held = None if travel_limit is None else travel_limit - margin
    method = CmaesSearch(parameters, x_start, search, held, point, tolerance)
    reused_before = evaluator.reused
    if nominal is None:
        design = parameters.design
        values = design_values(design)
        nominal, = evaluate_candidates(
            evaluator, [Candidate(design, journal_key("nominal", point, values), full=True)], folder, 0,
            measure=lambda _, evaluated, evaluate: method.with_tolerance(evaluations_of(evaluated), "nominal-sample",
                                                                         [values], evaluate))
    method.nominal = nominal

    def step(info: dict) -> None:
        if on_generation is not None:
            on_generation(method.records)
        if progress is not None:
            progress(info)

    rule = None if stop_rule is None else (lambda: stop_rule(method.records))
    stop = run_search(method, evaluator, stop_rule=rule, progress=step, folder=folder)
    records = method.records
    answer, feasible = method.result()
    if answer is None:
        failed = records or [nominal]
        first = " ".join(str(failed[0].error or "no reason recorded").split())
        if new_outputs is not None:  # nothing to resume or keep: the run leaves nothing behind
            new_outputs.discard()
        if all(r.diverged for r in failed):
            raise SimulationDiverged(f"every one of the {len(failed)} evaluations diverged (first: {first}); "
                                     "check the parameters and excitation")
        raise SeatrigError(f"every one of the {len(failed)} evaluations failed (first: {first}); "
                           "check the parameters and excitation")
    if resimulate:  # (the answer's Monte Carlo holds for its re-simulation: the same design)
        key = journal_key("final", point, design_values(answer.design))
        final, = evaluations_of(evaluate_candidates(evaluator, [Candidate(answer.design, key, full=True)], folder,
                                                    method.generation))
        if answer.tolerance is not None:
            final = final.updated(tolerance=answer.tolerance)
        final = method.penalised(final)
    else:
        final = answer
    if final.tfe is None:
        raise SeatrigError(f"re-simulating the answer failed: {final.error}")
    travels = [r.travel for r in method.candidates_seen() if r.travel is not None]
    return OptimisationResult(
        design=final.design, tfe=final.tfe, travel=final.travel, travel_limit=travel_limit,
        margin=margin, effective_travel_limit=held, tolerance=tolerance_summary(method, final, travel_limit, margin),
        feasible=bool(feasible and final.feasible), evaluations=len(records), seed=search.seed,
        excitation=excitation.describe(), nominal=nominal_summary(nominal),
        bounds=search.bounds.to_dict(), budget=search.budget, stop=stop, generations=method.generation,
        smallest_travel_seen=min(travels) if travels else None,
        failed_evaluations=sum(1 for r in records if r.tfe is None), settings=settings,
        records=records, cases=final.cases, reused_evaluations=evaluator.reused - reused_before,
        criterion=search.criterion, vdv_ratio=final.vdv_ratio, exposure=final.exposure,
        max_deflection=final.max_deflection, buffer_contact=final.buffer_contact,
        parameters=parameters.with_design(**final.design).to_dict(), model=settings.get("model"))


def tolerance_summary(method: CmaesSearch, final: Evaluation, stated_limit: float | None, margin: float) -> dict | None:
    """result.json's `tolerance`: the constraint, the answer's P(travel > limit) with its
    Wilson 95 % interval and its samples' travels, the nominal design's, and what the Monte
    Carlo cost (samples simulated, candidates measured and screened)."""
    if method.tolerance is None:
        return None
    from ..robustness import exceedance
    mine = final.tolerance or {}
    nominal = method.nominal.tolerance or {}
    records = method.records
    out = {**method.tolerance.to_dict(), "travel_limit": method.travel_limit,
           "p_exceed": mine.get("p_exceed"), "travel_quantile": mine.get("travel_quantile"),
           "screened": mine.get("screened"), "why": mine.get("why"), "travels": mine.get("travels"),
           "failed_samples": mine.get("failed_samples"),
           "nominal": {"p_exceed": nominal.get("p_exceed"), "screened": nominal.get("screened"),
                       "why": nominal.get("why")},
           "samples_simulated": _samples_simulated(records + [method.nominal]),
           "measured_candidates": sum(1 for r in records if (r.tolerance or {}).get("screened") is False),
           "screened_candidates": {why: sum(1 for r in records if (r.tolerance or {}).get("why") == why)
                                   for why in (OVER_THE_LIMIT, NOT_BETTER)}}
    if margin and mine.get("travels"):  # also against the limit as stated
        out["p_exceed_stated_limit"] = {**exceedance(mine["travels"], stated_limit), "travel_limit": stated_limit}
    return out


def _samples_simulated(records: list[Evaluation]) -> int:
    """Monte Carlo samples behind `records` (those with a measured tolerance block)."""
    return sum(len(r.tolerance["travels"]) for r in records if (r.tolerance or {}).get("travels"))


def nominal_summary(nominal: Evaluation) -> dict:
    """The nominal evaluation as results report it: design, TFE, VDV ratio, travel and
    exposure, and the error when it failed (its TFE and travel are then None)."""
    out = {"design": nominal.design, "tfe": nominal.tfe, "vdv_ratio": nominal.vdv_ratio,
           "travel": nominal.travel, "exposure": nominal.exposure}
    if nominal.tolerance is not None:
        out["p_exceed"] = nominal.tolerance.get("p_exceed")
    if nominal.tfe is None:
        out["error"] = nominal.error or "the nominal design could not be evaluated"
    return out
