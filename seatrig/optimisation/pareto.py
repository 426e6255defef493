"""The Pareto study (docs/model.md §11): the front of TFE (or, with `criterion="vdv"`, of the VDV
ratio) against travel, measured by its hypervolume, and its best design at each travel limit.

`pareto_study` evaluates the nominal design and the bounds' 16 corners, then runs one of
`METHODS`: "surrogate" (`DEFAULT_METHOD`), a Sobol start and rounds where an RBF surrogate
predicts the most HV (`surrogate`); "epsilon", `cmaes.optimize` for `points` travel limits
spread over the useful range (from the stiffest corner to the unconstrained optimum's travel,
or a range the user gives), from the loosest limit down, each warm-started with a smaller step
at the archive's best design within its limit; or "comocma", one COMO-CMA-ES search
(`comocma_front`).
Every evaluation goes into one non-dominated archive (`front.FrontArchive`); the gap
filling (`gap_filling`) comes last; each search stops by the HV rule (`stopping`) or its budget. The named point of
each limit is the archive's best design within it, simulated again in full.

Every evaluation runs through the one loop (`loop.run_search`) on one engine and journal.
Files in `out_dir`: journal.jsonl (every evaluation of the study: the nominal, corner, ε
point, COMO-CMA-ES, gap-filling and final ones), its only storage, which a resume replays;
and at the end, derived from it, pareto.json, pareto_study.json, pareto.csv, front.csv,
evaluations.csv and one folder per named point under points/ (`outputs`).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import itertools
import math
from pathlib import Path
from typing import Callable

import numpy as np

from .. import __version__, files
from ..errors import SeatrigError, SimulationDiverged
from ..evaluation import evaluate_design
from ..excitation import Excitation
from ..parameters import DesignBounds, Parameters
from .batch import BatchEvaluator
from .interrupts import OptimisationInterrupted
from .cmaes import nominal_summary, run_settings, search_limit, start_point
from .journal import JOURNAL_NAME, Journal, run_folder
from .loop import evaluate_candidates
from .protocol import designs_as_candidates
from .records import Evaluation, evaluations_of
from .front import FrontArchive, simulated, reference_point
from .front_measures import front_measures
from .gap_filling import DEFAULT_FILL_BUDGET, fill_gaps
from .polish import DEFAULT_POLISH_PER_LIMIT, polish_limits
from .objective import design_values, in_bounds, to_unit
from .outputs import write_study_files
from .results import (ComoSummary, EpsilonSummary, NamedPoint, OptimisationResult, ParetoResult, PointSearch,
                      SurrogateSummary)
from .settings import DEFAULT_POINTS, SIGMA0, WARM_SIGMA0, SearchSettings
from .stopping import HypervolumeStopping

#: The study's search methods (`--method`): the ε-constraint CMA-ES (one search per travel
#: limit, warm-started along the front), COMO-CMA-ES (one multi-objective search) and the
#: surrogate-assisted search (`surrogate`: Sobol start, RBF surrogate, HV-driven batches).
METHODS = ("epsilon", "comocma", "surrogate")
#: The default: the method that won on both floors of benchmarks/front_quality.py (3 seeds;
#: docs/optimisation.md, "The surrogate method, by measurement").
DEFAULT_METHOD = "surrogate"
#: The default `budget` of each method: evaluations per travel limit (epsilon), in all (comocma,
#: surrogate; the surrogate's leaves the study, with its 17 nominal and corner designs, the
#: polish's 80 and the gap filling's 96 at most, under 800 evaluations: 793).
METHOD_BUDGETS = {"epsilon": 80, "comocma": 800, "surrogate": 600}

#: The stiffest useful limit of an automatic Pareto range: this much above the smallest
#: travel of the bounds' corner designs (at that travel only the corner itself is feasible).
RANGE_LOW_MARGIN = 1.05


def corner_designs(bounds: DesignBounds) -> list[dict]:
    """The 2^n corners of the design box (16 for the horizontal seat's 4 variables)."""
    return [{k: (bounds.lower[k], bounds.upper[k])[c] for k, c in zip(bounds.variables, corner)}
            for corner in itertools.product((0, 1), repeat=len(bounds.variables))]


def non_dominated(points: list[NamedPoint], key: str = "tfe") -> tuple[list[NamedPoint], list[NamedPoint]]:
    """Split named points into (non-dominated feasible ones sorted by travel, removed).

    Lower criterion `key` (TFE, or "vdv_ratio") and lower travel are both better; a point is
    dominated when another is no worse in both and better in one. Infeasible points are
    removed too. Each removed point has its `removed_because`.
    """
    label = "TFE" if key == "tfe" else "VDV ratio"
    keep, removed = [], []
    for p in points:
        if not p.feasible:
            removed.append(dataclasses.replace(p, removed_because="no design met its travel limit"))
            continue
        better = [q for q in points if q is not p and q.feasible and q.value(key) <= p.value(key)
                  and q.travel <= p.travel and (q.value(key) < p.value(key) or q.travel < p.travel)]
        if better:
            q = min(better, key=lambda q: q.value(key))
            removed.append(dataclasses.replace(p, removed_because=f"dominated by the point at travel "
                                                                  f"{q.travel * 1e3:.3f} mm, {label} {q.value(key):.4f}"))
        else:
            keep.append(p)
    keep.sort(key=lambda p: (p.travel, p.value(key)))
    unique = []
    for p in keep:  # identical answers of two limits: keep one
        if unique and unique[-1].travel == p.travel and unique[-1].value(key) == p.value(key):
            removed.append(dataclasses.replace(p, removed_because="same design as the neighbouring point"))
        else:
            unique.append(p)
    return unique, removed


def pareto_study(parameters: Parameters, excitation: Excitation, points: int = DEFAULT_POINTS,
                 travel_range: tuple[float, float] | None = None, search: SearchSettings | None = None, *,
                 executor: concurrent.futures.Executor | None = None, out_dir=None, resume: bool = False,
                 progress: Callable[[dict], None] | None = None, evaluate: Callable = evaluate_design,
                 method: str = DEFAULT_METHOD, stopping: HypervolumeStopping | None = None,
                 fill: int = DEFAULT_FILL_BUDGET, polish: int = DEFAULT_POLISH_PER_LIMIT, reference_front=None,
                 **search_options) -> ParetoResult:
    """The Pareto front of TFE against travel, and its best design at `points` travel limits.

    `search`: the `SearchSettings` of every search (its sigma0 is not used: see below), or
    give them as keywords (`bounds=..., budget=..., seed=...`; without `budget`, the
    method's default, METHOD_BUDGETS). The limits are `points` values evenly spread over
    `travel_range` (lo, hi in m). Without a range: lo is RANGE_LOW_MARGIN times the smallest
    travel among the bounds' 16 corner designs (the stiffest useful design), hi is the travel
    of the unconstrained optimum (method "epsilon": its first search, without a limit) or of
    the lowest-criterion design found ("comocma", "surrogate"). `method` (default
    `DEFAULT_METHOD`, "surrogate") "epsilon": one CMA-ES per limit,
    from the loosest down, each starting with step WARM_SIGMA0 at the archive's best design
    within its limit (the first at the best corner or nominal design, step SIGMA0), `budget`
    evaluations each at most; "comocma": one COMO-CMA-ES search of `budget` evaluations at
    most; "surrogate": the surrogate-assisted search (`surrogate`), `budget` evaluations at
    most. Then `polish` evaluations per limit polish each limit's best design on the
    simulations (`polish`: a trust region per limit whose draws the surrogate screens; 0: off),
    and `fill` evaluations at most fill the front's largest gaps (`gap_filling`).
    `stopping`: the HV rule every search obeys (default `HypervolumeStopping()`). Each
    limit's point is the archive's best design within it; points that repeat a neighbour's
    design are removed (and listed in `dominated`). `executor`, `out_dir`, `resume`,
    `progress` (info also has point and points; point is None for a search of the whole front,
    COMO-CMA-ES or the surrogate's, and "fill" for the gap filling, each of which names itself
    in info's "search"), `evaluate`: as for `optimize`. `reference_front`: (travel m, criterion)
    pairs of a best-known front, or None; it decides nothing, and only adds its measures to
    `front_measures` (`front_measures.front_measures`: HV fraction, staircase gap).
    """
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise SeatrigError(f"points {points!r} is not allowed: a Pareto study needs at least 2 points")
    if travel_range is not None:
        lo, hi = (float(v) for v in travel_range)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise SeatrigError(f"travel range {travel_range[0]!r} {travel_range[1]!r} m is not allowed: "
                               "need finite 0 < LO < HI (in metres)")
        travel_range = (lo, hi)
    if method not in METHODS:
        raise SeatrigError(f"method {method!r} is not allowed: use one of {', '.join(METHODS)}")
    if isinstance(fill, bool) or not isinstance(fill, int) or fill < 0:
        raise SeatrigError(f"gap filling budget {fill!r} is not allowed: a whole number of evaluations >= 0 (0: off)")
    if isinstance(polish, bool) or not isinstance(polish, int) or polish < 0:
        raise SeatrigError(f"polish budget {polish!r} is not allowed: a whole number of evaluations per travel limit "
                           ">= 0 (0: off)")
    stopping = stopping if stopping is not None else HypervolumeStopping()
    if search is None and "budget" not in search_options:
        search_options = {**search_options, "budget": METHOD_BUDGETS[method]}
    search = SearchSettings.from_options(search, search_options)
    folder, new_outputs = run_folder(out_dir, resume, "study")
    settings = study_settings(parameters, excitation, points, travel_range, search, evaluate, method, stopping, fill,
                              polish)
    journal = Journal.opened(folder / JOURNAL_NAME, settings, resume) if folder is not None else None
    study = _Study(parameters, excitation, points, travel_range, search, settings, folder, progress, evaluate,
                   BatchEvaluator.on(executor, evaluate, parameters, excitation, search.timestep, journal,
                                     broken_hint="; the study can be continued with --resume"), method, stopping, fill,
                   polish=polish, new_outputs=new_outputs,
                   reference_front=None if reference_front is None
                   else [(float(a), float(b)) for a, b in reference_front])
    try:
        return study.run()
    except OptimisationInterrupted:
        # the study's folder is what --resume takes, whichever of its searches was cut off
        raise OptimisationInterrupted(folder, None) from None


def study_settings(parameters: Parameters, excitation: Excitation, points: int, travel_range, search: SearchSettings,
                   evaluate: Callable, method: str = DEFAULT_METHOD, stopping: HypervolumeStopping | None = None,
                   fill: int = DEFAULT_FILL_BUDGET, polish: int = DEFAULT_POLISH_PER_LIMIT) -> dict:
    """Everything that decides the study's answer, as its journal's header records it (a
    resume must match every entry): the seat model too, so that a resume refuses a journal
    of the other model."""
    from ..seat_models import model_of
    stopping = stopping if stopping is not None else HypervolumeStopping()
    # (no polish: no key, as before the polish existed, so that such a study resumes with --polish 0)
    polished = {"polish": polish} if polish else {}
    return {"model": model_of(evaluate).describe(), "method": method, "stopping": stopping.to_dict(), "fill": fill,
            **polished, "points": points,
            "travel_range": list(travel_range) if travel_range else None, "bounds": search.bounds.to_dict(),
            "budget": search.budget, "seed": search.seed,
            "penalty": search.penalty, "timestep": float(search.timestep), "parameters": parameters.to_dict(),
            "excitation": excitation.fingerprint, "cases": getattr(evaluate, "fingerprint", None),
            "criterion": search.criterion, "seatrig": __version__, "kind": "pareto"}


@dataclasses.dataclass
class _Study:
    """A Pareto study with its arguments checked: the nominal and corner designs, the method's
    search (one optimisation per limit, or COMO-CMA-ES), the gap filling, the named points;
    every evaluation on one `evaluator` (the study's engine and journal), through the loop."""

    parameters: Parameters
    excitation: Excitation
    points: int
    travel_range: tuple[float, float] | None
    search: SearchSettings
    settings: dict
    folder: Path | None
    progress: Callable[[dict], None] | None
    evaluate: Callable
    evaluator: BatchEvaluator
    method: str = DEFAULT_METHOD
    stopping: HypervolumeStopping = HypervolumeStopping()
    fill: int = DEFAULT_FILL_BUDGET
    polish: int = DEFAULT_POLISH_PER_LIMIT  # evaluations per travel limit
    new_outputs: files.NewOutputs | None = None  # what a fresh study creates, taken back when it is refused
    nominal: Evaluation | None = None  # its evaluation, once made
    reference_front: list | None = None  # a best-known front's (travel, criterion) pairs: measures only

    def point_progress(self, i: int | None) -> Callable[[dict], None] | None:
        """`progress` with the point's number and the study's point count added."""
        if self.progress is None:
            return None
        return lambda info: self.progress({**info, "point": i, "points": self.points})

    def optimise_point(self, i: int, limit: float | None, x0: dict, sigma0: float, nominal: Evaluation,
                       archive: FrontArchive) -> OptimisationResult:
        """The ε-constraint search of point `i` (`cmaes.search_limit`) on the study's evaluator,
        under the study's HV rule; its answer is not re-simulated (the named points are)."""
        search = self.search.with_sigma0(sigma0)
        x_start = start_point(self.parameters, x0, search)
        rule = self.point_stop_rule(archive)
        settings = run_settings(self.parameters, self.excitation, limit, search, x_start, self.evaluate)
        if rule is not None:
            settings["stopping"] = rule.settings
        return search_limit(self.parameters, self.excitation, self.evaluator, x_start, search, settings,
                            travel_limit=limit, point=i, nominal=nominal, progress=self.point_progress(i),
                            stop_rule=rule, resimulate=False, folder=self.folder)

    @property
    def nominal_value(self) -> float | None:
        """The nominal design's criterion value (None when it failed)."""
        return self.nominal.value(self.search.criterion_key) if self.nominal else None

    def nominal_and_corners(self) -> tuple[Evaluation, list[Evaluation]]:
        """The nominal design's evaluation (in full: its exposure is written out) and the 16
        corners' (cheaply)."""
        design = self.parameters.design
        nominal, = evaluations_of(evaluate_candidates(self.evaluator, designs_as_candidates(
            "nominal", None, [design], design_values, full=True), self.folder, 0))
        corners = evaluations_of(evaluate_candidates(self.evaluator, designs_as_candidates(
            "corner", None, corner_designs(self.search.bounds), design_values), self.folder, 0))
        return nominal, corners

    def refused(self, error: Exception) -> Exception:
        """`error`, after taking back what this fresh study created: a refused study leaves no
        new folder or file (a resumed one keeps its folder as it was)."""
        if self.new_outputs is not None:
            self.new_outputs.discard()
        return error

    def check_corners(self, corners: list[Evaluation]) -> None:
        """Refuse a study none of whose corner designs simulates (exit 3 when they diverged),
        or whose travel range lies below every corner's travel (no design could meet it)."""
        travels = [c.travel for c in corners if c.travel is not None]
        if not travels:
            first = " ".join(str(corners[0].error or "no reason recorded").split())
            if all(c.diverged for c in corners):
                raise self.refused(SimulationDiverged(f"every corner design of the bounds diverged (first: {first}); "
                                                      "check the bounds and parameters"))
            raise self.refused(SeatrigError(f"every corner design of the bounds failed to simulate (first: {first}); "
                                            "check the bounds and parameters"))
        if self.travel_range is not None and self.travel_range[1] < min(travels):
            lo, hi = self.travel_range
            raise self.refused(SeatrigError(
                f"travel range {lo * 1e3:.4g} to {hi * 1e3:.4g} mm is below every design's travel: the stiffest "
                f"corner design of the bounds travels {min(travels) * 1e3:.4g} mm on this excitation; give a range "
                "reaching above it (or leave --travel-range out)"))

    def run(self) -> ParetoResult:
        key = self.search.criterion_key
        nominal, corners = self.nominal_and_corners()
        self.nominal = nominal
        self.check_corners(corners)
        archive = FrontArchive(key)
        # (a nominal design outside the bounds counts as an evaluation but is no design of the front)
        archive.add(nominal if in_bounds(nominal.design, self.search.bounds) else nominal.updated(**{key: None}))
        archive.extend(corners)
        if self.method == "epsilon":
            search = self.epsilon_constraint(archive, nominal, corners)
        elif self.method == "comocma":
            search = self.comocma(archive, nominal, corners)
        else:
            search = self.surrogate(archive, nominal, corners)
        lo, hi, limits = search.lo, search.hi, search.limits
        if self.polish > 0:
            polished = polish_limits(self.evaluator, archive, self.search, limits, self.polish * len(limits),
                                     [nominal] + corners + search.records, self.point_progress("polish"),
                                     folder=self.folder)
            search.records = search.records + polished.records
            search.summary = dataclasses.replace(search.summary, polish=polished.summary)
        if self.fill > 0:
            filled = fill_gaps(self.evaluator, archive, self.search, self.fill, self.stopping,
                               lambda: self.reference(archive.sequence, hi), self.point_progress("fill"),
                               folder=self.folder)
            search.records = search.records + filled.records
            search.summary = dataclasses.replace(search.summary, gap_filling=filled.summary)
        reference = self.reference(archive.sequence, hi)
        named = self.named_points(archive, limits, nominal, search.per_point)
        kept, removed = non_dominated(named, key)
        hv = None
        from ..seat_models import model_of
        label = model_of(self.evaluate).criterion if key == "tfe" else "VDV ratio"
        if reference is not None:
            hv = {"value": archive.hypervolume(reference), "reference_point": {"travel": reference[0],
                                                                                 key: reference[1]},
                  "reference_source": ("travel: the upper end of the travel range; "
                                       f"{label}: the nominal design's"),
                  "units": f"m x {label}",
                  "attainment": [[n, v] for n, v in archive.attainment(reference)]}
        measures = None if reference is None else \
            front_measures([(r.travel, r.value(key)) for r in archive.front], reference, self.reference_front,
                           travel_range=(lo, hi))
        front = [{"travel": r.travel, "tfe": r.tfe, "vdv_ratio": r.vdv_ratio, "design": r.design}
                 for r in archive.front]
        out = ParetoResult(points=kept, dominated=removed, travel_range=(lo, hi), nominal=nominal_summary(nominal),
                           limits=limits, range_source=search.range_source, excitation=self.excitation.describe(),
                           settings=self.settings, corners=corners, reused_evaluations=self.evaluator.reused,
                           method=self.method, hypervolume=hv, front=front, evaluations=len(archive),
                           search=search.summary, front_measures=measures)
        if self.folder is not None:  # evaluations.csv: every evaluation, in the order of the attainment curve
            records = [nominal.updated(kind="nominal")] + [c.updated(kind="corner") for c in corners] + \
                [r.updated(kind=r.kind or "candidate") for r in search.records]
            study = out.to_dict()
            write_study_files(self.folder, records, study["points"], study, search.point_results)
        return out

    def reference(self, sequence, travel_hi: float | None = None) -> tuple[float, float] | None:
        """The HV reference point (`front.reference_point`): the upper end of the travel range
        (given, else the travel of the lowest-criterion evaluation so far) and the nominal
        design's criterion; None when the nominal design failed."""
        nominal_value = self.nominal_value
        if nominal_value is None:
            return None
        if travel_hi is None:
            travel_hi = self.travel_range[1] if self.travel_range is not None else \
                min((p for p in sequence if p is not None), key=lambda p: p[1])[0]
        return reference_point(travel_hi, nominal_value)

    def point_stop_rule(self, archive: FrontArchive):
        """The HV rule for one ε-constraint search: on the study archive so far plus the
        search's own records (a function of those alone, so a resume decides the same)."""
        if not self.stopping.active:
            return None
        before = list(archive.sequence)
        key = self.search.criterion_key

        def rule(records: list[Evaluation]) -> str | None:
            sequence = before + [(r.travel, r.value(key)) if simulated(r, key) else None for r in records]
            reason = self.stopping.reason(sequence, self.reference(sequence), len(before))
            return reason and self.stopping.limit_also_settled(records, key, reason)
        rule.settings = {**self.stopping.to_dict(), "per_limit": "also the limit's own best"}
        return rule

    def epsilon_constraint(self, archive: FrontArchive, nominal: Evaluation, corners: list[Evaluation]) -> FrontSearch:
        """The ε-constraint method: one CMA-ES per travel limit, from the loosest down, each
        warm-started at the archive's best design within its limit (found by the searches of
        the looser limits, or a corner); every evaluation goes into `archive`."""
        key = self.search.criterion_key
        corner_travels = [c.travel for c in corners if c.travel is not None]
        points = self.points
        results: dict[int, OptimisationResult] = {}
        if self.travel_range is None:
            # The soft end: the unconstrained optimum, started at the corner or nominal of lowest TFE.
            starts = [c for c in [nominal] + corners if c.value(key) is not None]
            x0 = min(starts, key=lambda c: c.value(key)).design
            top = self.optimise_point(points, None, x0, SIGMA0, nominal, archive)
            archive.extend(top.records)
            lo, hi = RANGE_LOW_MARGIN * min(corner_travels), top.travel
            range_source = (f"lo: {RANGE_LOW_MARGIN:g} x the smallest travel of the bounds' corner designs; "
                            "hi: travel of the unconstrained optimum")
            if hi <= lo:
                raise SeatrigError(f"the unconstrained optimum's travel {hi * 1e3:.3f} mm is not above the stiffest "
                                   f"corner's {lo * 1e3:.3f} mm: give the range with --travel-range LO HI")
            # the soft end's search had no limit: its answer is the point of the limit hi it set
            results[points] = dataclasses.replace(top, travel_limit=hi, effective_travel_limit=hi, feasible=True)
        else:
            lo, hi = self.travel_range
            range_source = "given by the user"
        limits = [float(v) for v in np.linspace(lo, hi, points)]
        limits[-1] = hi

        previous = results.get(points)
        for i in range(points, 0, -1):
            if i in results:
                continue
            limit = limits[i - 1]
            best = archive.best_within(limit)
            if previous is None:
                starts = [c for c in [nominal] + corners if c.value(key) is not None and c.travel <= limit]
                x0 = min(starts, key=lambda c: c.value(key)).design if starts else self.parameters.design
                sigma = SIGMA0
            else:  # warm: the best design evaluated so far within this limit (the neighbour's
                # search usually made it; measured: a corner can beat it, on another branch of the front)
                x0, sigma = (best.design if best is not None else previous.design), WARM_SIGMA0
            result = self.optimise_point(i, limit, x0, sigma, nominal, archive)
            archive.extend(result.records)
            results[i] = result
            previous = result if result.feasible else previous
        per_point = {i: PointSearch(r.evaluations, r.stop, r.generations, r.design) for i, r in results.items()}
        order = list(range(points, 0, -1))  # the order the searches ran in (the soft end first)
        summary = EpsilonSummary(points_searched=points,
                                 evaluations_per_point={i: s.evaluations for i, s in per_point.items()},
                                 stops={i: s.stop for i, s in per_point.items()})
        return FrontSearch(lo, hi, limits, range_source, [r for i in order for r in results[i].records], summary,
                           per_point, {i: r.to_dict() for i, r in results.items()})

    def comocma(self, archive: FrontArchive, nominal: Evaluation, corners: list[Evaluation]) -> FrontSearch:
        """COMO-CMA-ES over the whole front (`comocma_front`); the limits are then spread over
        the range the front spans (or the given one)."""
        from .comocma_front import comocma_search, search_box
        key = self.search.criterion_key
        corner_travels = [c.travel for c in corners if c.travel is not None]
        given_hi = self.travel_range[1] if self.travel_range is not None else None
        box = search_box(nominal, corners, key, given_hi)
        x0 = np.clip(to_unit(self.parameters.design, self.search.bounds), 0.0, 1.0)
        progress = self.point_progress(None)
        outcome = comocma_search(self.evaluator, archive, self.search, x0, box, self.stopping,
                                 lambda: self.reference(archive.sequence), progress, folder=self.folder)
        return self.whole_front_search(archive, corner_travels, outcome.records, outcome.summary)

    def surrogate(self, archive: FrontArchive, nominal: Evaluation, corners: list[Evaluation]) -> FrontSearch:
        """The surrogate-assisted search over the whole front (`surrogate`), in COMO-CMA-ES's
        search box, with the nominal and corner designs as the surrogate's first data; the
        limits are then spread over the range the front spans (or the given one)."""
        from .comocma_front import search_box
        from .surrogate import surrogate_search
        key = self.search.criterion_key
        corner_travels = [c.travel for c in corners if c.travel is not None]
        given_hi = self.travel_range[1] if self.travel_range is not None else None
        box = search_box(nominal, corners, key, given_hi)
        outcome = surrogate_search(self.evaluator, archive, self.search, box, self.stopping,
                                   lambda: self.reference(archive.sequence), [nominal] + corners,
                                   self.point_progress(None), folder=self.folder)
        return self.whole_front_search(archive, corner_travels, outcome.records, outcome.summary)

    def whole_front_search(self, archive: FrontArchive, corner_travels: list[float], records: list[Evaluation],
                           summary) -> FrontSearch:
        """A search of the whole front (COMO-CMA-ES, the surrogate) as a `FrontSearch`: its
        range (the given one, else from the stiffest corner to the lowest-criterion design
        found) and the limits spread over it."""
        if self.travel_range is None:
            lo = RANGE_LOW_MARGIN * min(corner_travels)
            hi = archive.best_within(None).travel
            range_source = (f"lo: {RANGE_LOW_MARGIN:g} x the smallest travel of the bounds' corner designs; "
                            "hi: travel of the lowest-criterion design found")
            if hi <= lo:
                raise SeatrigError(f"the lowest-criterion design's travel {hi * 1e3:.3f} mm is not above the stiffest "
                                   f"corner's {lo * 1e3:.3f} mm: give the range with --travel-range LO HI")
        else:
            (lo, hi), range_source = self.travel_range, "given by the user"
        limits = [float(v) for v in np.linspace(lo, hi, self.points)]
        limits[-1] = hi
        return FrontSearch(lo, hi, limits, range_source, records, summary)

    def named_points(self, archive: FrontArchive, limits: list[float], nominal: Evaluation,
                     per_point: dict[int, PointSearch]) -> list[NamedPoint]:
        """One named point per travel limit: the archive's best design within it, simulated once
        more in full (exposure, max |u|, end-stop contact); a limit no design met gets the
        least-violating evaluation's numbers with `feasible: false`."""
        chosen = {}
        for i, limit in enumerate(limits, start=1):
            best = archive.best_within(limit)
            chosen[i] = (best, best is not None)
            if best is None:  # nothing meets it: the smallest travel seen, flagged infeasible
                best = min(archive.front, key=lambda r: r.travel)
                chosen[i] = (best, False)
        designs = list({tuple(design_values(r.design)): r.design for r, _ in chosen.values()}.values())
        evaluated = evaluations_of(evaluate_candidates(self.evaluator, designs_as_candidates(
            "final", None, designs, design_values, full=True), self.folder))
        finals = dict(zip((tuple(design_values(d)) for d in designs), evaluated))
        summary = nominal_summary(nominal)
        points = []
        for i, limit in enumerate(limits, start=1):
            record, feasible = chosen[i]
            final = finals[tuple(design_values(record.design))]
            if final.tfe is None:  # (the search's own evaluation of it succeeded)
                final = record
            search = per_point.get(i)
            own = search is not None and design_values(search.design) == design_values(record.design)
            points.append(NamedPoint(
                point=i, travel_limit=limit, design=final.design, tfe=final.tfe, travel=final.travel,
                feasible=bool(feasible and final.travel <= limit),
                found_by="this limit's own search" if own else _found_by(record),
                parameters=self.parameters.with_design(**final.design).to_dict(), seed=self.search.seed,
                excitation=self.excitation.describe(), nominal=summary, bounds=self.search.bounds.to_dict(),
                budget=self.search.budget, settings=self.settings, criterion=self.search.criterion,
                vdv_ratio=final.vdv_ratio, max_deflection=final.max_deflection,
                buffer_contact=final.buffer_contact, exposure=final.exposure, cases=final.cases, search=search))
        return points


def _found_by(record: Evaluation) -> str:
    """Which search evaluated `record` first: a point's ε-constraint search, COMO-CMA-ES, or
    the study's nominal/corner designs."""
    if record.kind == "fill":
        return "the gap filling"
    if record.kind == "polish":
        return f"the polish of point {record.point}"
    if record.method == "comocma":
        return "COMO-CMA-ES"
    if record.method == "surrogate":
        return "the surrogate search"
    if record.point is not None:
        return f"point {record.point}'s search"
    return "the nominal or a corner design"


@dataclasses.dataclass
class FrontSearch:
    """What a study's search over the front (the ε-constraint searches or COMO-CMA-ES)
    leaves for the named points: the travel range `lo`, `hi` (m) and its `range_source`, the
    travel `limits` (m), every evaluation in the order made (`records`), the `summary`
    pareto_study.json reports; with the ε-constraint method also each limit's own search
    (`per_point`) and answer (`point_results`, its result.json), keyed by point number."""

    lo: float
    hi: float
    limits: list[float]
    range_source: str
    records: list[Evaluation]
    summary: EpsilonSummary | ComoSummary | SurrogateSummary
    per_point: dict[int, PointSearch] = dataclasses.field(default_factory=dict)
    point_results: dict[int, dict] = dataclasses.field(default_factory=dict)
