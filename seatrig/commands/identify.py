"""`seatrig identify`: the suspension's parameters fitted to laboratory records."""

from __future__ import annotations

import math

from .. import files, parameter_files
from ..errors import SeatrigError
from ..parameters import Parameters
from ..simulation import DEFAULT_TIMESTEP_S
from .common import (add_parameters_option, add_quiet_option, check_timestep, parameters_and_sources, positive_int,
                     quiet, whole_number)

RECORD_HELP = ("CSV with a header row t (s), u (m, imposed deflection of the seat frame against the floor), "
               "F (N, measured force on the frame, positive resisting +u); '# mounted: ...' names the parts "
               "in the test; loggers' files (a preamble, units in the header as 'Weg [mm]', 'Kraft [kN]', "
               "semicolons with decimal commas) are read too, see --columns and --units")


def register(sub) -> None:
    p = sub.add_parser("identify", help="fit the suspension's parameters to laboratory records",
                       description="Fit the model's own force laws, replayed over the measured motion, to "
                                   "laboratory records of the suspension (the paper's Fig. 5 tests; "
                                   "'seatrig lab --records DIR' writes simulated ones) by least squares on the "
                                   "force. Writes DIR/identified.toml (a parameters file for --parameters), "
                                   "DIR/identify.json (estimates, standard errors, what the records do not "
                                   "determine) and a measured-vs-fitted figure. " + RECORD_HELP + ".")
    p.add_argument("--spring", metavar="FILE.csv", nargs="+", action="extend", default=[],
                   help="force-deflection records (default: the whole suspension mounted): spring rate, "
                        "d_s for the given coil geometry, buffer free travel and stiffness when reached")
    p.add_argument("--damper", metavar="FILE.csv", nargs="+", action="extend", default=[],
                   help="records of the damper alone (sines at several amplitudes or frequencies): d_o, l_o")
    p.add_argument("--friction", metavar="FILE.csv", nargs="+", action="extend", default=[],
                   help="friction loop records (default: the whole suspension mounted): F_fs, k_f, beta_f, "
                        "gamma_f, breakaway and sliding forces")
    p.add_argument("--columns", metavar="t=NAME,u=NAME,F=NAME",
                   help="pick the columns of the --spring/--damper/--friction records by their header name, e.g. "
                        "--columns t=Zeit,u=Weg,F=Kraft (default: the columns named t, u, F)")
    p.add_argument("--units", metavar="u=mm,F=kN",
                   help="units of those records' columns when the header does not give them (t: s, ms; u: m, mm; "
                        "F: N, kN)")
    p.add_argument("--floor", metavar="FLOOR.csv",
                   help="seated test, floor motion: CSV t and any of x (m), v (m/s), a (m/s^2) as for --excitation")
    p.add_argument("--seat", metavar="SEAT.csv",
                   help="seated test, the seat frame's measured acceleration: CSV t, a (m/s^2), sampled with --floor")
    p.add_argument("--fit", metavar="NAME,NAME,...",
                   help="with --floor/--seat: the parameters to fit (docs/model.md §2's body parameters, and suspension "
                        "ones if wanted), e.g. m2,k12,c12; bounds: the given value /4 to x4, log-scaled")
    p.add_argument("--check-floor", metavar="FLOOR.csv", help="a second seated record (not fitted) for the predictive check")
    p.add_argument("--check-seat", metavar="SEAT.csv", help="the seat acceleration of --check-floor's test")
    p.add_argument("--budget", type=positive_int, default=240, metavar="N",
                   help="CMA-ES evaluations for the body fit (default 240)")
    p.add_argument("--seed", type=whole_number(0), default=0, metavar="S", help="random seed of the body fit (default 0)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=whole_number(1, "at least 1 worker process"), default=None, metavar="N",
                        help="worker processes for the body fit (default: one per core)")
    engine.add_argument("--scheduler", metavar="ADDRESS", help="run the body fit's simulations on a Dask cluster")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted body fit in --out from its journal (same records and options)")
    p.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S, metavar="S",
                   help=f"simulation step of the body fit in s (default {DEFAULT_TIMESTEP_S:g})")
    add_parameters_option(p)
    p.add_argument("--paper-body", action="store_true",
                   help="the body parameters not given and not fitted are the paper's (docs/model.md §2): without "
                        "it, a friction fit (k_f includes the masses) and a body fit refuse to rest on unstated ones")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="settings",
                   help="the given parameters the fit starts from and keeps (coil geometry, piston areas, "
                        "oil, v_s, delta_f ...), after --parameters; repeatable")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for identified.toml, identify.json and the figure")
    p.add_argument("--format", default="png", help="figure format: png, svg or pdf (default png)")
    add_quiet_option(p)
    p.set_defaults(func=run)


