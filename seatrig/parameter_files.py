"""Parameters files: a TOML file of any subset of the model parameters, by their docs/model.md
names, in SI units, read on top of a base (the nominal seat) and validated like `--set`.

    # my seat (SI units)
    d_s = 1.6e-3        # m, spring wire diameter
    F_fs = 120.0        # N, static friction force
    breakaway_sign = "active_force"

Only top-level `name = value` pairs are allowed: a number for a numeric parameter, a string
for an option, true/false for a switch. Unknown names, tables and values out of range are
refused in one line that names the file, the parameter and what is allowed. Python's
`tomllib` reads; the writer here emits the same flat form (no third-party TOML writer).

`load_any` (what every `--parameters` and `seatrig compare` read) also takes a seatrig result
JSON: its `parameters` (every parameter, as `simulate --json` writes them) when it has them,
else its `design` (the design variables of `optimize`'s result.json or a Pareto point's
points/NN/result.json) on the paper's seat; `read_any` says which.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from pathlib import Path
from typing import Any, Iterable, Mapping

from . import files
from .errors import SeatrigError, shown
from .parameters import DESIGN_VARIABLES, Parameters


def read_values(path: str | Path, parameters_class=None) -> dict[str, Any]:
    """The `name: value` pairs of a parameters file, each checked for its name and type
    (names and types of `parameters_class`: default `Parameters`, the horizontal seat)."""
    cls = parameters_class or Parameters
    path = Path(path)
    text = files.read_input_text(path, "parameters file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SeatrigError(f"parameters file {path} is not valid TOML: {exc}") from None
    names = cls.names()
    for name, value in data.items():
        if name not in names:
            what = "table" if isinstance(value, dict) else cls.KIND
            raise SeatrigError(f"parameters file {path}: unknown {what} {name!r}: allowed are top-level "
                               f"NAME = VALUE lines with the names {', '.join(names)}")
    return _typed(data, f"parameters file {path}", "(a quoted string)", cls)


def _typed(data: Mapping[str, Any], where: str, string_note: str = "", parameters_class=None) -> dict[str, Any]:
    """`data` (known parameter names) with each value checked for its field's type: a bool
    for a switch, a string for an option, a number (made a float) for the rest."""
    cls = parameters_class or Parameters
    nominal = cls.nominal()
    values: dict[str, Any] = {}
    for name, value in data.items():
        current = getattr(nominal, name)
        if isinstance(current, bool):
            if not isinstance(value, bool):
                raise SeatrigError(f"{where}: {name} = {shown(value)} is not allowed: must be true or false")
        elif isinstance(current, str):
            if not isinstance(value, str):
                raise SeatrigError(f"{where}: {name} = {shown(value)} is not allowed: must be one of "
                                   f"{', '.join(repr(c) for c in cls.option_choices.get(name, ()))} {string_note}".rstrip())
        else:
            described = cls.describe(name)
            allowed = f"must be a number in {described['unit']} ({described['rule']})"
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SeatrigError(f"{where}: {name} = {shown(value)} is not allowed: {allowed}")
            try:
                value = float(value)
            except OverflowError:  # TOML integers have no size limit; floats stop near 1.8e308
                raise SeatrigError(f"{where}: {name} = {shown(value)} is not allowed: it is beyond "
                                   f"the largest number (about 1.8e308); {allowed}") from None
        values[name] = value
    return values


def load_file(path: str | Path, parameters_class=None):
    """The seat of the parameters file at `path` over `parameters_class`'s nominal seat
    (default `Parameters`), validated together."""
    cls = parameters_class or Parameters
    return _validated(cls.nominal(), read_values(path, cls), f"parameters file {path}")


def apply_file(base: Parameters, path: str | Path) -> Parameters:
    """`base` with the values of the parameters file at `path` (validated together)."""
    return _validated(base, read_values(path), f"parameters file {path}")


def load(path: str | Path) -> Parameters:
    """The nominal seat with the values of the parameters file at `path`."""
    return apply_file(Parameters.nominal(), path)


@dataclasses.dataclass(frozen=True)
class LoadedParameters:
    """A seat read by `read_any`: its `parameters`, what `kind` of file held them
    ("parameters file", "result parameters" or "result design") and `origin`, one line
    saying where its values come from."""

    parameters: Parameters
    kind: str
    origin: str
    #: the parameters the file states (a name not among them is the paper's value)
    stated: tuple[str, ...] = ()


def read_any(path: str | Path) -> LoadedParameters:
    """The seat in a parameters file (TOML) or a seatrig result JSON, and where it comes from.

    - a parameters file: the paper's (nominal) seat with the file's values (`load`);
    - a JSON with `parameters` (`simulate --json`, a result.json that records every
      parameter): those values (on the paper's seat for any it lacks);
    - a JSON with only `design` (`optimize`'s result.json, a Pareto point's
      points/NN/result.json): its design variables on the paper's seat.

    A file is read as JSON when its name ends in .json or its text starts with '{' or '['
    (which no parameters file does). Anything else is refused in one line naming the file.
    """
    path = Path(path)
    if path.is_dir():
        raise SeatrigError(f"{path} is a folder: give a parameters file (.toml) or a result JSON (e.g. its result.json)")
    if not path.exists():
        raise SeatrigError(f"parameters file or result JSON {path} does not exist")
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096).decode("utf-8-sig", errors="replace").lstrip()
    except OSError as exc:
        raise SeatrigError(f"{path} cannot be read: {exc.strerror or exc}") from None
    if path.suffix.lower() != ".json" and not head.startswith(("{", "[")):
        values = read_values(path)
        p = _validated(Parameters.nominal(), values, f"parameters file {path}")
        return LoadedParameters(p, "parameters file", f"parameters file: its {len(values)} "
                                                      f"value{'s' if len(values) != 1 else ''} on the paper's seat",
                                tuple(values))
    return _from_result_json(path)


def _from_result_json(path: Path) -> LoadedParameters:
    from .results import check_version, read_json
    data = read_json(path, "result JSON")
    if isinstance(data, dict) and isinstance(data.get("points"), list) and "design" not in data:
        raise SeatrigError(f"{path} holds {len(data['points'])} Pareto points, not one design: give one point's "
                           "result.json (points/NN/result.json of the study's folder)")
    if isinstance(data, dict) and isinstance(data.get("cases"), list) and "parameters" not in data:
        raise SeatrigError(f"{path} holds {len(data['cases'])} load cases, not one design: simulate one case "
                           "with --json to compare it")
    if not isinstance(data, dict) or not (isinstance(data.get("parameters"), dict) or isinstance(data.get("design"), dict)):
        raise SeatrigError(f"{path} holds no parameters: a result JSON needs 'parameters' (every parameter, as "
                           "simulate --json writes them) or 'design' (the design variables, as optimize's result.json)")
    check_version(data, path)
    from .seat_models import check_recorded_model
    check_recorded_model(data, path)
    where = f"result JSON {path}"
    if isinstance(data.get("parameters"), dict):
        given = data["parameters"]
        p = recorded_seat(given, data.get("design"), where)
        missing = len(Parameters.names()) - len(given)
        origin = ("every parameter from the file's 'parameters'" if not missing else
                  f"{len(given)} parameters from the file's 'parameters', {missing} of the paper's seat")
        return LoadedParameters(p, "result parameters", origin, tuple(given))
    design = data["design"]
    unknown = sorted(set(design) - set(DESIGN_VARIABLES))
    missing = [n for n in DESIGN_VARIABLES if n not in design]
    if unknown or missing:
        raise SeatrigError(f"{where}: its 'design' must hold exactly {', '.join(DESIGN_VARIABLES)}"
                           + (f" (lacks {', '.join(missing)})" if missing else f" (has {unknown[0]!r})"))
    p = _validated(Parameters.nominal(), _typed(design, where), where)
    return LoadedParameters(p, "result design", "its design variables on the paper's seat "
                                                "(the file holds no other parameter)", tuple(DESIGN_VARIABLES))


def recorded_seat(given: Mapping[str, Any], design: Any, where: str) -> Parameters:
    """The seat a result records under `parameters` (`given`, on the paper's seat for any it
    lacks), checked name by name and against the result's `design` where it has one."""
    unknown = sorted(set(given) - set(Parameters.names()))
    if unknown:
        raise SeatrigError(f"{where}: unknown parameter {unknown[0]!r} under 'parameters': allowed names are "
                           f"{', '.join(Parameters.names())}")
    p = _validated(Parameters.nominal(), _typed(given, where), where)
    if isinstance(design, dict):  # a result that records both must mean one seat
        differ = [n for n in DESIGN_VARIABLES if n in design and design[n] != getattr(p, n)]
        if differ:
            n = differ[0]
            raise SeatrigError(f"{where}: its 'design' and 'parameters' disagree on {n} "
                               f"({shown(design[n])} against {shown(getattr(p, n))})")
    return p


def _validated(base: Parameters, values: dict[str, Any], where: str) -> Parameters:
    try:
        return base.replace(**values)
    except SeatrigError as exc:
        raise SeatrigError(f"{where}: {exc}") from None


def load_any(path: str | Path) -> Parameters:
    """The seat in a parameters file or a seatrig result JSON (`read_any`): what every
    `--parameters` reads."""
    return read_any(path).parameters


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string for the ASCII option names
    if not math.isfinite(value):
        raise SeatrigError(f"cannot write {value!r} to a parameters file: only finite numbers")
    return repr(float(value))


def to_toml(values: Mapping[str, Any], header: Iterable[str] = (), notes: Mapping[str, str] | None = None,
            parameters_class=None) -> str:
    """A parameters file's text: `header` comment lines, then one documented line per value
    (unit and description from `parameters_class`, default `Parameters`, and `notes[name]`
    where given)."""
    notes = notes or {}
    describe = (parameters_class or Parameters).describe
    lines = [f"# {h}".rstrip() for h in header]
    width = max((len(f"{k} = {_toml_value(v)}") for k, v in values.items()), default=0)
    for name, value in values.items():
        d = describe(name)  # refuses unknown names
        unit = f"{d['unit']}, " if d["unit"] else ""
        extra = f"; {notes[name]}" if name in notes else ""
        text = f"{name} = {_toml_value(value)}"
        lines.append(f"{text:{width}s}  # {unit}{d['description']} [{d['rule']}]{extra}")
    return "\n".join(lines) + "\n"


def template(p: Parameters | None = None) -> str:
    """Every parameter of `p` (default: nominal) as a documented parameters file."""
    p = p or Parameters.nominal()
    header = ["seatrig parameters file: any subset of these lines, SI units (m, kg, s, N).",
              "Use with --parameters FILE.toml on simulate, optimize, pareto, lab, report, render, robustness;",
              "--set NAME=VALUE applies on top. Names and sources: 'seatrig parameters'.", ""]
    return to_toml({f.name: getattr(p, f.name) for f in dataclasses.fields(p)}, header)


def write(path: str | Path, values: Mapping[str, Any], header: Iterable[str] = (),
          notes: Mapping[str, str] | None = None) -> None:
    """Write a parameters file atomically (after checking that the values are valid)."""
    text = to_toml(values, header, notes)
    Parameters.nominal().replace(**dict(values))
    files.write_text(path, text)
