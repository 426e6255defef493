"""`seatrig optimize` (one travel limit) and `seatrig pareto` (the Pareto study)."""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from typing import TYPE_CHECKING

from ..errors import SeatrigError
from ..parameters import DESIGN_VARIABLES, DesignBounds, Parameters
from ..progress import Progress

if TYPE_CHECKING:  # (imported when used: `seatrig --help` stays quick)
    from ..cases import LoadCase
    from ..evaluation import CasesObjective
    from ..excitation import Excitation
    from ..optimisation import SearchSettings
from .common import (add_model_options, add_quiet_option, check_timestep, excitation_from, finite_float,
                     parameters_from, positive_int, quiet, seat_line, seat_model_from, whole_number)
from .engine_options import add_engine_options, check_engine_options, engine_from
from .stopping import engine_stopping_cleanly, interrupted, stopping_cleanly


def register(sub) -> None:
    from ..optimisation import DEFAULT_BUDGET, DEFAULT_POINTS
    from ..optimisation.pareto import DEFAULT_METHOD, METHODS
    from ..optimisation.gap_filling import DEFAULT_FILL_BUDGET
    from ..optimisation.polish import DEFAULT_POLISH_PER_LIMIT
    from ..optimisation.stopping import DEFAULT_HV_FRACTION, DEFAULT_HV_WINDOW

    p = sub.add_parser("optimize", help="CMA-ES search of the design minimising TFE under a travel limit",
                       description="Find d_s, d_o, l_o, delta_f minimising TFE with the suspension travel at or "
                                   "below --travel-limit (CMA-ES, penalty on the travel excess). Writes "
                                   "DIR/result.json, DIR/evaluations.csv, a journal of "
                                   "every finished evaluation (journal.jsonl), so --resume loses nothing.")
    p.add_argument("--travel-limit", type=finite_float, required=True, metavar="METRES",
                   help="largest allowed suspension travel s_tx = max u - min u, in m (e.g. 0.0123)")
    _add_tolerance_options(p)
    _add_search_options(p, DEFAULT_BUDGET, "optimize")
    p.set_defaults(func=run_optimize)

    q = sub.add_parser("pareto", help="Pareto study: the front of TFE against travel (the paper's Fig. 4)",
                       description="Find the front of TFE (or the VDV ratio) against travel and name its best "
                                   "design at U travel limits spread between the stiffest and the softest useful "
                                   "designs. --method surrogate (default): a Sobol start, then batches where an RBF "
                                   "surrogate of both criteria predicts the most hypervolume; --method epsilon: one "
                                   "CMA-ES per limit, each warm-started at the best design found so far within its "
                                   "limit; --method comocma: one multi-objective COMO-CMA-ES search. "
                                   "Every evaluation goes into one non-dominated archive, measured by its "
                                   "hypervolume; searches stop when that stops growing. Writes DIR/pareto.json, "
                                   "DIR/pareto.csv, DIR/front.csv, DIR/evaluations.csv and figures.")
    q.add_argument("--points", type=_points, default=DEFAULT_POINTS, metavar="U",
                   help=f"number of travel limits (default {DEFAULT_POINTS}, as in the paper)")
    q.add_argument("--travel-range", type=finite_float, nargs=2, metavar=("LO", "HI"),
                   help="travel limits from LO to HI in m (default: from the stiffest corner design of the "
                        "bounds to the travel of the unconstrained optimum)")
    q.add_argument("--format", default="png", help="figure format: png, svg or pdf (default png)")
    q.add_argument("--method", choices=METHODS, default=DEFAULT_METHOD,
                   help=f"search method (default {DEFAULT_METHOD}): epsilon = one CMA-ES per travel limit "
                        "(ε-constraint, warm-started along the front); comocma = COMO-CMA-ES, one multi-objective "
                        "search of the whole front (comocma package); surrogate = Sobol start, RBF surrogate of "
                        "travel and TFE, simulations where it predicts the most hypervolume")
    q.add_argument("--hv-fraction", type=_fraction, default=DEFAULT_HV_FRACTION, metavar="F",
                   help="HV stopping rule: a search stops when the front's hypervolume grew by at most F "
                        f"(a fraction of it) over its last --hv-window evaluations (default {DEFAULT_HV_FRACTION:g}; "
                        "0: only --budget stops)")
    q.add_argument("--hv-window", type=positive_int, default=DEFAULT_HV_WINDOW, metavar="N",
                   help=f"evaluations the HV rule looks back over (default {DEFAULT_HV_WINDOW})")
    q.add_argument("--fill", type=_fill, default=DEFAULT_FILL_BUDGET, metavar="N",
                   help="evaluations spent last on the front's largest gaps, each the design halfway between "
                        f"two neighbouring non-dominated designs (default {DEFAULT_FILL_BUDGET}; 0: none); "
                        "the HV rule stops it too")
    q.add_argument("--polish", type=_polish, default=DEFAULT_POLISH_PER_LIMIT, metavar="N",
                   help="evaluations per travel limit spent, after the search, on a short search from each limit's "
                        f"best design on the simulations themselves (default {DEFAULT_POLISH_PER_LIMIT}; 0: none)")
    q.add_argument("--reference-front", metavar="FILE",
                   help="a best-known front (another study's front.csv or pareto.json): pareto.json's "
                        "front_measures then also hold this front's HV as a fraction of it and the staircase gap "
                        "(the worst relative criterion gap over its travel range); decides nothing")
    _add_search_options(q, None, "pareto")
    q.set_defaults(func=run_pareto)


