"""The result files of a search, all written atomically: evaluations.csv (every evaluation:
design, TFE, travel, penalty, feasibility, wall time, VDV ratio; with tolerances also
P(travel > limit), the quantile travel and whether the screen skipped the Monte Carlo), result.json, and for a Pareto study
pareto.json (the named points, each shaped like result.json, sorted by travel, with the
front's hypervolume and non-dominated archive), pareto_study.json (range, limits, dominated
points, nominal, settings, search), pareto.csv and front.csv; design.toml (every parameter of
the answer, a parameters file), for a study one per named point in points/NN/."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from .. import files
from ..engineering import KEYS as ENGINEERING_KEYS
from ..parameters import DESIGN_VARIABLES
from .records import Evaluation

EVALUATION_COLUMNS = ("point", "generation", "candidate", *DESIGN_VARIABLES, "tfe", "travel", "objective",
                      "violation", "feasible", "diverged", "error", "wall_time_s", "vdv_ratio", "kind",
                      "p_exceed", "travel_quantile", "screened")


def _variables(designs) -> tuple[str, ...]:
    """The design variables of the designs written (their model's: `seat_models.design_variables_of`
    of the first; DESIGN_VARIABLES when there is none)."""
    from ..seat_models import design_variables_of
    for design in designs:
        return design_variables_of(design)
    return DESIGN_VARIABLES


def _with_variables(columns: tuple[str, ...], variables: tuple[str, ...]) -> tuple[str, ...]:
    """`columns` (written with DESIGN_VARIABLES) with `variables` in their place."""
    i = columns.index(DESIGN_VARIABLES[0])
    return columns[:i] + tuple(variables) + columns[i + len(DESIGN_VARIABLES):]


def write_evaluations(path: Path, records: list[Evaluation]) -> None:
    """Every evaluation as CSV (one row each; design in SI units, travel in m), atomically."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    columns = _with_variables(EVALUATION_COLUMNS, _variables(r.design for r in records))
    writer.writerow(columns)
    for r in records:
        row = {**r.to_record(), **r.design, **_tolerance_cells(r.tolerance)}
        cells = []
        for c in columns:
            v = row.get(c)
            if isinstance(v, float):
                v = "" if not math.isfinite(v) else repr(v)
            elif isinstance(v, bool):
                v = int(v)
            elif v is None:
                v = ""
            elif isinstance(v, str):
                v = " ".join(v.split())
            cells.append(v)
        writer.writerow(cells)
    files.write_text(path, buf.getvalue())


def _tolerance_cells(tolerance: dict | None) -> dict:
    """A candidate's Monte Carlo under tolerances (optimize --tolerance) as evaluations.csv's
    cells: P(travel > limit), the quantile travel (m; estimated where screened) and whether
    the screen skipped its samples; empty without one."""
    if not tolerance:
        return {}
    p = tolerance.get("p_exceed")
    return {"p_exceed": None if p is None else p["estimate"], "travel_quantile": tolerance.get("travel_quantile"),
            "screened": tolerance.get("screened")}


PARETO_COLUMNS = ("point", "travel_limit", *DESIGN_VARIABLES, "tfe", "travel", "feasible", "evaluations",
                  "tfe_percent_vs_nominal", "travel_percent_vs_nominal", "vdv_ratio", "criterion", *ENGINEERING_KEYS)


def _engineering_keys(points: list[dict]) -> tuple[str, ...]:
    """The engineering columns of pareto.csv: the figures of the points' model
    (`SeatModel.engineering_keys`: the horizontal seat's ENGINEERING_KEYS, the vertical seat's
    with its preload and without a sliding friction force); ENGINEERING_KEYS without a point."""
    from ..seat_models import model_from
    for p in points:
        return tuple(model_from(p.get("model")).engineering_keys)
    return ENGINEERING_KEYS


