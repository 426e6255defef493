"""`seatrig lab`: the paper's laboratory characterisation (Fig. 5) run on the simulated rig."""

from __future__ import annotations

from pathlib import Path

from .. import files, results
from ..errors import SeatrigError
from ..parameters import Parameters
from ..simulation import DEFAULT_TIMESTEP_S
from .common import add_parameters_option, check_timestep, finite_float, parameters_from, seat_line


def register(sub) -> None:
    from .. import lab

    p = sub.add_parser("lab", help="characterise a suspension on the virtual test rig (spring rate, damping, friction)",
                       description="Run the paper's characterisation tests on the MuJoCo rig with the seat frame "
                                   f"held and the table driven: {lab.describe_tests(lab.default_tests())}. Writes "
                                   "the curves as CSV, a figure, and the identified figures.")
    add_parameters_option(p)
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="settings",
                   help="change a parameter of the tested design (SI units), e.g. --set d_s=1.6e-3; repeatable, "
                        "applies after --parameters")
    p.add_argument("--compare", metavar="NAME=VALUE|FILE.json", action="extend", nargs="+", default=[],
                   help="also test a second design, side by side: NAME=VALUE changes to the tested seat "
                        "(several may follow, or repeat the option), or a seatrig result.json, pareto.json (best point) or "
                        "report.json (its optimised design)")
    p.add_argument("--labels", nargs=2, metavar=("FIRST", "SECOND"),
                   help="names of the two designs (default: conventional/design and optimised)")
    p.add_argument("--out", default="lab", metavar="DIR", help="folder for the CSV curves and the figure (default lab)")
    p.add_argument("--format", default="png", help="figure format: png, svg or pdf (default png)")
    p.add_argument("--json", metavar="FILE", help="write the identified figures (spring_rate N/m, breakaway_force N, "
                                                  "sliding_force N, damping ...) as JSON")
    p.add_argument("--records", metavar="DIR",
                   help="also write each test's whole run (from rest) of the first design as a laboratory "
                        "record for 'seatrig identify': CSV t (s), u (m), F (N, positive resisting +u)")
    p.add_argument("--spring-amplitude", type=finite_float, default=lab.SPRING_TEST_AMPLITUDE_M, metavar="M",
                   help=f"force-deflection triangle amplitude in m (default {lab.SPRING_TEST_AMPLITUDE_M:g})")
    p.add_argument("--damper-amplitude", type=finite_float, default=lab.DAMPER_TEST_AMPLITUDE_M, metavar="M",
                   help=f"damper sine amplitude in m (default {lab.DAMPER_TEST_AMPLITUDE_M:g})")
    p.add_argument("--friction-amplitude", type=finite_float, default=lab.FRICTION_TEST_AMPLITUDE_M, metavar="M",
                   help=f"friction triangle amplitude in m (default {lab.FRICTION_TEST_AMPLITUDE_M:g})")
    p.add_argument("--travel-limit", type=finite_float, default=None, metavar="M",
                   help="physical travel of the suspension, each way, in m (default 2 q_T = 0.02)")
    p.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S, metavar="S",
                   help=f"simulation step in s (default {DEFAULT_TIMESTEP_S:g})")
    p.set_defaults(func=run)


def compared_design(items: list[str], base: Parameters) -> Parameters | None:
    """The second design of --compare: a result file's own seat (or its design on `base`, the
    seat the command was given), or `base` with NAME=VALUE changes: one base everywhere."""
    if not items:
        return None
    files_given = [i for i in items if "=" not in i]
    if files_given and len(items) > 1:
        raise SeatrigError("--compare takes either one JSON file or NAME=VALUE settings, not both")
    if files_given:
        seat, how = results.best_seat(files_given[0], base)
        print(f"compare with  {how}")
        return seat
    return base.with_text_settings(items)


def run(args) -> int:
    from .. import lab, plots

    check_timestep(args)
    first = parameters_from(args)
    print(seat_line(first, args))
    second = compared_design(args.compare, first)
    tests = lab.default_tests(args.spring_amplitude, args.damper_amplitude, args.friction_amplitude)
    designs = [first] + ([second] if second is not None else [])
    for p in designs:  # refuse before anything runs or is written
        lab.check_amplitudes(p, tests, args.travel_limit)
    plots.check_output(args.out, args.format)  # (nothing is made before the tests have run)
    if args.records:
        files.check_output_folder(args.records)
    if args.json:
        files.check_output_file(args.json)
    if args.labels:
        labels = list(args.labels)[:len(designs)]
    else:
        labels = [first.seat_name, "optimised" if args.compare and "=" not in args.compare[0] else "changed"][:len(designs)]
    if len(set(labels)) != len(labels):
        raise SeatrigError(f"--labels must differ (got {labels[0]!r} twice)")
    results = [lab.characterise(p, label, tests, args.travel_limit, args.timestep) for p, label in zip(designs, labels)]
    written = []
    for r in results:
        written += r.write_csv(args.out)
        f = r.figures
        print(f"{r.label}: {', '.join(f'{k}={v:.4g}' for k, v in r.parameters.design.items())}")
        print(f"  spring rate       {f['spring_rate']:.1f} N/m   (G d^4/(8 D^3 n) = {f['spring_rate_formula']:.1f} N/m)")
        if "damping_low_velocity_B" in f:
            print(f"  damping, low w    {f['damping_low_velocity_B']:.1f} N s/m (w > 0), "
                  f"{f['damping_low_velocity_A']:.1f} N s/m (w < 0)   (c_lam {f['c_lam_B']:.1f}, {f['c_lam_A']:.1f})")
            print("  damping force     " + ", ".join(f"{d['velocity']:+g} m/s: {d['force']:.1f} N"
                                                     for d in f["damping_forces"] if d["force"] is not None))
        print(f"  friction          sliding {f['sliding_force']:.1f} N (model {f['sliding_force_model']:.1f} N), "
              f"breakaway {f['breakaway_force']:.1f} N (model {f['breakaway_force_model']:.1f} N)")
    if args.records:
        by_kind = lab.write_records(first, args.records, tests, args.timestep)
        written += [path for paths in by_kind.values() for path in paths]
        print(f"records       {args.records}: seatrig identify "
              + " ".join(f"--{kind} {' '.join(str(p) for p in paths)}" for kind, paths in by_kind.items())
              + " --out DIR")
    figure = plots.lab_figure(results, Path(args.out) / f"lab_characteristics.{plots.check_format(args.format)}")
    written.append(figure)
    print(f"written       {len(written)} files to {args.out}")
    if args.json:
        summary = dict(results[0].to_dict())
        if len(results) > 1:
            summary["compare"] = results[1].to_dict()
        files.write_json(args.json, summary)
    return 0