_points = whole_number(2, "a front needs two points")
_fill = whole_number(0, "0 turns the gap filling off")
_polish = whole_number(0, "0 turns the polish off")


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0 <= value < 1):
        import argparse
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: a fraction in [0, 1), e.g. 0.001 (0: rule off)")
    return value
_seed = whole_number(0)


def _add_tolerance_options(p) -> None:
    from ..optimisation.tolerance import DEFAULT_SAMPLES, DISTRIBUTIONS
    p.add_argument("--margin", type=finite_float, default=0.0, metavar="METRES",
                   help="hold the travel to --travel-limit minus this margin, in m (default 0; >= 0 and below the "
                        "limit), e.g. 0.0005: room for what the model and the tolerances do not cover")
    p.add_argument("--tolerance", metavar="NAME=±X", action="append", default=[],
                   help="a manufacturing tolerance, as 'seatrig robustness --tolerance': half-width absolute "
                        "(d_s=±0.01e-3) or relative to each candidate's value (F_fs=±10%%); repeatable; needs "
                        "--max-exceedance")
    p.add_argument("--max-exceedance", type=finite_float, default=None, metavar="P",
                   help="with --tolerance: keep only designs whose seeded Monte Carlo over the tolerances exceeds "
                        "the (effective) travel limit with probability <= P, in [0, 1), and whose nominal travel "
                        "meets it; at most floor(P N) of the N samples may exceed it")
    p.add_argument("--samples", type=positive_int, default=None, metavar="N",
                   help=f"with --tolerance: Monte Carlo samples per candidate, the same seeded draws (--seed) for "
                        f"every candidate (default {DEFAULT_SAMPLES}); only a candidate that could become the answer "
                        "gets them (nominal travel within the limit, TFE better than the best feasible design so "
                        "far): N + 1 simulations, the others 1")
    p.add_argument("--distribution", choices=DISTRIBUTIONS, default=None,
                   help="with --tolerance: uniform in ±X (default) or normal with X = 3 sigma")


def _tolerance_from(args, parameters: Parameters, bounds: DesignBounds):
    """The ToleranceConstraint of --tolerance/--max-exceedance/--samples/--distribution (None
    without --tolerance), checked before anything is written."""
    if not getattr(args, "tolerance", None):
        given = [name for name, value in (("--max-exceedance", getattr(args, "max_exceedance", None)),
                                          ("--samples", getattr(args, "samples", None)),
                                          ("--distribution", getattr(args, "distribution", None))) if value is not None]
        if given:
            raise SeatrigError(f"{given[0]} applies to the tolerance Monte Carlo: give --tolerance NAME=±X too")
        return None
    from ..optimisation import ToleranceConstraint
    from ..optimisation.tolerance import DEFAULT_SAMPLES
    if args.max_exceedance is None:
        raise SeatrigError("--tolerance needs --max-exceedance P: the largest allowed probability of exceeding the "
                           "travel limit, e.g. 0.1")
    if not 0 <= args.max_exceedance < 1:
        raise SeatrigError(f"--max-exceedance {args.max_exceedance!r} is not allowed: a probability in [0, 1), "
                           "e.g. 0.1")
    if args.cases:
        raise SeatrigError("--tolerance and --cases do not go together (yet): the Monte Carlo runs on one load case")
    samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    if samples < 2:
        raise SeatrigError(f"--samples {samples} is not allowed: the Monte Carlo needs 2 samples or more")
    constraint = ToleranceConstraint.from_text(args.tolerance, parameters, args.max_exceedance, samples=samples,
                                               seed=args.seed, distribution=args.distribution or "uniform")
    constraint.check_within(parameters, bounds)
    return constraint