#: What the friction's k_f = a_f (m1 + m2 + m3) + b_f depends on: the masses on the suspension.
MASSES = ("m1", "m2", "m3")


def _check_body(needed, sources: dict, args, refusal: str) -> str | None:
    """Refuse (SeatrigError `refusal`) a fit that rests on `needed` when the user stated none of
    them (--parameters, --set) and did not say --paper-body: the body is then unstated, not
    chosen. Where some are stated, the note naming those that are the paper's (None: none)."""
    paper = [n for n in needed if n not in sources]
    if len(paper) == len(needed) and not args.paper_body:
        raise SeatrigError(refusal)
    return f"{', '.join(paper)} {'is' if len(paper) == 1 else 'are'} the paper's" if paper else None


def run(args) -> int:
    from .stopping import stopping_cleanly
    # a Ctrl-C in the body fit says where its journal is and how to resume, as optimize does
    return stopping_cleanly(_run, args, "identify", holds=lambda folder: (folder / "journal.jsonl").is_file())


def _run(args) -> int:
    from pathlib import Path

    from .. import plots
    from ..excitation import LAB_RECORD, parse_column_choice, parse_unit_choice
    from ..identification import fit_suspension, read_record
    from ..identification.body import BODY_PARAMETERS
    from ..identification.suspension import summary

    base, sources = parameters_and_sources(args)
    given = [(kind, path) for kind in ("spring", "damper", "friction") for path in getattr(args, kind)]
    seated = bool(args.floor or args.seat or args.fit)
    if seated and not (args.floor and args.seat and args.fit):
        raise SeatrigError("a body fit needs --floor FLOOR.csv, --seat SEAT.csv and --fit NAME,... together")
    if bool(args.check_floor) != bool(args.check_seat):
        raise SeatrigError("the predictive check needs both --check-floor and --check-seat")
    if args.check_floor and not seated:
        raise SeatrigError("--check-floor/--check-seat check a body fit: give --floor, --seat and --fit as well")
    if not given and not seated:
        raise SeatrigError("seatrig identify needs records: give --spring, --damper and/or --friction FILE.csv, "
                           "or --floor, --seat and --fit")
    check_timestep(args)
    columns, units = parse_column_choice(args.columns, LAB_RECORD), parse_unit_choice(args.units, LAB_RECORD)
    if (columns or units) and not given:
        raise SeatrigError("--columns and --units are for the laboratory records: give --spring, --damper "
                           "and/or --friction FILE.csv too")
    fmt = plots.check_format(args.format)
    names = _fit_names(args.fit) if seated else []
    # What is fitted must not silently rest on the paper's body: the friction's k_f includes the
    # masses on the suspension, and a body fit rests on every body parameter it does not fit.
    body_notes = []
    if args.friction:
        note = _check_body(MASSES, sources, args,
                           "the friction's k_f = a_f (m1 + m2 + m3) + b_f depends on the masses on the suspension, "
                           "and none of m1, m2, m3 is given: state your seat's and operator's masses with "
                           "--parameters FILE.toml or --set, or add --paper-body for the paper's "
                           "(m1 15.1, m2 53.4, m3 13.2 kg)")
        if note:
            body_notes.append(f"{note} in k_f = a_f (m1 + m2 + m3) + b_f (state them to use your own)")
    if seated:
        needed = [n for n in BODY_PARAMETERS if n not in names]
        note = _check_body(needed, sources, args,
                           f"the body fit rests on the body parameters it does not fit ({', '.join(needed)}), and "
                           "none of them is given: state them with --parameters FILE.toml or --set (or fit them "
                           "too), or add --paper-body for the paper's (docs/model.md §2)") if needed else None
        if note:
            body_notes.append(f"{note} in the body fit (state them to use your own)")
    records = [read_record(path, kind, columns, units) for kind, path in given]
    seated_records = _seated_records(args, base, names) if seated else None  # read and checked before any fit
    for record in records:
        print(record.taken)
        for note in record.notes:
            print(f"note: {note}")
    for note in body_notes:
        print(f"note: {note}")
    out = Path(args.out)
    identified: dict[str, str] = {}  # name -> note of every identified parameter
    seat = base
    written = []
    if records:
        fit = fit_suspension(records, base)  # (nothing is written before the fit succeeds)
        data = summary(fit)
        _, errors, _ = fit.figures()
        found = fit.identified_parameters()
        for name in found:
            se = errors.get(name)
            identified[name] = f"identified, standard error {se:.3g}" if se is not None else "identified"
        seat = base.replace(**found)
        plots.check_output(out, fmt)
        figure = plots.identification_figure(fit, out / f"identify_fit.{fmt}")
        data["parameters_file"] = str(out / "identified.toml")
        data["figure"] = str(figure)
        _print(data, fit)
        written += [figure]
    if seated:
        plots.check_output(out, fmt)
        body = _fit_body(args, seat, seated_records, names, out)
        for name, value in body["values"].items():
            prof = body["profile"][name]
            identified[name] = ("identified from the seated test" + ("" if prof["determined"] else ", POORLY DETERMINED")
                                + f"; objective +{prof['relative_rise'] * 100:.3g} % at x{math.exp(0.1):.3g}")
        seat = seat.replace(**body["values"])
    provenance = _provenance(identified, sources, args.paper_body)
    notes = {name: identified.get(name, provenance[name]) for name in Parameters.names()}
    header = ["seatrig identify: the seat with its identified parameters (every parameter, SI units)",
              "each line says where its value comes from: identified, given (--parameters FILE, --set) or "
              "the paper's (docs/model.md)"]
    if records:
        header += ["records: " + ", ".join(f"--{kind} {path}" for kind, path in given),
                   f"force residual RMS {fit.residual_rms:.3g} N; not determined (given values apply): "
                   + (", ".join(sorted(data["not_determined"])) or "none")]
    if seated:
        header.append(f"seated test: --floor {args.floor} --seat {args.seat}, fitted {', '.join(body['names'])}, "
                      f"transmissibility mismatch {body['objective']:.3g}")
    _print_provenance(provenance)
    files.write_text(out / "identified.toml", parameter_files.to_toml(seat.to_dict(), header + [""], notes))
    written.append(out / "identified.toml")
    if records:
        data["parameter_sources"] = provenance
        files.write_json(out / "identify.json", data)
        written.append(out / "identify.json")
    if seated:
        body["parameter_sources"] = provenance
        files.write_json(out / "identify_body.json", body)
        written.append(out / "identify_body.json")
    print(f"written       {', '.join(str(w) for w in written)}")
    return 0


