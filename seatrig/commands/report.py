"""`seatrig report`: the paper's study end to end, as one self-contained HTML page."""

from __future__ import annotations

import sys

from ..errors import SeatrigError
from ..excitation import band_limited_noise
from .common import (add_model_options, add_quiet_option, check_timestep, excitation_from, parameters_from,
                     positive_int, quiet, whole_number)
from .engine_options import add_engine_options, engine_from
from .stopping import engine_stopping_cleanly, stopping_cleanly


def register(sub) -> None:
    p = sub.add_parser("report", help="reproduce the paper's study: nominal, Pareto front, optimised design, lab, HTML",
                       description="Simulate the nominal design, run the Pareto study, pick the lowest-TFE point "
                                   "without buffer contact, characterise both designs in the virtual lab and write "
                                   "report.html (figures embedded) and report.json into --out.")
    add_model_options(p, models=("horizontal",))
    p.add_argument("--out", default="report", metavar="DIR", help="output folder (default report)")
    p.add_argument("--duration", type=float, metavar="S",
                   help="use the default noise excitation shortened to S seconds (not with --excitation)")
    p.add_argument("--budget", type=positive_int, metavar="N",
                   help="most simulations of the Pareto study's search, as `seatrig pareto --budget` with its "
                        "default method (the surrogate's: in all; default 600), and of each further optimisation")
    p.add_argument("--points", type=positive_int, default=10, metavar="U", help="Pareto points (default 10)")
    p.add_argument("--seed", type=whole_number(0), default=0, metavar="S", help="random seed of the searches (default 0)")
    add_engine_options(p)
    p.add_argument("--seat-test", metavar="DIR", help="add the vertical seat test of DIR (a folder `seatrig "
                                                       "seat-test --out DIR` wrote, PNG figures) as a section")
    p.add_argument("--resume", action="store_true",
                   help="continue the Pareto study saved in DIR/pareto (refused if it was made with another "
                        "excitation, settings or seatrig version)")
    add_quiet_option(p)
    p.set_defaults(func=run)


def _say(message: str) -> None:
    """A phase of the report, as a line on stderr (flushed: output to a file or pipe shows it at once)."""
    print(f"... {message}", file=sys.stderr, flush=True)


def run(args) -> int:
    # a Ctrl-C: the resume hint when DIR/pareto holds the study, status 130, no late SIGINT
    return stopping_cleanly(_run, args, "report", holds=lambda out: (out / "pareto" / "study.json").is_file())


def _run(args) -> int:
    from .. import report

    check_timestep(args)
    if args.points < 2:
        raise SeatrigError(f"--points {args.points} is not allowed: a Pareto study needs at least 2 points")
    parameters = parameters_from(args)
    if args.duration is not None:
        if args.excitation:
            raise SeatrigError("--duration and --excitation exclude each other: --duration shortens the default noise")
        excitation = band_limited_noise(duration=args.duration, sample_rate=1.0 / args.timestep)
    else:
        excitation = excitation_from(args)
    seat_test = None
    if args.seat_test is not None:  # read before the study runs: a bad folder is said at once
        from ..report.seat_test import read_seat_test
        seat_test = read_seat_test(args.seat_test)
    engine = engine_from(args)
    for note in engine.notes:
        print(f"note: {note}", file=sys.stderr)
    with engine_stopping_cleanly(engine):
        data = report.build_report(parameters, excitation, args.out, points=args.points, budget=args.budget,
                                   seed=args.seed, timestep=args.timestep, resume=args.resume, executor=engine,
                                   seat_test=seat_test,
                                   progress=None if quiet(args) else _say)
    t, paper = data["table"], report.PAPER_TABLE3
    print(f"conventional  TFE {t['conventional_tfe']:.3f}   s_tx {t['conventional_travel_mm']:.2f} mm")
    print(f"optimised     TFE {t['optimised_tfe']:.3f}   s_tx {t['optimised_travel_mm']:.2f} mm   "
          f"(Pareto point {data['optimised']['pareto_point']}, as numbered in {args.out}/pareto/pareto.csv)")
    print(f"improvement   TFE {t['tfe_improvement_percent']:.1f} %   s_tx {t['travel_improvement_percent']:.1f} %   "
          f"(paper, measured: {paper['tfe_improvement_percent']} %, {paper['travel_improvement_percent']} %)")
    print(f"written       {args.out}/report.html, {args.out}/report.json")
    return 0
