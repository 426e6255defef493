"""One optimisation: CMA-ES search of the design under one travel limit (docs/model.md §11).

`optimize` minimises TFE(x_d) (or, with `SearchSettings.criterion == "vdv"`, the VDV ratio
seat/floor) over the four design variables x_d = (d_s, d_o, l_o, delta_f) subject to
s_tx(x_d) <= travel_limit and the bounds:

- pycma's ask/tell loop (`cma.CMAEvolutionStrategy`) on the variables scaled to [0, 1] by
  their bounds (see `objective`), bounded by pycma's `bounds` option; start at the given
  design (default: the parameters' own, clipped into the bounds), step sigma0 in those units
  (default SIGMA0, a quarter of every range);
- the objective is the penalised TFE of `objective.penalised`; the answer is the best
  feasible design evaluated (else the least-violating one, with `feasible: false`);
- a whole generation is evaluated (through any `concurrent.futures` executor, see
  `seatrig.executors` and `batch`) before it is told to pycma in ask order, and pycma's
  random state is kept with the run, so a seeded run gives the same answer with any number
  of workers and after any number of interruptions and resumes (`checkpoint`, `journal`);
- stopping: the evaluation budget (at most that many evaluations, in whole generations) and
  pycma's own rules (tolfun TOLFUN on TFE, tolx TOLX in scaled units, stagnation, ...);
- the answer is simulated once more at the end and those numbers are reported, with the
  operator's exposure (`seatrig.exposure.exposure_of`) of the answer and of the nominal
  design (only for those two: the candidates' records stay small).

Files in `out_dir`: result.json and evaluations.csv (`outputs`), checkpoint.json and
checkpoint.prev.json (`checkpoint`), journal.jsonl (`journal`).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
from pathlib import Path
from typing import Callable

import numpy as np

from .. import __version__, files
from ..errors import SeatrigError, SimulationDiverged, finite, shown
from ..evaluation import evaluate_design
from ..excitation import Excitation
from ..parameters import DESIGN_VARIABLES, Parameters
from .batch import BatchEvaluator
from .checkpoint import CHECKPOINT_NAME, random_state, read_checkpoint, replay, write_checkpoint
from .interrupts import OptimisationInterrupted, interrupts_deferred
from .journal import JOURNAL_NAME, Journal, journal_key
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
             x0: dict | None = None, evaluate: Callable = evaluate_design, nominal: dict | None = None,
             point: int | None = None, stop_rule: Callable[[list[dict]], str | None] | None = None,
             resimulate: bool = True, margin: float = 0.0, tolerance: ToleranceConstraint | None = None,
             **search_options) -> OptimisationResult:
    """Minimise TFE (or the VDV ratio: `criterion="vdv"`) over the design variables subject
    to travel <= `travel_limit` - `margin` (m: the effective limit; `margin` 0 by default).

    `search`: the `SearchSettings` (bounds, budget, seed, penalty, popsize, sigma0, timestep,
    criterion),
    or give those as keywords instead (`bounds=..., budget=...`). `travel_limit=None` searches
    without a limit (used to find the soft end of a Pareto range). `executor`: any
    `concurrent.futures.Executor` (see `seatrig.executors`); None evaluates in this process.
    `out_dir`: where checkpoint, journal, evaluations.csv and result.json go (None: nothing
    is written, and nothing can be resumed). `resume`: continue from `out_dir`'s checkpoint
    (same settings required); the answer equals an uninterrupted run. `progress(info)`:
    called after each generation with generation, evaluations, budget, best_feasible_tfe.
    `x0`: start design (SI; default the parameters' design clipped into the bounds).
    `evaluate`: the function that evaluates a design (signature of `evaluate_design`;
    injectable for tests). `nominal`: the nominal design's evaluation, if already known.
    `point`: the Pareto point this run is (in journal keys and records). `stop_rule(records)`:
    asked before each generation with the run's records so far; a reason (str) stops the run
    (a Pareto study's HV rule; it must be a deterministic function of the records, and its
    `settings` attribute, if any, is part of the run's settings). `resimulate=False` skips
    the answer's final full re-simulation (a Pareto study re-simulates the designs it names
    itself): the answer's numbers are then those of its evaluation, without exposure.
    `tolerance`: a `ToleranceConstraint`; a design is then feasible only if its nominal
    travel meets the effective limit and its seeded Monte Carlo over the tolerances gives
    P(travel > effective limit) <= its max_exceedance (see `optimisation.tolerance`; the
    samples run on `executor` and are journaled; `budget` counts the candidates, not them).

    With `out_dir`, every finished evaluation is journaled as it completes (`Journal`,
    out_dir/journal.jsonl) and a resume takes those results instead of simulating the same
    samples again (`reused_evaluations` counts them); a damaged newest checkpoint falls back
    to checkpoint.prev.json. Ctrl-C raises `OptimisationInterrupted` (a KeyboardInterrupt)
    once the evaluations in flight have finished and been journaled.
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
    start = dict(parameters.design if x0 is None else x0)
    unknown = sorted(set(start) - set(DESIGN_VARIABLES))
    if unknown:
        raise SeatrigError(f"unknown design variable {unknown[0]!r} in x0: allowed are {', '.join(DESIGN_VARIABLES)}")
    x_start = np.clip(to_unit({**parameters.design, **start}, search.bounds), 0.0, 1.0)
    if resume and out_dir is None:
        raise SeatrigError("--resume needs the output folder of the interrupted run (--out DIR)")
    if resume and not Path(out_dir).is_dir():  # (checked before anything is made)
        raise SeatrigError(f"--resume: no checkpoint in {out_dir}: the folder does not exist (start without --resume)")
    new_outputs = files.NewOutputs(out_dir) if out_dir is not None and not resume else None
    folder = files.ensure_writable_folder(out_dir) if out_dir is not None else None

    settings = run_settings(parameters, excitation, travel_limit, search, x_start, evaluate, margin, tolerance)
    if stop_rule is not None and getattr(stop_rule, "settings", None) is not None:
        settings["stopping"] = stop_rule.settings
    journal = Journal(folder / JOURNAL_NAME, settings) if folder is not None else None
    held = None if travel_limit is None else travel_limit - margin
    run = _CmaesRun(parameters, excitation, held, search, settings, folder, point, progress,
                    BatchEvaluator.on(executor, evaluate, parameters, excitation, search.timestep, journal,
                                      broken_hint="; the run can be continued with --resume"), stop_rule, resimulate,
                    stated_limit=travel_limit, margin=margin, tolerance=tolerance,
                    new_outputs=new_outputs if point is None else None)
    run.start(x_start, resume, nominal)
    try:
        run.run_generations()
    except KeyboardInterrupt:
        raise OptimisationInterrupted(folder, run.state["generation"]) from None
    return run.finish()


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
    """Everything that decides the run's answer, as its checkpoint and journal record it (a
    resume must match every entry)."""
    return {"travel_limit": travel_limit, "margin": margin,
            "tolerance": None if tolerance is None else tolerance.to_dict(),
            "bounds": search.bounds.to_dict(), "budget": search.budget,
            "seed": search.seed, "penalty": search.penalty, "popsize": search.popsize, "sigma0": search.sigma0,
            "x0": [float(v) for v in x_start], "timestep": float(search.timestep),
            "parameters": parameters.to_dict(), "excitation": excitation.fingerprint,
            "cases": getattr(evaluate, "fingerprint", None), "criterion": search.criterion, "seatrig": __version__,
            "kind": "optimize"}


def _new_strategy(x_start, search: SearchSettings, state: dict):
    """A fresh pycma instance on the unit box, drawing from the run's own random state."""
    import cma
    with random_state(state):
        return cma.CMAEvolutionStrategy(
            list(x_start), search.sigma0,
            {"bounds": [0.0, 1.0], "seed": search.seed + 1, "popsize": search.popsize, "maxfevals": search.budget,
             "tolfun": TOLFUN, "tolx": TOLX, "verbose": -9, "verb_log": 0, "verb_disp": 0})


@dataclasses.dataclass
class _CmaesRun:
    """One optimisation in progress: `state` holds pycma (`es`), its random state, the
    evaluated records, the generation count and the nominal evaluation. `travel_limit` is
    the limit the search holds (`stated_limit` - `margin`)."""

    parameters: Parameters
    excitation: Excitation
    travel_limit: float | None
    search: SearchSettings
    settings: dict
    folder: Path | None
    point: int | None
    progress: Callable[[dict], None] | None
    evaluator: BatchEvaluator
    stop_rule: Callable[[list[dict]], str | None] | None = None
    resimulate: bool = True
    stated_limit: float | None = None
    margin: float = 0.0
    tolerance: ToleranceConstraint | None = None
    #: what a fresh standalone run creates in its folder, taken back when it has nothing to show
    new_outputs: files.NewOutputs | None = None
    state: dict = dataclasses.field(default_factory=dict)

    @property
    def journal(self) -> Journal | None:
        return self.evaluator.journal

    def start(self, x_start, resume: bool, nominal: dict | None) -> None:
        """A new pycma, brought to the checkpoint's generation on a resume; the nominal
        evaluated (unless given) and the first checkpoint written on a fresh start."""
        state = self.state
        state.update(np_random=np.random.RandomState(0).get_state(), records=[], generation=0)
        state["es"] = _new_strategy(x_start, self.search, state)
        saved = None
        if resume:
            journal_exists = (self.folder / JOURNAL_NAME).is_file()
            saved = read_checkpoint(self.folder, self.settings, journal_exists)
            self.journal.load()
            if saved is not None:
                replay(state["es"], state, saved["records"], self.folder / CHECKPOINT_NAME)
                state.update(saved)
        elif self.journal is not None:
            self.journal.start()
        if saved is None:
            if nominal is None:
                design = self.parameters.design
                try:
                    nominal = self.evaluator([design], [journal_key("nominal", self.point, design_values(design))],
                                             full=True)[0]
                    nominal = self.with_tolerance([nominal], "nominal-sample", [design_values(design)])[0]
                except KeyboardInterrupt:
                    raise OptimisationInterrupted(self.folder, 0) from None
            state["nominal"] = nominal
            if self.folder is not None:
                write_checkpoint(self.folder, self.settings, state)

    def candidates_seen(self) -> list[dict]:
        """Every evaluated candidate, and the nominal design when it lies in the bounds."""
        nominal = self.state["nominal"]
        in_box = in_bounds(nominal["design"], self.search.bounds) and nominal.get("tfe") is not None
        return self.state["records"] + ([self.penalised(nominal)] if in_box else [])

    def penalised(self, record: dict) -> dict:
        """`record` with the objective of this run's criterion, travel limit and penalty."""
        return penalised(record, self.travel_limit, self.search.penalty, self.search.criterion_key)

    def run_generations(self) -> None:
        """Generations until pycma stops or the next one would exceed the budget; each one is
        checkpointed (and evaluations.csv rewritten) before the next is asked for."""
        state, search = self.state, self.search
        es, records = state["es"], state["records"]
        while not es.stop() and len(records) + search.popsize <= search.budget:
            reason = self.stop_rule(records) if self.stop_rule is not None else None
            if reason:
                state["stop_reason"] = reason
                break
            with random_state(state):
                X = es.ask()
            designs = [from_unit(x, search.bounds) for x in X]
            keys = [journal_key("candidate", self.point, x) for x in X]
            evaluated = [self.penalised(r) for r in self.with_tolerance(self.evaluator(designs, keys), "sample", X)]
            with random_state(state):
                es.tell(X, [r["objective"] for r in evaluated])
            state["generation"] += 1
            for i, (r, x) in enumerate(zip(evaluated, X)):
                r.update(generation=state["generation"], candidate=i, point=self.point, x=[float(v) for v in x])
            records.extend(evaluated)
            if self.folder is not None:
                write_checkpoint(self.folder, self.settings, state)
                write_evaluations(self.folder / "evaluations.csv", records)
            if self.progress is not None:
                best = best_feasible(self.candidates_seen(), search.criterion_key)
                info = {"generation": state["generation"], "evaluations": len(records),
                        "budget": search.budget, "best_feasible_tfe": best["tfe"] if best else None,
                        "criterion": search.criterion,
                        "best_feasible_value": best[search.criterion_key] if best else None,
                        "point": self.point, "travel_limit": self.travel_limit}
                if self.tolerance is not None:
                    info["tolerance_samples"] = _samples_simulated(records)
                self.progress(info)

    def with_tolerance(self, records: list[dict], kind: str, key_values) -> list[dict]:
        """`records` with their `tolerance` block (optimisation.tolerance): each evaluated
        candidate that passes the screen gets its Monte Carlo, all samples of the batch at once
        on the engine, each journaled under (kind, the candidate's key values, the sample's
        index); the screened ones get their estimated quantile travel. Unchanged without a
        constraint."""
        constraint, limit, key = self.tolerance, self.travel_limit, self.search.criterion_key
        if constraint is None:
            return records
        best = best_feasible(self.candidates_seen(), key) if "nominal" in self.state else None
        best = math.inf if best is None else best[key]
        out = [dict(r) for r in records]
        designs, keys, sets, owners, why = [], [], [], [], {}
        for i, r in enumerate(out):
            if r.get("tfe") is None or r.get(key) is None or r.get("travel") is None:
                continue  # a failed evaluation: infeasible as it is
            why[i] = screen_reason(r, limit, constraint, best, key)
            if why[i] is not None:
                continue
            try:
                drawn = constraint.draw(self.parameters.with_design(**r["design"]))
            except SeatrigError as exc:  # a sample the tolerances cannot reach here: no result, not a crash
                r["tolerance"] = {"screened": False, "travels": None, "travel_quantile": None, "p_exceed": None,
                                  "travel_limit": limit, "error": str(exc)}
                continue
            for j, p in enumerate(drawn):
                designs.append(p.design)
                sets.append(p)
                keys.append(journal_key(kind, self.point, [*key_values[i], j]))
                owners.append(i)
        travels: dict[int, list] = {}
        for i, r in zip(owners, self.evaluator(designs, keys, parameters=sets) if designs else []):
            travels.setdefault(i, []).append(r["travel"] if r.get("tfe") is not None else None)
        for i, values in travels.items():
            out[i]["tolerance"] = measured(values, constraint, limit)
        nominal = self.state.get("nominal")
        excess = largest_excess(self.state["records"] + ([nominal] if nominal else []) + out)
        for i, reason in why.items():
            if reason is not None:
                out[i]["tolerance"] = screened(out[i], excess, limit, reason)
        return out

    def finish(self) -> OptimisationResult:
        """The answer re-simulated, as an OptimisationResult (and its files)."""
        state, search, records = self.state, self.search, self.state["records"]
        nominal = state["nominal"]
        stop = state.get("stop_reason") or ", ".join(f"{k}" for k in state["es"].stop()) or "budget"
        seen = self.candidates_seen()
        answer = best_feasible(seen, search.criterion_key)
        feasible = answer is not None
        if answer is None:
            answer = least_violating(seen, search.criterion_key)
        if answer is None:
            failed = records or [nominal]
            first = " ".join(str(failed[0].get("error") or "no reason recorded").split())
            if self.new_outputs is not None:  # nothing to resume or keep: the run leaves nothing behind
                self.new_outputs.discard()
            if all(r.get("diverged") for r in failed):
                raise SimulationDiverged(f"every one of the {len(failed)} evaluations diverged (first: {first}); "
                                         "check the parameters and excitation")
            raise SeatrigError(f"every one of the {len(failed)} evaluations failed (first: {first}); "
                               "check the parameters and excitation")
        key = journal_key("final", self.point, design_values(answer["design"]))
        try:
            if self.resimulate:  # (the answer's Monte Carlo holds for its re-simulation: the same design)
                final = self.evaluator([answer["design"]], [key], full=True)[0]
                if "tolerance" in answer:
                    final = {**final, "tolerance": answer["tolerance"]}
                final = self.penalised(final)
            else:
                final = answer
        except KeyboardInterrupt:
            raise OptimisationInterrupted(self.folder, state["generation"]) from None
        if final.get("tfe") is None:
            raise SeatrigError(f"re-simulating the answer failed: {final['error']}")
        travels = [r["travel"] for r in seen if r.get("travel") is not None]
        result = OptimisationResult(
            design=final["design"], tfe=final["tfe"], travel=final["travel"], travel_limit=self.stated_limit,
            margin=self.margin, effective_travel_limit=self.travel_limit, tolerance=self.tolerance_summary(final),
            feasible=bool(feasible and final["feasible"]), evaluations=len(records), seed=search.seed,
            excitation=self.excitation.describe(), nominal=nominal_summary(nominal),
            bounds=search.bounds.to_dict(), budget=search.budget, stop=stop, generations=state["generation"],
            smallest_travel_seen=min(travels) if travels else None,
            failed_evaluations=sum(1 for r in records if r.get("tfe") is None), settings=self.settings,
            records=records, cases=final.get("cases"), reused_evaluations=self.evaluator.reused,
            criterion=search.criterion, vdv_ratio=final.get("vdv_ratio"), exposure=final.get("exposure"),
            max_deflection=final.get("max_deflection"), buffer_contact=final.get("buffer_contact"),
            parameters=self.parameters.with_design(**final["design"]).to_dict())
        if self.folder is not None:
            try:
                with interrupts_deferred():
                    write_optimisation_files(self.folder, records, result.to_dict())
            except KeyboardInterrupt:
                raise OptimisationInterrupted(self.folder, state["generation"]) from None
        return result


    def tolerance_summary(self, final: dict) -> dict | None:
        """result.json's `tolerance`: the constraint, the answer's P(travel > limit) with its
        Wilson 95 % interval and its samples' travels, the nominal design's, and what the
        Monte Carlo cost (samples simulated, candidates measured and screened)."""
        if self.tolerance is None:
            return None
        from ..robustness import exceedance
        mine = final.get("tolerance") or {}
        nominal = self.state["nominal"].get("tolerance") or {}
        records = self.state["records"]
        out = {**self.tolerance.to_dict(), "travel_limit": self.travel_limit,
               "p_exceed": mine.get("p_exceed"), "travel_quantile": mine.get("travel_quantile"),
               "screened": mine.get("screened"), "why": mine.get("why"), "travels": mine.get("travels"),
               "failed_samples": mine.get("failed_samples"),
               "nominal": {"p_exceed": nominal.get("p_exceed"), "screened": nominal.get("screened"),
                           "why": nominal.get("why")},
               "samples_simulated": _samples_simulated(records + [self.state["nominal"]]),
               "measured_candidates": sum(1 for r in records if (r.get("tolerance") or {}).get("screened") is False),
               "screened_candidates": {why: sum(1 for r in records if (r.get("tolerance") or {}).get("why") == why)
                                       for why in (OVER_THE_LIMIT, NOT_BETTER)}}
        if self.margin and mine.get("travels"):  # also against the limit as stated
            out["p_exceed_stated_limit"] = {**exceedance(mine["travels"], self.stated_limit),
                                            "travel_limit": self.stated_limit}
        return out


def _samples_simulated(records: list[dict]) -> int:
    """Monte Carlo samples behind `records` (those with a measured tolerance block)."""
    return sum(len(r["tolerance"]["travels"]) for r in records if (r.get("tolerance") or {}).get("travels"))


def nominal_summary(nominal: dict) -> dict:
    """The nominal evaluation as results report it: design, TFE, VDV ratio, travel and
    exposure, and the error when it failed (its TFE and travel are then None)."""
    out = {"design": nominal["design"], "tfe": nominal.get("tfe"), "vdv_ratio": nominal.get("vdv_ratio"),
           "travel": nominal.get("travel"), "exposure": nominal.get("exposure")}
    if nominal.get("tolerance") is not None:
        out["p_exceed"] = nominal["tolerance"].get("p_exceed")
    if nominal.get("tfe") is None:
        out["error"] = nominal.get("error") or "the nominal design could not be evaluated"
    return out