def _add_search_options(p, default_budget: int, command: str) -> None:
    add_model_options(p)
    p.add_argument("--bounds", metavar="NAME=LO:HI", action="append", default=[],
                   help="bounds of a design variable in SI units, e.g. --bounds d_s=1.4e-3:2.2e-3; repeatable "
                        f"(variables: {', '.join(DESIGN_VARIABLES)}, defaults docs/model.md §11; with --model vertical "
                        "spring_rate, d_o, delta_f, defaults docs/model.md §17)")
    if command == "pareto":
        from ..optimisation.pareto import METHOD_BUDGETS
        p.add_argument("--budget", type=positive_int, default=None, metavar="N",
                       help="most evaluations of a search: per travel limit with --method epsilon (default "
                            f"{METHOD_BUDGETS['epsilon']}), in all with comocma (default {METHOD_BUDGETS['comocma']}) "
                            f"and surrogate (default {METHOD_BUDGETS['surrogate']})")
    else:
        p.add_argument("--budget", type=positive_int, default=default_budget, metavar="N",
                       help=f"evaluations of the search (default {default_budget})")
    p.add_argument("--seed", type=_seed, default=0, metavar="S", help="random seed of the search (default 0)")
    add_engine_options(p)
    p.add_argument("--cases", metavar="FILE.toml",
                   help="optimise for every load case of a TOML file (operators, floors; schema in seatrig.cases): "
                        "the travel limit must hold in every case; --set applies to every case")
    p.add_argument("--criterion", choices=("tfe", "vdv"), default="tfe",
                   help="what to minimise under the travel limit: tfe (default, the paper's: W_d-weighted RMS "
                        "seat/floor) or vdv (W_d-weighted VDV seat/floor, which reacts to end-stop impacts)")
    p.add_argument("--combine-cases", "--objective", dest="combine_cases", choices=("worst", "mean"),
                   default="worst", help="with --cases: minimise the worst case's TFE (default) or the weighted "
                                         "mean (--objective, its old name, is still accepted)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if needed)")
    p.add_argument("--resume", action="store_true",
                   help="continue the interrupted or killed run in --out (same options): gives the same "
                        "answer, reusing every evaluation its journal holds")
    add_quiet_option(p)


def _search_progress(bar):
    """The optimiser's `progress(info)` callback drawing on the status line `bar`."""
    def show(info: dict) -> None:
        best = info.get("best_feasible_value", info.get("best_feasible_tfe"))
        name = "VDV ratio" if info.get("criterion") == "vdv" else "TFE"
        # a search of the whole front names itself; a limit's search is its point of all
        point = (info.get("search") or f"point {info.get('point')}/{info.get('points')}") if info.get("points") else ""
        samples = f"  {info['tolerance_samples']} tolerance samples" if "tolerance_samples" in info else ""
        bar.show(info["evaluations"], info["budget"],
                 f"gen {info['generation']}  best feasible {name} {'-' if best is None else f'{best:.4f}'}{samples}  "
                 f"{bar.elapsed:.0f} s", label=point)
    return show


@dataclasses.dataclass(frozen=True)
class _SearchInputs:
    """What `optimize` and `pareto` read from their options: the model, the excitation, the
    search settings, and with --cases the load cases and the objective over them."""

    parameters: Parameters
    excitation: Excitation
    search: SearchSettings
    cases: list[LoadCase] | None = None
    #: with --cases the CasesObjective, else the seat model's evaluation (`SeatModel.evaluation`)
    evaluate: CasesObjective | None = None
    tolerance: object | None = None  # optimize --tolerance: a ToleranceConstraint
    model: object | None = None  # the `SeatModel` of --model

    @property
    def objective(self) -> dict:
        """The `evaluate=` keyword for the optimiser (empty: the default)."""
        return {} if self.evaluate is None else {"evaluate": self.evaluate}