def _provenance(identified: dict, sources: dict, paper_body: bool) -> dict[str, str]:
    """Where each parameter's value comes from: 'identified', 'given in FILE', 'given by --set'
    or 'the paper's' (with --paper-body said so for the body's parameters)."""
    from ..identification.body import BODY_PARAMETERS
    out = {}
    for name in Parameters.names():
        if name in identified:
            out[name] = "identified"
        elif name in sources:
            out[name] = "given by --set" if sources[name] == "--set" else f"given in {sources[name]}"
        elif paper_body and name in BODY_PARAMETERS:
            out[name] = "the paper's (--paper-body)"
        else:
            out[name] = "the paper's"
    return out


def _print_provenance(provenance: dict) -> None:
    groups: dict[str, list[str]] = {}
    for name, source in provenance.items():
        groups.setdefault(source, []).append(name)
    parts = []
    for source, names in sorted(groups.items(), key=lambda kv: (not kv[0].startswith("identified"),
                                                               kv[0].startswith("the paper's"), kv[0])):
        parts.append(f"{source}: {', '.join(names)}" if not source.startswith("the paper's") or len(names) <= 6
                     else f"{source}: the {len(names)} others")
    print(f"parameters    {'; '.join(parts)} (identified.toml says it for each)")


def _fit_names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in Parameters.names()]
    if unknown:
        raise SeatrigError(f"--fit {unknown[0]!r} is not a parameter: allowed are {', '.join(Parameters.names())}")
    if not names or len(set(names)) != len(names):
        raise SeatrigError("--fit needs one or more different parameter names, e.g. --fit m2,k12,c12")
    return names


def _seated_records(args, base: Parameters, names: list[str]):
    """The seated tests' (floor, seat acceleration) pairs, read and checked (sampling, coherence,
    bounds of the fitted names) before anything is written."""
    from ..excitation import load_csv
    from ..identification.body import default_bounds, measured_target
    rate = 1.0 / args.timestep
    pairs = [(args.floor, args.seat)] + ([(args.check_floor, args.check_seat)] if args.check_floor else [])
    out = []
    for floor_path, seat_path in pairs:
        floor = load_csv(floor_path, sample_rate=rate)
        seat = load_csv(seat_path, sample_rate=rate)
        if seat.n != floor.n:
            raise SeatrigError(f"{seat_path} has {seat.n} samples at {rate:g} Hz and {floor_path} {floor.n}: "
                               "the seat and floor records of a test must be sampled together")
        measured_target(floor, seat.a)  # refuses records too short or not coherent enough
        out.append((floor, seat.a))
    default_bounds(base, names)
    return out


