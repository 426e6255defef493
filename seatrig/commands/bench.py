"""`seatrig bench`: the performance benchmark of `seatrig.bench` (table on stdout, JSON on request).

`scripts/bench.py` launches this same command."""

from __future__ import annotations

import sys

from .common import positive_int


def register(sub) -> None:
    from .. import bench
    p = sub.add_parser("bench", help="measure step cost vs bare mj_step, real-time factor, worker scaling, evaluation cost, "
                                     "processes vs threads, "
                                     "task size with a recorded excitation, Pareto study time and "
                                     "long-excitation memory",
                       description="Benchmark seatrig on this machine: per-step cost of the full simulation "
                                   "against a bare mj_step loop on the same model, real-time factor on one core, "
                                   "evaluations per second with 1 and N worker processes, the cost of one "
                                   "evaluation with the criteria-only and the full record, N processes against N "
                                   "threads (evaluations per second and start-up), bytes per task and "
                                   "evaluations per second with a recorded excitation sent in every task or once "
                                   "per worker, the default Pareto study's wall time, and time and peak memory "
                                   "for 60 s, 10 min and 1 h excitations. Each figure is the median of several "
                                   "repetitions.")
    p.add_argument("--quick", action="store_true",
                   help="few repetitions, 10 s and 60 s excitations, no Pareto study (for tests)")
    p.add_argument("--json", metavar="FILE", help="also write every figure as JSON (atomically)")
    p.add_argument("--repeats", type=positive_int, default=None, metavar="N",
                   help=f"repetitions per figure, the median is reported (default {bench.DEFAULT_REPEATS}, "
                        f"quick {bench.QUICK_REPEATS}; duration runs use at most 3)")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import bench, files
    if args.json:  # refused before minutes of measuring, not after (and nothing made for it)
        files.check_output_file(args.json)
    report = bench.run_benchmark(quick=args.quick, repeats=args.repeats,
                                 progress=lambda text: print(f"... {text}", file=sys.stderr, flush=True))
    print(bench.format_table(report))
    if args.json:
        files.write_json(args.json, report)
    return 0