def _search_inputs(args) -> _SearchInputs:
    from ..optimisation import SearchSettings
    check_timestep(args)
    model = seat_model_from(args)
    if model.name != "horizontal":
        given = [o for o, v in (("--cases", args.cases), ("--tolerance", getattr(args, "tolerance", None))) if v]
        if given:
            raise SeatrigError(f"{given[0]} takes the horizontal seat: not with --model {model.name} (yet)")
    parameters = parameters_from(args)
    bounds = model.bounds_from(args.bounds)
    budget = args.budget
    if budget is None:  # pareto: the method's default
        from ..optimisation.pareto import METHOD_BUDGETS
        budget = METHOD_BUDGETS[args.method]
    search = SearchSettings(bounds=bounds, budget=budget, seed=args.seed, timestep=args.timestep,
                            criterion=args.criterion)
    tolerance = _tolerance_from(args, parameters, bounds)
    from .. import files
    check_engine_options(args)
    # made by the run (a --resume of a folder that does not exist makes none), taken back if it is refused
    files.check_output_folder(args.out)
    if not args.cases:
        return _SearchInputs(parameters, excitation_from(args), search, tolerance=tolerance,
                             evaluate=model.evaluation, model=model)
    from ..cases import load_cases
    from ..evaluation import CasesObjective
    if args.excitation:
        raise SeatrigError("--cases gives each case its own excitation: --excitation does not apply")
    cases = load_cases(args.cases, parameters)
    # the first case stands for the run in the result files; the objective covers them all
    return _SearchInputs(cases[0].parameters, cases[0].excitation, search, cases, CasesObjective(cases, args.combine_cases),
                         model=model)


def _failure(nominal: dict) -> str:
    """Why the nominal design gave no TFE (its evaluation's error), on one line."""
    return " ".join(str(nominal.get("error") or "no reason recorded").split())


def _mm(metres) -> str:
    return "-" if metres is None else f"{metres * 1e3:.3f} mm"


def run_optimize(args) -> int:
    return stopping_cleanly(_run_optimize, args, "optimize")


def run_pareto(args) -> int:
    return stopping_cleanly(_run_pareto, args, "pareto")


def _optimisation():
    from .. import optimisation
    return optimisation


