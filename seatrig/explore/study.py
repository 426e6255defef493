"""A `seatrig pareto` folder read back for the page: its named points (each a whole seat, from
points/NN/design.toml), the archive's non-dominated evaluations and the nominal seat.

What `optimisation.outputs.write_study_files` writes is the contract: pareto.json (schema
`seatrig-pareto/N`, the named points sorted by travel and the front), pareto_study.json (the
nominal seat, the bounds), points/NN/design.toml. A folder without a readable pareto.json is
refused in one line, and so is a study of another seat model or occupant than the page's
(`seat_models.check_recorded_model`); the files are read as JSON and TOML only.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from ..errors import SeatrigError
from ..optimisation.outputs import DESIGN_FILE, PARETO_SCHEMA
from ..parameters import DesignBounds, Parameters
from ..results import check_version, read_json


@dataclasses.dataclass(frozen=True)
class StudyPoint:
    """One named point: its number (points/NN/), travel limit, TFE and travel (m) on the
    study's excitation, and its whole seat."""

    number: int
    travel_limit: float | None
    tfe: float
    travel: float
    parameters: Parameters
    criterion: str = "TFE"  # what `tfe` is (the model's criterion: TFE, SEAT/100)

    @property
    def label(self) -> str:
        limit = "" if self.travel_limit is None else f", limit {self.travel_limit * 1e3:.2f} mm"
        return f"point {self.number}: {self.criterion} {self.tfe:.4f}, travel {self.travel * 1e3:.2f} mm{limit}"


@dataclasses.dataclass(frozen=True)
class Study:
    """A Pareto study: `points` in the study's order (by travel), `front` as (travel m, TFE)
    pairs by travel, the nominal seat's (travel, TFE) or None, the search's bounds and the
    excitation the study ran on (its `describe()`, {} when not recorded); `criterion`: what
    its `tfe` is (TFE, SEAT/100)."""

    folder: Path
    points: tuple[StudyPoint, ...]
    front: tuple[tuple[float, float], ...]
    nominal: tuple[float, float] | None
    bounds: DesignBounds
    excitation: dict
    criterion: str = "TFE"


def _number(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value) else None


def read_study(folder: str | Path, model=None) -> Study:
    """The study in `folder` (a `seatrig pareto --out` folder) of `model` (a `SeatModel`;
    None: the paper's seat), or a one-line SeatrigError."""
    from ..seat_models import HorizontalModel, check_recorded_model
    model = model or HorizontalModel()
    folder = Path(folder)
    if not folder.is_dir():
        raise SeatrigError(f"--study {folder} is not a folder: give the folder `seatrig pareto --out DIR` wrote")
    path = folder / "pareto.json"
    if not path.is_file():
        raise SeatrigError(f"--study {folder} is not a Pareto study: it has no pareto.json "
                           "(`seatrig pareto --out DIR` writes one)")
    data = read_json(path, "Pareto study file")
    schema = data.get("schema") if isinstance(data, dict) else None
    if not (isinstance(schema, str) and schema.split("/")[0] == PARETO_SCHEMA.split("/")[0]
            and isinstance(data.get("points"), list)):
        raise SeatrigError(f"{path} is not a seatrig Pareto study (expected schema {PARETO_SCHEMA} with 'points')")
    check_version(data["points"][0] if data["points"] and isinstance(data["points"][0], dict) else {}, path)
    check_recorded_model(data, path, model.name, occupant=model.occupant)
    points = tuple(_point(folder, p, i, model) for i, p in enumerate(data["points"], 1))
    front = sorted((t, f) for t, f in ((_number(r.get("travel")), _number(r.get("tfe")))
                                       for r in data.get("front") or [] if isinstance(r, dict))
                   if t is not None and f is not None)
    study = {}
    if (folder / "pareto_study.json").is_file():
        study = read_json(folder / "pareto_study.json", "Pareto study file")
        study = study if isinstance(study, dict) else {}
    nominal = study.get("nominal") if isinstance(study.get("nominal"), dict) else {}
    travel, tfe = _number(nominal.get("travel")), _number(nominal.get("tfe"))
    return Study(folder, points, tuple(front), (travel, tfe) if travel is not None and tfe is not None else None,
                 _bounds(study.get("bounds"), path, model), study.get("excitation") or {}, model.criterion)


def _point(folder: Path, entry, index: int, model) -> StudyPoint:
    where = f"{folder / 'pareto.json'}: point {index}"
    if not isinstance(entry, dict):
        raise SeatrigError(f"{where} is not an object")
    number = entry.get("point", index)
    tfe, travel = _number(entry.get("tfe")), _number(entry.get("travel"))
    if not isinstance(number, int) or tfe is None or travel is None:
        raise SeatrigError(f"{where} lacks its point number, a finite tfe or a finite travel")
    design_file = folder / "points" / f"{number:02d}" / DESIGN_FILE
    variables = tuple(model.variables)
    if design_file.is_file():  # the whole seat, as `simulate --parameters` reads it
        parameters = model.parameters_from(design_file, [])[0]
    else:  # an older study: the point's design on the model's default seat
        design = entry.get("design") if isinstance(entry.get("design"), dict) else {}
        values = {n: _number(design.get(n)) for n in variables}
        if any(v is None for v in values.values()):
            raise SeatrigError(f"{where} has neither {design_file} nor a design with {', '.join(variables)}")
        try:
            parameters = model.nominal().with_design(**values)
        except SeatrigError as exc:
            raise SeatrigError(f"{where}: {exc}") from None
    return StudyPoint(number, _number(entry.get("travel_limit")), tfe, travel, parameters, model.criterion)


def _bounds(recorded, path: Path, model) -> DesignBounds:
    """The bounds the study searched within (pareto_study.json), else the model's defaults."""
    if not isinstance(recorded, dict):
        return model.bounds()
    variables = tuple(model.variables)
    try:
        return type(model.bounds())({n: float(recorded[n][0]) for n in variables},
                                    {n: float(recorded[n][1]) for n in variables})
    except (KeyError, TypeError, ValueError, IndexError):
        raise SeatrigError(f"{path.parent / 'pareto_study.json'}: its 'bounds' are not NAME: [LO, HI] "
                           f"for {', '.join(variables)}") from None
