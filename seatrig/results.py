"""Reading seatrig's own result files back: the design in a `result.json`, the best point of
a `pareto.json`, the optimised design of a `report.json`, or of a folder holding one.

These files may come from someone else: they are read as JSON only (nothing is unpickled
or executed), their shape is checked, and a file written by another major version of
seatrig is refused with a one-line message naming both versions.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from . import __version__
from .errors import SeatrigError, one_line
from .files import read_input_text
from .parameters import DESIGN_VARIABLES


def read_json(path: str | os.PathLike, what: str = "file"):
    """The JSON content of `path`, or a one-line SeatrigError saying why it cannot be read."""
    text = read_input_text(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SeatrigError(f"cannot read {what} {path}: {one_line(exc)}") from None


def check_version(data, path) -> None:
    """Refuse a file that records another major seatrig version than this one."""
    recorded = data.get("versions", {}).get("seatrig") if isinstance(data, dict) and \
        isinstance(data.get("versions"), dict) else None
    if isinstance(recorded, str) and recorded.split(".")[0] != __version__.split(".")[0]:
        raise SeatrigError(f"{path} was written by seatrig {recorded}, this is seatrig {__version__}: "
                           "its numbers may not mean the same; rerun it with this version")


def best_design(source: str | os.PathLike, with_parameters: bool = False) -> tuple:
    """The best design in an optimisation or Pareto folder (or one of their JSON files).

    `result.json` (an object with `design`) gives its design; `pareto.json` (a list of
    points with `design` and `tfe`, or an object with such a list under `points`) gives its
    lowest-TFE point. Returns (design dict, a short description), and with `with_parameters`
    also the point's `parameters` (every parameter of the seat) or None.
    """
    source = Path(source)
    if source.is_dir():
        candidates = [source / "result.json", source / "pareto.json"]
        found = [c for c in candidates if c.is_file()]
        if not found:
            raise SeatrigError(f"--compare folder {source} has neither result.json nor pareto.json")
        path = found[0]
    elif source.is_file():
        path = source
    else:
        raise SeatrigError(f"--compare {source}: no such folder or file")
    data = read_json(path)
    check_version(data, path)
    from .seat_models import check_recorded_model
    check_recorded_model(data, path, where="--from/--compare")
    if isinstance(data, dict) and "design" not in data and isinstance(data.get("optimised"), dict):
        data = data["optimised"]  # a report.json
    points = data.get("points", data.get("pareto")) if isinstance(data, dict) and "design" not in data else data
    if isinstance(points, list):
        usable = [p for p in points if isinstance(p, dict) and isinstance(p.get("design"), dict)
                  and isinstance(p.get("tfe"), (int, float)) and math.isfinite(p["tfe"])
                  and p.get("feasible", True) is not False]
        if not usable:
            raise SeatrigError(f"{path} lists no point with a design and a finite tfe")
        point = min(usable, key=lambda p: p["tfe"])
        how = f"TFE {point['tfe']:.3f}, lowest of {len(usable)} in {path}"
    elif isinstance(points, dict) and isinstance(points.get("design"), dict):
        point = points
        how = (f"TFE {point['tfe']:.3f}, " if isinstance(point.get("tfe"), (int, float)) else "") + f"{path}"
    else:
        raise SeatrigError(f"{path} is neither a result (with 'design') nor a list of Pareto points")
    design = point["design"]
    missing = [name for name in DESIGN_VARIABLES if not isinstance(design.get(name), (int, float))]
    if missing:
        raise SeatrigError(f"{path}: the design lacks {', '.join(missing)} (needs {', '.join(DESIGN_VARIABLES)})")
    if with_parameters:
        return {name: float(design[name]) for name in DESIGN_VARIABLES}, how, point.get("parameters")
    return {name: float(design[name]) for name in DESIGN_VARIABLES}, how


def best_seat(source: str | os.PathLike, base):
    """The whole seat of `best_design(source)`: the parameters the result file records with it
    (written since 0.4), else `base` (a `Parameters`: the seat the command was given) with the
    design. Returns (Parameters, a short description)."""
    from .parameter_files import recorded_seat
    design, how, parameters = best_design(source, with_parameters=True)
    if isinstance(parameters, dict):
        return recorded_seat(parameters, design, str(source)), how + " (its own seat's parameters)"
    return base.with_design(**design), how + " (its design on the given seat: the file records no other parameters)"