def _run_optimize(args) -> int:
    from ..optimisation import OptimisationInterrupted, optimize
    if not (math.isfinite(args.travel_limit) and args.travel_limit > 0):
        raise SeatrigError(f"--travel-limit {args.travel_limit!r} m is not allowed: must be > 0 (in metres, e.g. 0.0123)")
    if args.travel_limit > 0.5:
        raise SeatrigError(f"--travel-limit {args.travel_limit!r} m is not allowed: travel is in metres "
                           "and a seat suspension moves a few centimetres (did you give millimetres?)")
    from ..optimisation.cmaes import checked_margin
    margin = checked_margin(args.margin, args.travel_limit, "--margin")
    inputs = _search_inputs(args)
    parameters, excitation, cases = inputs.parameters, inputs.excitation, inputs.cases
    bar = Progress(unit="evaluations", quiet=quiet(args))
    engine = engine_from(args)
    for note in engine.notes:
        print(f"note: {note}", file=sys.stderr)
    start = time.monotonic()
    single = None
    try:
        with engine_stopping_cleanly(engine):
            result = optimize(parameters, excitation, args.travel_limit, inputs.search, executor=engine,
                              out_dir=args.out, resume=args.resume, progress=_search_progress(bar), margin=margin,
                              tolerance=inputs.tolerance, **inputs.objective)
            if cases is not None:
                # what optimising for the first case alone would have given in every case
                single_dir = f"{args.out}/single_case"
                single = optimize(parameters, excitation, args.travel_limit, inputs.search, executor=engine,
                                  out_dir=single_dir, resume=args.resume and _optimisation().resumable(single_dir),
                                  progress=_search_progress(bar), margin=margin)
                single_in_cases = engine.submit(inputs.evaluate, parameters, None, single.design,
                                                args.timestep).result()
    except OptimisationInterrupted as exc:
        bar.finish()
        return interrupted(exc.folder, exc.generation, "optimize")
    bar.finish()
    wall = time.monotonic() - start
    d = result.to_dict()
    if single is not None:
        from .. import files
        d["cases_combined"] = args.combine_cases
        d["single_case_optimum"] = {"case": cases[0].name, "design": single.design, "tfe": single_in_cases["tfe"],
                                    "travel": single_in_cases["travel"], "cases": single_in_cases["cases"],
                                    "meets_limit_in_every_case": single_in_cases["travel"] is not None
                                    and single_in_cases["travel"] <= args.travel_limit}
        files.write_json(f"{args.out}/result.json", d)
    print(f"engine        {engine.description}, {wall:.1f} s, {result.evaluations} evaluations ({result.stop})")
    print(seat_line(parameters, args, "base"))
    print(f"design        {', '.join(f'{k}={v:.4g}' for k, v in result.design.items())}")
    if d.get("engineering"):
        from ..engineering import format_engineering
        print(f"engineering   {format_engineering(d['engineering'])}")
    base = parameters.seat_name
    label = f"{inputs.model.criterion:14s}"
    limit = _mm(result.travel_limit) + (f" minus margin {_mm(margin)} = {_mm(result.effective_travel_limit)}"
                                        if margin else "")
    if d["nominal"]["tfe"] is None:
        print(f"{label}{result.tfe:.4f}   ({base} failed: {_failure(d['nominal'])})")
        print(f"travel s_tx   {_mm(result.travel)}   (limit {limit})")
    else:
        print(f"{label}{result.tfe:.4f}   ({base} {d['nominal']['tfe']:.4f}, "
              f"{d['change_vs_nominal'].get('tfe_percent', float('nan')):+.1f} %)")
        print(f"travel s_tx   {_mm(result.travel)}   (limit {limit}, {base} {_mm(d['nominal']['travel'])})")
    if result.tolerance is not None:
        _print_tolerance(result.tolerance, inputs.tolerance, base)
    _print_vdv_and_exposure(d, base)
    if single is not None:
        print(f"{'case':24s} {'TFE':>7s} {'travel':>11s}   single-case optimum ({cases[0].name}): {'TFE':>7s} {'travel':>11s}")
        for mine, other in zip(d["cases"], d["single_case_optimum"]["cases"]):
            print(f"{mine['case'][:24]:24s} {mine['tfe']:7.4f} {_mm(mine['travel']):>11s}   {'':>28s}"
                  f"{other['tfe'] if other['tfe'] is None else round(other['tfe'], 4)!s:>7s} {_mm(other['travel']):>11s}")
    if args.resume:
        print(f"resumed       {result.reused_evaluations} finished evaluation{'s' if result.reused_evaluations != 1 else ''} "
              f"reused from {args.out}/journal.jsonl (not simulated again)")
    print(f"written       {args.out}/result.json, {args.out}/design.toml (the whole seat), {args.out}/evaluations.csv")
    if not result.feasible:
        held = f"travel limit {result.effective_travel_limit:g} m" + (f" ({args.travel_limit:g} m minus the margin)"
                                                                      if margin else "")
        if result.tolerance is not None:
            raise SeatrigError(f"no design evaluated met the {held} with P(exceed) <= {args.max_exceedance:g} under "
                               f"the tolerances: smallest travel seen {_mm(result.smallest_travel_seen)} in "
                               f"{result.evaluations} evaluations (result.json holds the least-violating design)")
        raise SeatrigError(f"{held} is below anything reached within the bounds: "
                           f"smallest travel seen {_mm(result.smallest_travel_seen)} in {result.evaluations} "
                           f"evaluations (result.json holds the least-violating design)")
    return 0


