"""Options shared by several sub-commands, and their conversion to API objects."""

from __future__ import annotations

import argparse

from ..errors import SeatrigError
from ..excitation import Excitation, default_excitation, load_csv, parse_column_choice, parse_unit_choice
from ..parameters import Parameters
from ..simulation import DEFAULT_TIMESTEP_S


MODEL_HELP = ("the seat model: horizontal (default: the paper's fore-aft seat, criterion TFE, W_d) or vertical "
              "(docs/model.md §17: criterion SEAT/100, the W_k-weighted RMS seat/platform, design variables "
              "spring_rate, d_o, delta_f; --occupant picks who sits on it)")
OCCUPANT_HELP = "with --model vertical: who sits on the seat: rigid75, giacomin (default), wei_griffin"


def add_seat_model_options(parser: argparse.ArgumentParser, models: tuple[str, ...] | None = None) -> None:
    """--model and --occupant (`seatrig.seat_models`); `models`: those the command takes
    (default all, `seat_models.MODEL_NAMES`): another is refused in one line by `seat_model_from`."""
    parser.add_argument("--model", default="horizontal", metavar="NAME", help=MODEL_HELP)
    parser.add_argument("--occupant", default=None, metavar="NAME", help=OCCUPANT_HELP)
    parser.set_defaults(seat_models_taken=models)


def seat_model_from(args):
    """The `SeatModel` of --model and --occupant: a one-line SeatrigError for an unknown
    model or occupant, and for a model the command does not take (`add_seat_model_options`)."""
    from ..seat_models import MODEL_NAMES, seat_model
    name = getattr(args, "model", "horizontal")
    taken = getattr(args, "seat_models_taken", None) or MODEL_NAMES
    if name in MODEL_NAMES and name not in taken:
        command = getattr(args, "command", None) or "this command"
        raise SeatrigError(f"seatrig {command} does not take --model {name} (yet): allowed is "
                           f"{' or '.join(f'--model {m}' for m in taken)}")
    return seat_model(name, getattr(args, "occupant", None))


def add_model_options(parser: argparse.ArgumentParser, models: tuple[str, ...] | None = None) -> None:
    """--model/--occupant (`models`: those the command takes), --excitation and its CSV
    options, --parameters, --set and --timestep."""
    add_seat_model_options(parser, models)
    parser.add_argument("--excitation", metavar="FILE.csv",
                        help="floor motion: CSV with a header row t and any of x (m), v (m/s), a (m/s^2); "
                             "default: 60 s of 0.5-10 Hz noise, 1 m/s^2 RMS, fixed seed (docs/model.md §8)")
    add_csv_options(parser)
    add_parameters_option(parser)
    parser.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="settings",
                        help="change a parameter by its docs/model.md name (SI units), e.g. --set d_s=1.6e-3 "
                             "--set delta_f=0.5; repeatable, applies after --parameters. 'seatrig parameters' "
                             "lists them all")
    parser.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S, metavar="S",
                        help=f"simulation step in s (default {DEFAULT_TIMESTEP_S:g})")


def add_csv_options(parser: argparse.ArgumentParser) -> None:
    """--columns and --units: how to read a data logger's CSV (seatrig.excitation.read_record)."""
    parser.add_argument("--columns", metavar="t=NAME,a=NAME",
                        help="pick CSV columns by their header name, e.g. --columns 't=Time [s],a=Acc X [g]' "
                             "(quantities t, x, v, a; default: the columns named t, x, v, a)")
    parser.add_argument("--units", metavar="a=g",
                        help="units of CSV columns when the header does not give them, e.g. --units a=g "
                             "(g = 9.80665 m/s^2; t: s, ms; x: m, mm; v: m/s, mm/s; a: m/s^2, mm/s^2, g)")


def csv_choices_from(args) -> tuple[dict, dict]:
    """(columns, units) of --columns and --units, checked."""
    return parse_column_choice(getattr(args, "columns", None)), parse_unit_choice(getattr(args, "units", None))


def add_parameters_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--parameters", metavar="FILE",
                        help="a parameters file (.toml): any subset of the parameters by name, SI units (template: "
                             "'seatrig parameters --toml'; 'seatrig identify' writes one); or a result JSON: "
                             "simulate --json's, optimize's result.json or a Pareto point's points/NN/result.json "
                             "(its every parameter where it records them, else its design on the paper's seat); "
                             "--set applies on top")


QUIET_HELP = ("no progress on stderr (shown as a status line on a terminal; off a terminal, output to a file or "
              "a pipe, as a plain line every 5 s, or every SEATRIG_PROGRESS_INTERVAL seconds, and at each phase)")


def add_quiet_option(parser: argparse.ArgumentParser) -> None:
    """-q/--quiet after the command name too (`seatrig optimize ... --quiet`); the same as
    `seatrig --quiet optimize ...` (SUPPRESS: the global option's value is not overwritten)."""
    parser.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS, help=QUIET_HELP)


def quiet(args) -> bool:
    """Whether --quiet was given, before or after the command name."""
    return bool(getattr(args, "quiet", False))


def parameters_from(args) -> Parameters:
    """The nominal seat, or the seat of --parameters FILE (a parameters file or a result JSON,
    `parameter_files.read_any`), then each --set."""
    return parameters_and_sources(args)[0]


def parameters_and_sources(args) -> tuple[Parameters, dict[str, str]]:
    """`parameters_from(args)` and where each parameter the user stated came from:
    {name: "FILE" or "--set"} (a name absent from it is the paper's value); the seat of
    --model (`SeatModel.parameters_from`: the horizontal seat's `Parameters`, the vertical
    seat's `VerticalParameters`)."""
    return seat_model_from(args).parameters_from(getattr(args, "parameters", None), args.settings)


def seat_line(p: Parameters, args=None, label: str = "seat") -> str:
    """One line naming the seat a command runs and every parameter that differs from the paper's,
    with where they came from (--parameters FILE, --set)."""
    if not hasattr(p, "describe_differences"):  # the vertical seat
        differing = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in p.differences().items())
        if not differing:
            return f"{label:14s}the vertical seat of docs/model.md §17"
        return f"{label:14s}your vertical seat: {differing}; the rest is docs/model.md §17's"
    differing = p.describe_differences()
    if not differing:
        return f"{label:14s}the paper's seat (docs/model.md §2-§7)"
    sources = []
    if args is not None and getattr(args, "parameters", None):
        sources.append(str(args.parameters))
    if args is not None and getattr(args, "settings", None):
        sources.append("--set")
    origin = f" ({', '.join(sources)})" if sources else ""
    return f"{label:14s}your seat{origin}: {differing}; the rest is the paper's"


def excitation_from(args) -> Excitation:
    rate = 1.0 / args.timestep
    columns, units = csv_choices_from(args)
    if args.excitation:
        return load_csv(args.excitation, sample_rate=rate, columns=columns, units=units)
    if columns or units:
        raise SeatrigError("--columns and --units describe an --excitation CSV file: give the file too")
    return default_excitation(sample_rate=rate)


def whole_number(minimum: int, why: str = ""):
    """An argparse type: a whole number >= `minimum` (`why` explains the minimum)."""
    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}{f' ({why})' if why else ''}")
        return value
    return convert


positive_int = whole_number(1)


def finite_float(text: str) -> float:
    import math
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} must be finite")
    return value


def check_timestep(args) -> None:
    """--timestep must give a sample rate the W_d weighting accepts (above 400 Hz)."""
    from ..optimisation.settings import check_timestep as check
    check(args.timestep, "--timestep")
