"""`seatrig simulate` and `seatrig parameters`."""

from __future__ import annotations

from .. import files
from ..engineering import engineering_figures, format_engineering
from ..errors import SeatrigError
from ..parameters import Parameters
from ..simulation import simulate
from ..exposure import exposure_of
from .assess import table_lines, verdict_lines
from .common import add_model_options, check_timestep, excitation_from, parameters_from, seat_line, seat_model_from


def register(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one design and print TFE, travel and weighted RMS",
                       description="Simulate the seat rig on the default excitation or a CSV and print "
                                   "TFE, suspension travel, weighted RMS and VDV of seat and floor.")
    add_model_options(p)
    p.add_argument("--cases", metavar="FILE.toml",
                   help="simulate every load case of a TOML file (operators and floors; schema in seatrig.cases) "
                        "instead of one; --set applies to every case before its own body values")
    p.add_argument("--json", metavar="FILE", help="write the result summary (tfe, travel in m, every parameter, "
                                                "the exposure and the engineering figures) as JSON")
    p.add_argument("--csv", metavar="FILE", help="write the time histories as CSV")
    p.add_argument("--plots", metavar="DIR", help="write response figures (time histories, PSDs, transmissibility; "
                                                  "W_d, or W_k with --model vertical)")
    p.add_argument("--format", default="png", help="figure format for --plots: png, svg or pdf (default png)")
    p.set_defaults(func=run)

    q = sub.add_parser("parameters", help="list every parameter with its nominal value, unit and source",
                       description="List the model parameters (names usable with --set and in a "
                                   "--parameters FILE.toml).")
    q.add_argument("--toml", nargs="?", const="-", metavar="FILE.toml",
                   help="write the full nominal set as a documented parameters file (to FILE.toml, or to "
                        "the standard output without a name): a template for --parameters")
    q.set_defaults(func=list_parameters)


def check_outputs(args) -> None:
    """Every output of the run can be written: checked before anything is simulated or written
    (a refused --csv must not leave the --json written before it); nothing is created."""
    for target in (args.json, getattr(args, "csv", None)):
        if target:
            files.check_output_file(target)
    if getattr(args, "plots", None):
        from .. import plots  # the format too
        plots.check_output(args.plots, args.format)


def run(args) -> int:
    check_timestep(args)
    model = seat_model_from(args)
    parameters = parameters_from(args)
    if args.cases:
        if model.name != "horizontal":
            raise SeatrigError(f"--cases takes the horizontal seat's load cases: not with --model {model.name}")
        return run_cases(args, parameters)
    if args.csv and model.name != "horizontal":
        raise SeatrigError(f"--csv writes the horizontal seat's records: not with --model {model.name} "
                           "(use --json and --plots, or 'seatrig seat-test' for the vertical seat's records)")
    excitation = excitation_from(args)
    check_outputs(args)
    run = model.simulate(parameters, excitation, args.timestep)
    s = {"model": model.describe(), **run.summary()}
    if "read" in excitation.source:
        print(excitation.source["read"])
    for note in excitation.source.get("notes", []):
        print(f"note: {note}")
    print(f"design        {', '.join(f'{k}={v:.4g}' for k, v in parameters.design.items())}")
    print(seat_line(parameters, args))
    return SUMMARIES[model.name](args, model, run, excitation, s)


def _vertical_summary(args, model, run, excitation, s) -> int:
    """The vertical seat's criteria (docs/model.md §17-§18)."""
    print(f"model         vertical, occupant {run.result.occupant.name}")
    s["criterion"] = run.criterion
    s["vdv_ratio"] = run.vdv_ratio
    s["engineering"] = model.engineering(run.result.parameters.to_dict())  # with the occupant's preload
    print(f"engineering   {format_engineering(s['engineering'])}")
    print(f"excitation    {excitation.source.get('kind')}, {excitation.duration:g} s at {excitation.sample_rate:g} Hz "
          "(the platform's vertical motion)")
    print(f"SEAT          {s['seat_percent']:.2f} %   (100 x W_k-weighted RMS seat / platform, ISO 10326-1; "
          f"criterion SEAT/100 = {run.criterion:.4f})")
    print(f"travel s_tx   {s['travel'] * 1e3:.2f} mm   (max |u| {s['max_deflection'] * 1e3:.2f} mm, "
          f"buffer contact: {'yes' if s['buffer_contact'] else 'no'})")
    print(f"VDV ratio     {run.vdv_ratio:.4f}   (W_k-weighted VDV seat / platform)")
    s["exposure"] = exposure_of(run.result)  # ISO 2631-1 exposure of the z axis, platform and seat, 8 h
    for line in table_lines(s["exposure"]) + verdict_lines(s["exposure"]):
        print(line)
    if args.json:
        files.write_json(args.json, s)
    _figures(args, run.result)
    return 0