def _print_tolerance(summary: dict, constraint, base: str) -> None:
    """The answer's probability of exceeding the limit under the tolerances, the base
    seat's (`base`: its name), and what the Monte Carlo cost."""
    def probability(p: dict | None, why: str | None) -> str:
        if p is None:
            return f"not estimated ({why})" if why else "not estimated"
        lo, hi = p["ci95"]
        return f"{p['estimate']:.3f} (95 % CI {lo:.3f}-{hi:.3f}; {p['count']} of {summary['samples']} samples)"
    print(f"tolerances    {constraint.describe()}")
    print(f"P(exceed)     P(travel > {_mm(summary['travel_limit'])}) = "
          f"{probability(summary['p_exceed'], summary['why'])}, at most {summary['max_exceedance']:g} allowed")
    if summary.get("p_exceed_stated_limit"):
        p = summary["p_exceed_stated_limit"]
        print(f"              P(travel > {_mm(p['travel_limit'])}) = {probability(p, None)}")
    print(f"              {base}: {probability(summary['nominal']['p_exceed'], summary['nominal']['why'])}")
    screened = ", ".join(f"{n} {why}" for why, n in summary["screened_candidates"].items())
    nominal = f" and {base}" if summary["nominal"]["p_exceed"] is not None else ""
    print(f"Monte Carlo   {summary['samples_simulated']} samples, for the {summary['measured_candidates']} "
          f"candidates that could become the answer{nominal} (screened, ranked by an estimate: {screened})")


def _print_vdv_and_exposure(d: dict, base: str) -> None:
    """The answer's VDV ratio (and what was minimised), then its exposure table and verdict
    lines as `simulate` prints them."""
    if d.get("vdv_ratio") is None:
        return
    nominal = d["nominal"].get("vdv_ratio")
    print(f"VDV ratio     {d['vdv_ratio']:.4f}   " + (f"({base} {nominal:.4f})" if nominal else "")
          + f"   minimised: {'VDV ratio' if d.get('criterion') == 'vdv' else (d.get('model') or {}).get('criterion', 'TFE')}")
    if d.get("exposure"):
        from .assess import table_lines, verdict_lines
        for line in table_lines(d["exposure"]) + verdict_lines(d["exposure"]):
            print(line)