def write_pareto_csv(path: Path, points: list[dict]) -> None:
    """One row per Pareto point (SI units, travel in m), sorted by travel, atomically."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    variables = _variables(p["design"] for p in points)
    keys = _engineering_keys(points)
    columns = _with_variables(PARETO_COLUMNS, variables)
    writer.writerow(columns[:len(columns) - len(ENGINEERING_KEYS)] + keys)
    for p in points:
        change = p.get("change_vs_nominal") or {}
        writer.writerow([p.get("point"), repr(p["travel_limit"]), *(repr(p["design"][k]) for k in variables),
                         repr(p["tfe"]), repr(p["travel"]), int(bool(p["feasible"])), p["evaluations"],
                         repr(change.get("tfe_percent")) if change else "",
                         repr(change.get("travel_percent")) if change else "",
                         "" if p.get("vdv_ratio") is None else repr(p["vdv_ratio"]), p.get("criterion", "tfe"),
                         *("" if not p.get("engineering") else repr(p["engineering"][k]) for k in keys)])
    files.write_text(path, buf.getvalue())


DESIGN_FILE = "design.toml"
#: In a Pareto study's points/NN/: the answer of that limit's own ε search (result.json is the named point).
SEARCH_RESULT_FILE = "search_result.json"


def write_design_file(path: Path, result: dict, what: str) -> None:
    """A parameters file of the whole seat at a search's answer (`result["parameters"]`, every
    parameter), so that `simulate --parameters design.toml` gives the result's TFE and travel."""
    from ..seat_models import model_from
    model = model_from(result.get("model"))
    limit = result.get("travel_limit")
    header = [f"seatrig: {what}",
              f"{model.criterion} {result['tfe']:.6g}, travel {result['travel'] * 1e3:.6g} mm"
              + (f" (limit {limit * 1e3:.6g} mm)" if limit is not None else "")
              + f", minimised {result.get('criterion', 'tfe')}; excitation: "
              + " ".join(str((result.get("excitation") or {}).get("kind", "?")).split()),
              "every parameter, SI units; use with --parameters (simulate, optimize, compare, ...)", ""]
    model.write_parameters(path, result["parameters"], header)


def write_optimisation_files(folder: Path, records: list[Evaluation], result: dict) -> None:
    """evaluations.csv, result.json and design.toml of one optimisation."""
    write_evaluations(folder / "evaluations.csv", records)
    files.write_json(folder / "result.json", result)
    if result.get("parameters"):
        write_design_file(folder / DESIGN_FILE, result, "the optimised seat of `seatrig optimize`")


PARETO_SCHEMA = "seatrig-pareto/2"


def write_study_files(folder: Path, records: list[Evaluation], points: list[dict], study: dict,
                      searches: dict | None = None) -> None:
    """evaluations.csv (every search evaluation), pareto.json (the named points, each shaped
    like result.json, with the front's hypervolume and the archive's non-dominated front),
    pareto_study.json (the study around it), pareto.csv (the points), front.csv (the front),
    and points/NN/: result.json and design.toml of each named point, search_result.json of
    each ε-constraint search (`searches`: {point number: its result.json})."""
    write_evaluations(folder / "evaluations.csv", records)
    files.write_json(folder / "pareto.json", {"schema": PARETO_SCHEMA, "model": study.get("model"),
                                              "criterion": study.get("criterion"),
                                              "method": study.get("method"), "points": points,
                                              "hypervolume": study.get("hypervolume"),
                                              "front_measures": study.get("front_measures"),
                                              "front": study.get("front")})
    files.write_json(folder / "pareto_study.json", study)
    write_pareto_csv(folder / "pareto.csv", points)
    write_front_csv(folder / "front.csv", study.get("front") or [])
    for i, result in sorted((searches or {}).items()):
        # the limit's own ε search, which may have lost to a design another search found
        files.write_json(files.ensure_writable_folder(folder / "points" / f"{i:02d}") / SEARCH_RESULT_FILE, result)
    for p in points:
        # points/NN/ holds the named point: result.json and design.toml as pareto.json has it, so
        # that every file of a point tells of one seat
        point_folder = files.ensure_writable_folder(folder / "points" / f"{p['point']:02d}")
        files.write_json(point_folder / "result.json", p)
        if p.get("parameters"):
            write_design_file(point_folder / DESIGN_FILE, p, f"named point {p['point']} of the Pareto study in {folder}")


FRONT_COLUMNS = ("travel", "tfe", "vdv_ratio", *DESIGN_VARIABLES)


def write_front_csv(path: Path, front: list[dict]) -> None:
    """The archive's non-dominated evaluations, by travel (m; design in SI units), atomically."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    variables = _variables(r["design"] for r in front)
    writer.writerow(_with_variables(FRONT_COLUMNS, variables))
    for r in front:
        writer.writerow([repr(r["travel"]), repr(r["tfe"]), "" if r.get("vdv_ratio") is None else repr(r["vdv_ratio"]),
                         *(repr(r["design"][k]) for k in variables)])
    files.write_text(path, buf.getvalue())