def _figures(args, result) -> None:
    """--plots: the response figures of the run (either seat model's: `plots.response_figures`)."""
    if args.plots:
        from .. import plots
        written = plots.response_figures(result, args.plots, fmt=args.format)
        print(f"figures       {len(written)} written to {args.plots}")


def _horizontal_summary(args, model, run, excitation, s) -> int:
    result, parameters = run.result, run.result.parameters
    s["engineering"] = engineering_figures(parameters)  # what the design variables stand for
    print(f"engineering   {format_engineering(s['engineering'])}")
    print(f"excitation    {excitation.source.get('kind')}, {excitation.duration:g} s at {excitation.sample_rate:g} Hz")
    print(f"TFE           {s['tfe']:.4f}   (W_d-weighted seat / floor RMS)")
    print(f"travel s_tx   {s['travel'] * 1e3:.2f} mm   (max |u| {s['max_deflection'] * 1e3:.2f} mm, "
          f"buffer contact: {'yes' if s['buffer_contact'] else 'no'})")
    print(f"a_w seat      {s['seat_weighted_rms']:.4f} m/s^2   floor {s['floor_weighted_rms']:.4f} m/s^2")
    print(f"VDV seat      {s['seat_vdv']:.4f} m/s^1.75   floor {s['floor_vdv']:.4f} m/s^1.75   ratio {s['vdv_ratio']:.4f}")
    s["exposure"] = exposure_of(result)  # ISO 2631-1 exposure of floor and seat frame, 8 h
    for line in table_lines(s["exposure"]) + verdict_lines(s["exposure"]):
        print(line)
    if args.json:
        files.write_json(args.json, s)
    if args.csv:
        result.to_csv(args.csv)
    _figures(args, result)
    return 0


#: What `simulate` prints (and writes with --json) for each model.
SUMMARIES = {"horizontal": _horizontal_summary, "vertical": _vertical_summary}


def list_parameters(args) -> int:
    p = Parameters.nominal()
    if getattr(args, "toml", None):
        from ..parameter_files import template
        if args.toml == "-":
            print(template(p), end="")
        else:  # (a folder, FIFO or device there is refused in one line, never replaced)
            files.write_text(args.toml, template(p))
            print(f"written       {args.toml}")
        return 0
    for name in Parameters.names():
        d = Parameters.describe(name)
        # the descriptions of the design variables say so themselves
        print(f"{name:22s} {str(getattr(p, name)):>12s} {d['unit']:10s} {d['description']} [{d['source']}; {d['rule']}]")
    return 0


def run_cases(args, parameters) -> int:
    from ..cases import load_cases
    if args.excitation or args.csv or args.plots:
        raise SeatrigError("--cases gives each case its own excitation: --excitation, --csv and --plots do not apply")
    check_outputs(args)
    rows = []
    print(f"{'case':24s} {'TFE':>7s} {'travel mm':>10s} {'a_w seat':>9s} {'buffer':>6s}")
    for case in load_cases(args.cases, parameters):
        result = simulate(case.parameters, case.excitation, timestep=args.timestep)
        s = result.summary()
        s["exposure"] = exposure_of(result)  # as for one design: floor and seat frame, 8 h
        s["engineering"] = engineering_figures(case.parameters)  # the case's own body sets k_f
        rows.append({"case": case.name, "weight": case.weight, **s})
        print(f"{case.name[:24]:24s} {s['tfe']:7.4f} {s['travel'] * 1e3:10.2f} {s['seat_weighted_rms']:9.4f} "
              f"{'yes' if s['buffer_contact'] else 'no':>6s}")
    for row in rows:  # after the summary table, so that it stays one table
        print(f"\nexposure of case '{row['case']}'")
        print(f"engineering   {format_engineering(row['engineering'])}")
        for line in table_lines(row["exposure"]) + verdict_lines(row["exposure"]):
            print(line)
    if args.json:
        files.write_json(args.json, {"cases": rows, "worst_tfe": max(r["tfe"] for r in rows),
                                     "worst_travel": max(r["travel"] for r in rows)})
    return 0