def _run_pareto(args) -> int:
    from ..optimisation import OptimisationInterrupted, pareto_study
    from ..optimisation.stopping import HypervolumeStopping
    travel_range = None
    if args.travel_range:
        lo, hi = args.travel_range
        if not (0 < lo < hi):
            raise SeatrigError(f"--travel-range {lo!r} {hi!r} is not allowed: need 0 < LO < HI (in metres)")
        if hi > 0.5:
            raise SeatrigError(f"--travel-range {lo!r} {hi!r} is not allowed: travel is in metres "
                               "(did you give millimetres?)")
        travel_range = (lo, hi)
    inputs = _search_inputs(args)
    parameters, excitation = inputs.parameters, inputs.excitation
    reference_front = None
    if args.reference_front:
        from ..optimisation.front_measures import read_reference_front
        reference_front = read_reference_front(args.reference_front, "vdv_ratio" if args.criterion == "vdv" else "tfe")
    figures = _figure_writer(inputs.model)
    if figures is not None:
        from .. import plots
        check = getattr(plots, "check_output", None)
        if check is not None:
            check(args.out, args.format)
    bar = Progress(unit="evaluations", quiet=quiet(args))
    engine = engine_from(args)
    for note in engine.notes:
        print(f"note: {note}", file=sys.stderr)
    start = time.monotonic()
    try:
        with engine_stopping_cleanly(engine):
            study = pareto_study(parameters, excitation, args.points, travel_range, inputs.search, executor=engine,
                                 out_dir=args.out, resume=args.resume, progress=_search_progress(bar),
                                 method=args.method, stopping=HypervolumeStopping(args.hv_fraction, args.hv_window),
                                 fill=args.fill, polish=args.polish, reference_front=reference_front,
                                 **inputs.objective)
    except OptimisationInterrupted as exc:
        bar.finish()
        return interrupted(exc.folder, exc.generation, "pareto")
    bar.finish()
    wall = time.monotonic() - start
    d = study.to_dict()
    print(f"engine        {engine.description}, {wall:.1f} s, {d['evaluations']} evaluations "
          f"(method {d['method']})")
    hv = d.get("hypervolume")
    if hv is not None:
        ref = hv["reference_point"]
        print(f"front         {len(d['front'])} non-dominated designs, hypervolume {hv['value']:.6g} {hv['units']} "
              f"(reference: travel {_mm(ref['travel'])}, {'VDV ratio' if args.criterion == 'vdv' else inputs.model.criterion} "
              f"{ref['vdv_ratio' if args.criterion == 'vdv' else 'tfe']:.4f})")
    measures = d.get("front_measures")
    if measures:
        print("best subsets  " + ", ".join(f"{s['k']} designs keep {100 * s['fraction_of_front']:.2f} %"
                                           for s in measures["best_subsets"] if s["fraction_of_front"] is not None)
              + " of its hypervolume")
        known = measures.get("reference_front")
        if known:
            gap = known["staircase_gap"]
            where = (f"worst {gap['percent']:+.3f} % at {_mm(gap['at_travel'])}" if gap["percent"] is not None else
                     f"infinite below {_mm(gap['uncovered_to'])}")
            print(f"vs reference  hypervolume {100 * known['hv_fraction']:.2f} % of the reference front's "
                  f"(target {100 * measures['hv_target_fraction']:.1f} %); staircase gap {where} "
                  f"over {_mm(gap['travel_range'][0])} to {_mm(gap['travel_range'][1])}")
    print(f"travel range  {_mm(study.travel_range[0])} to {_mm(study.travel_range[1])} ({study.range_source})")
    print(seat_line(parameters, args, "base"))
    base = parameters.seat_name
    name = inputs.model.criterion
    if study.nominal["tfe"] is None:
        print(f"{'unchanged':14s}{base} failed: {_failure(study.nominal)}")
    else:
        print(f"{'unchanged':14s}{base}: {name} {study.nominal['tfe']:.4f}, travel {_mm(study.nominal['travel'])}")
    print(f"minimised     {'VDV ratio' if args.criterion == 'vdv' else name} (--criterion {args.criterion})")
    print(f"{'point':>5s} {'limit':>11s} {'travel':>11s} {name:>7s} {'VDV r':>7s} {'A(8)':>6s}  design")
    for p in study.points:
        a8 = (p.exposure or {}).get("seat", {}).get("a8")
        print(f"{p.point:5d} {_mm(p.travel_limit):>11s} {_mm(p.travel):>11s} {p.tfe:7.4f} "
              f"{'-' if p.vdv_ratio is None else format(p.vdv_ratio, '7.4f'):>7s} "
              f"{'-' if a8 is None else format(a8, '6.3f'):>6s}  "
              + ", ".join(f"{k}={v:.4g}" for k, v in p.design.items()))
    for p in study.dominated:
        print(f"removed point {p.point} (limit {_mm(p.travel_limit)}): {p.removed_because}")
    if args.resume:
        n = study.reused_evaluations
        print(f"resumed       {n} finished evaluation{'s' if n != 1 else ''} reused from the journals in {args.out} "
              "(not simulated again)")
    written = [f"{args.out}/pareto.json", f"{args.out}/pareto.csv", f"{args.out}/evaluations.csv",
               f"{args.out}/points/NN/design.toml (each named point's whole seat)"]
    if figures is not None:
        paths = figures(d, parameters, excitation, args.out, fmt=args.format)
        written.append(f"{len(paths)} figures")
    else:
        print("note: figures skipped (this seatrig has no seatrig.plots.pareto_figures)", file=sys.stderr)
    print(f"written       {', '.join(written)}")
    return 0


def _figure_writer(model):
    try:
        from .. import plots
    except ImportError:
        return None
    if not hasattr(plots, "pareto_figures"):
        return None

    def write(pareto: dict, parameters: Parameters, excitation, folder, fmt: str = "png"):
        """The Pareto figures, after simulating the designs they show at the study's own step
        (with `model`: the vertical seat's with its occupant, and no friction loops)."""
        from .. import lab
        from ..simulation import DEFAULT_TIMESTEP_S
        step = pareto.get("timestep") or DEFAULT_TIMESTEP_S
        shown = [p for _, p in plots.pareto_figure_designs(pareto, parameters)]
        results = [model.simulate(p, excitation, step).result for p in shown]
        loops = lab.friction_loops(shown) if model.name == "horizontal" else None
        return plots.pareto_figures(pareto, parameters, results, folder, fmt=fmt, friction_loops=loops)
    return write
