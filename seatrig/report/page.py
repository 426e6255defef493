"""The report page: report.json's numbers laid out as one self-contained HTML page.

The page is a Jinja2 template (`templates/report.html.j2`) that includes one template per
section, in the order of `SECTIONS`; autoescaping is on, so no text of the run can break
the markup. The figures are embedded as base64 PNG, so report.html needs no other file.

To add a section: put its numbers into the study's dict (`seatrig.report.study.run_study`),
write `templates/sections/<name>.html.j2` (it sees `data`, the report.json dict, and the
filters below) and add `<name>` to `SECTIONS`.
"""

from __future__ import annotations

import base64
import math
from pathlib import Path

import jinja2

from .. import files
from ..parameters import DESIGN_VARIABLES, Parameters
from .operator_exposure import failures as operator_failures
from .study import PAPER_DECIMALS, TABLE_COLUMNS, TABLE_DECIMALS

#: The page's sections, top to bottom (each `templates/sections/<name>.html.j2`).
SECTIONS = ("introduction", "table3", "design_variables", "pareto", "force_characteristics", "spectra", "lab",
            "robustness", "operator_exposure", "criterion_comparison", "parameters", "rerun")
#: Sections shown only when the report's dict holds their data: name -> the section they follow.
OPTIONAL_SECTIONS = {"seat_test": "criterion_comparison"}
#: Rows of the lab table: (title, figure identified in the lab, what the force laws say).
LAB_ROWS = (("spring rate (N/m)", "spring_rate", "spring_rate_formula"),
            ("damping at low w > 0 (N s/m)", "damping_low_velocity_B", "c_lam_B"),
            ("damping at low w < 0 (N s/m)", "damping_low_velocity_A", "c_lam_A"),
            ("sliding friction (N)", "sliding_force", "sliding_force_model"),
            ("breakaway friction (N)", "breakaway_force", "breakaway_force_model"))
#: Shown where a number is missing (a failed evaluation) or not finite.
MISSING = "–"


def _number(value) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def fixed(value, decimals: int = 4) -> str:
    """`value` with `decimals` decimals; MISSING for None or a non-finite number."""
    number = _number(value)
    return MISSING if number is None else f"{number:.{decimals}f}"


def significant(value, digits: int = 4) -> str:
    """A float to `digits` significant digits; other values as text; MISSING for None."""
    if value is None:
        return MISSING
    if isinstance(value, float):
        return MISSING if not math.isfinite(value) else f"{value:.{digits}g}"
    return str(value)


def millimetres(metres, decimals: int = 2, sig: bool = False) -> str:
    """A length in m shown in mm (`decimals` decimals, or significant digits with sig)."""
    number = _number(metres)
    if number is None:
        return MISSING
    return significant(number * 1e3, decimals) if sig else fixed(number * 1e3, decimals)


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.PackageLoader("seatrig.report", "templates"),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters.update(fixed=fixed, sig=significant, mm=millimetres)
    return env


def _shown_unit(name: str) -> tuple[str, float]:
    """(unit, scale) a design variable is shown in: lengths in mm."""
    unit = Parameters.describe(name)["unit"]
    return ("mm", 1e3) if unit == "m" else (unit, 1.0)


def _tolerance_texts(robustness: dict) -> list[str]:
    texts = []
    for name, half_width in robustness["tolerances"].items():
        unit, scale = _shown_unit(name)
        percent = robustness.get("tolerances_percent", {}).get(name)
        shown = f"±{half_width * scale:g} {unit}"
        texts.append(f"{name} ±{percent:g} % ({shown})" if percent is not None else f"{name} {shown}")
    return texts


def sections_of(data: dict) -> list[str]:
    """The page's sections for `data`: SECTIONS, and each of OPTIONAL_SECTIONS whose data it holds."""
    sections = list(SECTIONS)
    for name, after in OPTIONAL_SECTIONS.items():
        if name in data:
            sections.insert(sections.index(after) + 1, name)
    return sections


def render_page(data: dict, folder) -> str:
    """The HTML page of report dict `data`; the figures are read from `folder` (where
    `data["figures"]` points, relative to it)."""
    folder = Path(folder)
    images = {key: base64.b64encode((folder / path).read_bytes()).decode("ascii")
              for key, path in data["figures"].items()}
    design_variables = [{"name": n, "unit": _shown_unit(n)[0], "scale": _shown_unit(n)[1],
                         "description": Parameters.describe(n)["description"]} for n in DESIGN_VARIABLES]
    parameter_rows = [{"name": n, **Parameters.describe(n)} for n in Parameters.names()]
    designs = data["robustness"]["designs"]
    case_names = [c["case"] for c in next(iter(designs.values()))["cases"]] if designs else []
    return _environment().get_template("report.html.j2").render(
        data=data, images=images, sections=sections_of(data), table_columns=TABLE_COLUMNS, table_decimals=TABLE_DECIMALS,
        paper_decimals=PAPER_DECIMALS, design_variables=design_variables, parameter_rows=parameter_rows,
        lab_rows=[{"title": t, "lab": lab, "model": model} for t, lab, model in LAB_ROWS],
        case_names=case_names, tolerance_texts=_tolerance_texts(data["robustness"]), MISSING=MISSING,
        operator_failures=operator_failures(data["operator_exposure"]))


def write_report(folder, data: dict) -> None:
    """Write report.json and report.html into `folder` (the page rendered first, so a
    failure leaves neither half-written)."""
    folder = Path(folder)
    page = render_page(data, folder)
    files.write_json(folder / "report.json", data)
    files.write_text(folder / "report.html", page)
