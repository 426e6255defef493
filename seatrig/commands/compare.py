"""`seatrig compare`: two or more seats side by side on one floor (seatrig.comparison)."""

from __future__ import annotations

from .. import files
from ..simulation import DEFAULT_TIMESTEP_S
from .assess import positive_hours
from .common import add_csv_options, add_seat_model_options, check_timestep, excitation_from, seat_model_from


def register(sub) -> None:
    from ..exposure import REFERENCE_HOURS
    p = sub.add_parser("compare", help="two or more designs side by side on one floor: TFE, travel, exposure, "
                                       "engineering figures, overlaid spectra and force characteristics",
                       description="Simulate two or more designs on one floor and print them side by side, "
                                   "designs as columns: TFE, suspension travel, max |u|, buffer contact, the seat's "
                                   "A(8), VDV, the hours to the Directive 2002/44/EC action and limit values, SEAT, "
                                   "and the engineering figures (spring rate, damper force at -/+0.1 m/s, breakaway "
                                   "and sliding friction). Each FILE is a parameters file (.toml, on the paper's "
                                   "seat) or a seatrig result JSON: simulate --json's, optimize's result.json or a "
                                   "Pareto point's points/NN/result.json (its every parameter where it records "
                                   "them, else its design variables on the paper's seat; the output says which).")
    p.add_argument("files", nargs="+", metavar="FILE", help="a parameters file or a result JSON, two or more "
                                                            "(with --model vertical: vertical seats' .toml files or "
                                                            "result JSONs of vertical runs)")
    add_seat_model_options(p)
    p.add_argument("--excitation", metavar="FILE.csv",
                   help="floor motion (CSV, as for simulate); default: 60 s of 0.5-10 Hz noise, 1 m/s^2 RMS, "
                        "fixed seed (docs/model.md §8)")
    add_csv_options(p)
    p.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S, metavar="S",
                   help=f"simulation step in s (default {DEFAULT_TIMESTEP_S:g})")
    p.add_argument("--hours", type=positive_hours, default=REFERENCE_HOURS, metavar="H",
                   help=f"daily exposure time in hours for A(8) and the exposure VDV (default {REFERENCE_HOURS:g})")
    p.add_argument("--json", metavar="OUT", help="write every design's numbers as JSON ({\"designs\": [...]}, SI units, "
                                                 "each design as simulate --json writes it)")
    p.add_argument("--plots", metavar="DIR", help="write overlaid figures: transmissibility with W_d (W_k with "
                                                  "--model vertical), PSDs, force characteristics")
    p.add_argument("--format", default="png", help="figure format for --plots: png, svg or pdf (default png)")
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import comparison, lab, plots
    check_timestep(args)
    model = seat_model_from(args)
    if model.name != "horizontal":
        return run_model(args, model)
    loaded = comparison.read_designs(args.files)  # every file is read and checked before anything runs
    excitation = excitation_from(args)
    if args.plots:
        plots.check_format(args.format)  # the folder is made only once every design has run
    designs = comparison.run_designs(args.files, loaded, excitation, args.timestep, args.hours)
    if "read" in excitation.source:
        print(excitation.source["read"])
    for note in excitation.source.get("notes", []):
        print(f"note: {note}")
    print(f"excitation    {excitation.source.get('kind')}, {excitation.duration:g} s at {excitation.sample_rate:g} Hz")
    for line in comparison.table_lines(designs, args.hours):
        print(line)
    if args.plots:
        loops = lab.friction_loops([d.loaded.parameters for d in designs], args.timestep)  # (the figure draws them)
        written = plots.design_comparison_figures([d.result for d in designs], [d.label for d in designs],
                                                  args.plots, fmt=args.format, friction_loops=loops)
        print(f"figures       {len(written)} written to {args.plots}")
    if args.json:
        files.write_json(args.json, comparison.to_dict(designs, excitation, args.timestep, args.hours))
        print(f"written       {args.json}")
    return 0


def run_model(args, model) -> int:
    """`compare --model vertical`: the designs by the criteria every seat model has, their
    engineering figures and their exposure for --hours (`comparison.model_designs`)."""
    from .. import comparison, plots
    if args.plots:
        plots.check_format(args.format)  # the folder is made only once every design has run
    if args.json:
        files.check_output_file(args.json)
    excitation = excitation_from(args)
    runs = []
    designs = comparison.model_designs(args.files, model, excitation, args.timestep, args.hours, runs=runs)
    print(f"excitation    {excitation.source.get('kind')}, {excitation.duration:g} s at {excitation.sample_rate:g} Hz"
          + (f"; occupant {model.occupant}" if model.occupant else ""))
    for line in comparison.model_table_lines(designs, model, args.hours):
        print(line)
    if args.plots:  # the vertical seat has no friction loop on a rig of its own (docs/model.md §17)
        written = plots.design_comparison_figures([r.result for r in runs], [d["label"] for d in designs],
                                                  args.plots, fmt=args.format, friction_loops=None)
        print(f"figures       {len(written)} written to {args.plots}")
    if args.json:
        files.write_json(args.json, {"model": model.describe(), "designs": designs,
                                     "excitation": excitation.describe(), "timestep": args.timestep,
                                     "hours": args.hours})
        print(f"written       {args.json}")
    return 0
