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
from .parameters import OPTION_CHOICES, Parameters


def read_values(path: str | Path) -> dict[str, Any]:
    """The `name: value` pairs of a parameters file, each checked for its name and type."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SeatrigError(f"parameters file {path} does not exist") from None
    except OSError as exc:
        raise SeatrigError(f"parameters file {path} cannot be read: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise SeatrigError(f"parameters file {path} is not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise SeatrigError(f"parameters file {path} is not valid TOML: {exc}") from None
    names = Parameters.names()
    nominal = Parameters.nominal()
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name not in names:
            what = "table" if isinstance(value, dict) else "parameter"
            raise SeatrigError(f"parameters file {path}: unknown {what} {name!r}: allowed are top-level "
                               f"NAME = VALUE lines with the names {', '.join(names)}")
        current = getattr(nominal, name)
        if isinstance(current, bool):
            if not isinstance(value, bool):
                raise SeatrigError(f"parameters file {path}: {name} = {shown(value)} is not allowed: must be true or false")
        elif isinstance(current, str):
            if not isinstance(value, str):
                raise SeatrigError(f"parameters file {path}: {name} = {shown(value)} is not allowed: must be one of "
                                   f"{', '.join(repr(c) for c in OPTION_CHOICES.get(name, ()))} (a quoted string)")
        else:
            described = Parameters.describe(name)
            allowed = f"must be a number in {described['unit']} ({described['rule']})"
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SeatrigError(f"parameters file {path}: {name} = {shown(value)} is not allowed: {allowed}")
            try:
                value = float(value)
            except OverflowError:  # TOML integers have no size limit; floats stop near 1.8e308
                raise SeatrigError(f"parameters file {path}: {name} = {shown(value)} is not allowed: it is beyond "
                                   f"the largest number (about 1.8e308); {allowed}") from None
        values[name] = value
    return values


def apply_file(base: Parameters, path: str | Path) -> Parameters:
    """`base` with the values of the parameters file at `path` (validated together)."""
    values = read_values(path)
    try:
        return base.replace(**values)
    except SeatrigError as exc:
        raise SeatrigError(f"parameters file {path}: {exc}") from None


def load(path: str | Path) -> Parameters:
    """The nominal seat with the values of the parameters file at `path`."""
    return apply_file(Parameters.nominal(), path)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string for the ASCII option names
    if not math.isfinite(value):
        raise SeatrigError(f"cannot write {value!r} to a parameters file: only finite numbers")
    return repr(float(value))


def to_toml(values: Mapping[str, Any], header: Iterable[str] = (), notes: Mapping[str, str] | None = None) -> str:
    """A parameters file's text: `header` comment lines, then one documented line per value
    (unit and description from `Parameters`, and `notes[name]` where given)."""
    notes = notes or {}
    lines = [f"# {h}".rstrip() for h in header]
    width = max((len(f"{k} = {_toml_value(v)}") for k, v in values.items()), default=0)
    for name, value in values.items():
        d = Parameters.describe(name)  # refuses unknown names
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