def _fit_body(args, base, seated_records, names, out) -> dict:
    from .. import executors
    from ..identification.body import fit_body, predictive_check
    from ..progress import Progress
    engine = executors.dask(args.scheduler) if args.scheduler else executors.local(args.workers)
    (floor, seat), *check = seated_records
    bar = Progress(unit="evaluations", label="body fit", quiet=quiet(args))

    def progress(info: dict) -> None:
        bar.show(info["evaluations"], info["budget"],
                 f"gen {info['generation']}  best mismatch {info['best']:.3g}  {bar.elapsed:.0f} s")

    with engine:
        try:
            body = fit_body(base, floor, seat, names, out, engine=engine, budget=args.budget, seed=args.seed,
                            resume=args.resume, timestep=args.timestep, progress=progress)
        finally:
            bar.finish()
    fitted = base.replace(**body["values"])
    body["fit_check"] = predictive_check(fitted, floor, seat, args.timestep)
    if check:
        body["predictive_check"] = predictive_check(fitted, check[0][0], check[0][1], args.timestep)
    for name, value in body["values"].items():
        prof = body["profile"][name]
        flag = "" if prof["determined"] else "  POORLY DETERMINED" + (
            " (at its bound)" if prof["at_bound"] else "" if prof["at_minimum"]
            else " (the search stopped short of the minimum: raise --budget)")
        print(f"{name:14s}{value:.5g} {Parameters.describe(name)['unit']}   objective +{prof['relative_rise'] * 100:.3g} % "
              f"at x{math.exp(-0.1):.3g}/x{math.exp(0.1):.3g}{flag}")
    print(f"body fit      mismatch {body['objective']:.3g} over {body['band_frequencies']} frequencies "
          f"{body['band_hz'][0]:.3g}-{body['band_hz'][1]:.3g} Hz, {body['evaluations']} evaluations "
          f"({body['reused_from_journal']} from the journal)")
    c = body["fit_check"]
    print(f"fit record    TFE measured {c['tfe_measured']:.4f}, fitted model {c['tfe_predicted']:.4f}")
    if check:
        c = body["predictive_check"]
        print(f"check record  TFE measured {c['tfe_measured']:.4f}, predicted {c['tfe_predicted']:.4f} "
              f"({c['tfe_error'] * 100:+.2f} %)")
    return body


def _print(data: dict, fit) -> None:
    se = data["standard_errors"]

    def line(label, key, scale=1.0, unit=""):
        value = data.get(key)
        if value is None:
            if key in data["not_determined"]:
                print(f"{label:14s}not determined: {data['not_determined'][key]}")
            return
        err = se.get(key)
        print(f"{label:14s}{value * scale:.5g} {unit}" + (f" +/- {err * scale:.2g}" if err is not None else ""))

    line("spring rate", "spring_rate", 1, "N/m")
    line("d_s", "d_s", 1e3, "mm")
    line("q_C", "q_C", 1e3, "mm")
    line("k_b1", "k_b1", 1, "N/m")
    line("k_b3", "k_b3", 1, "N/m^3")
    line("d_o", "d_o", 1e3, "mm")
    line("l_o", "l_o", 1e3, "mm")
    if data["damper_force"]:
        print("damper force  " + ", ".join(f"{v:+g} m/s: {f:.1f} N" for v, f in data["damper_force"])
              + (f" (beyond the measured velocities: {', '.join(f'{v:+g}' for v in data['damper_force_extrapolated'])})"
                 if data["damper_force_extrapolated"] else ""))
    line("F_fs", "F_fs", 1, "N")
    line("k_f", "k_f", 1, "N/m")
    line("beta_f", "beta_f", 1, "1/m")
    line("gamma_f", "gamma_f", 1, "1/m")
    line("breakaway", "breakaway_force", 1, "N")
    line("sliding", "sliding_force", 1, "N")
    if "delta_f" in data["not_determined"]:
        print(f"{'delta_f':14s}{data['not_determined']['delta_f']}")
    print(f"residual RMS  {data['residual_rms']:.3g} N over {fit.details['samples']} samples")
