"""`seatrig robustness`: sensitivities and a tolerance Monte Carlo of one design."""

from __future__ import annotations


from .. import files, results, robustness
from ..errors import SeatrigError
from ..parameters import DESIGN_VARIABLES
from .common import (add_model_options, add_quiet_option, check_timestep, excitation_from, finite_float,
                     parameters_from, positive_int, quiet, seat_line, seat_model_from, whole_number)


def register(sub) -> None:
    p = sub.add_parser("robustness", help="sensitivities and tolerance Monte Carlo of a design",
                       description="Local sensitivities of TFE and travel to each design variable (central "
                                   "differences at a fraction of each range, with their uncertainty) and a "
                                   "seeded Monte Carlo over manufacturing tolerances: distributions of TFE and "
                                   "travel and the probability of exceeding a travel limit. Writes "
                                   "DIR/robustness.json and figures.")
    add_model_options(p)
    p.add_argument("--design", metavar="NAME=VALUE", action="append", default=[],
                   help=f"design variable value ({', '.join(DESIGN_VARIABLES)}; with --model vertical spring_rate, "
                        "d_o, delta_f); repeatable; default nominal")
    p.add_argument("--from", dest="from_file", metavar="RESULT",
                   help="take the design from a seatrig result.json, pareto.json (best point), report.json "
                        "or a folder holding one")
    p.add_argument("--tolerance", metavar="NAME=±X", action="append", default=[],
                   help="half-width of a parameter's tolerance band, absolute (d_s=±0.02e-3) or relative "
                        "(d_o=±2%%); any numeric parameter; repeatable")
    p.add_argument("--samples", type=positive_int, default=200, metavar="N", help="Monte Carlo samples (default 200)")
    p.add_argument("--seed", type=whole_number(0), default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--distribution", choices=robustness.DISTRIBUTIONS, default="uniform",
                   help="uniform in ±X (default) or normal with X = 3 sigma")
    p.add_argument("--travel-limit", type=finite_float, metavar="METRES",
                   help="travel limit whose exceedance probability is estimated")
    p.add_argument("--relative-step", type=finite_float, default=robustness.DEFAULT_RELATIVE_STEP,
                   help="sensitivity step as a fraction of each variable's range (default 0.05)")
    p.add_argument("--workers", type=positive_int, default=None, metavar="N", help="worker processes (default: cores)")
    p.add_argument("--format", default="png", help="figure format: png, svg or pdf")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    add_quiet_option(p)
    p.set_defaults(func=run)


def _design_from(args, parameters, model):
    design = {}
    variables = model.variables
    if args.from_file and model.name != "horizontal":
        raise SeatrigError(f"--from reads the horizontal seat's results: with --model {model.name} give the seat "
                           "with --parameters (a .toml file or a vertical run's result.json)")
    if args.from_file:  # the file's own seat where it records one, else its design on the given seat
        parameters, how = results.best_seat(args.from_file, parameters)
        print(f"from          {how}")
    for item in args.design:
        name, sep, value = item.partition("=")
        if not sep or name.strip() not in variables:
            raise SeatrigError(f"--design {item!r}: use NAME=VALUE with NAME one of {', '.join(variables)}")
        try:
            design[name.strip()] = float(value)
        except ValueError:
            raise SeatrigError(f"--design {item!r}: {value!r} is not a number") from None
    return parameters.with_design(**design)


def run(args) -> int:
    from .. import executors, plots
    from ..progress import Progress
    check_timestep(args)
    model = seat_model_from(args)
    parameters = _design_from(args, parameters_from(args), model)
    tolerances = dict(robustness.parse_tolerance(t, parameters) for t in args.tolerance)
    if not tolerances:
        raise SeatrigError("no tolerances given: use --tolerance NAME=±X (for example --tolerance d_s=±0.02e-3)")
    out = files.check_output_folder(args.out)  # made when the results are written: a refused run leaves none
    if hasattr(plots, "check_output"):
        plots.check_output(out, args.format)
    excitation = excitation_from(args)
    bar = Progress(unit="simulations", quiet=quiet(args))

    def progress(label):
        return lambda done, total: bar.show(done, total, f"{bar.elapsed:.0f} s", label=label)

    with executors.local(args.workers) as pool:
        sens = robustness.sensitivities(parameters, excitation, relative_step=args.relative_step, executor=pool,
                                        timestep=args.timestep, progress=progress("sensitivities"), model=model)
        mc = robustness.monte_carlo(parameters, excitation, tolerances, args.samples, args.seed,
                                    args.travel_limit, args.distribution, executor=pool, timestep=args.timestep,
                                    progress=progress("Monte Carlo"), model=model)
    bar.finish()
    summary = {"model": model.describe(), "design": parameters.design, "excitation": excitation.describe(), "timestep": args.timestep,
               "sensitivities": sens,
               "monte_carlo": mc}
    files.write_json(out / "robustness.json", summary)
    print(f"design     {', '.join(f'{k}={v:.4g}' for k, v in parameters.design.items())}")
    print(seat_line(parameters, args))
    name = model.criterion  # (the records' "tfe": TFE, or SEAT/100 for the vertical seat)
    print(f"untoleranced {name} {sens['tfe']:.4f}, travel {sens['travel'] * 1e3:.2f} mm")
    for variable, entry in sens["variables"].items():
        t, s = entry["tfe"], entry["travel"]
        if t and s:
            print(f"  {variable:8s} x/{name} d{name}/dx {t['elasticity']:+.3f}   x/s ds/dx {s['elasticity']:+.3f}")
    if mc["tfe"]:
        print(f"tolerances {name} {mc['tfe']['mean']:.4f} ± {mc['tfe']['std']:.4f} (p95 {mc['tfe']['p95']:.4f}), "
              f"travel p95 {mc['travel']['p95'] * 1e3:.2f} mm over {args.samples} samples")
    if "p_exceed" in mc:
        lo, hi = mc["p_exceed"]["ci95"]
        print(f"P(travel > {args.travel_limit * 1e3:.2f} mm) = {mc['p_exceed']['estimate']:.3f} (95 % CI {lo:.3f}-{hi:.3f})")
    if hasattr(plots, "robustness_figures"):
        plots.robustness_figures(summary, out, fmt=args.format)
    return 0
