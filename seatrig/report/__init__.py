"""The reproduction report: the paper's study end to end, on one self-contained HTML page.

Two steps, each its own module:

- `seatrig.report.study.run_study` runs every simulation and returns a plain dict, what
  `report.json` holds: the Table-3 values (`table`, rounded as shown, and `table_raw`), the
  selected point (numbered as the Pareto study numbers it), the lab figures, the robustness
  comparison, the operator table (`operator_exposure`, built by `.operator_exposure`), the
  sentences that depend on the run, versions, seed and excitation;
- `seatrig.report.page.render_page` lays that dict out as HTML through a Jinja2 template,
  figures embedded as base64 PNG; `write_report` writes report.json and report.html.

`build_report` does both. The output folder also holds `figures/*.png` (the same figures as
files), `lab/*.csv` (the lab curves), `pareto/` (the study's own files, which `--resume`
continues; a folder made with another excitation, settings or seatrig version is refused
there) and `robust/`.
"""

from __future__ import annotations

from .page import SECTIONS, render_page, sections_of, write_report
from .study import (PAPER_TABLE3, REPORT_TOLERANCE_SAMPLES, SELECTION_RULE, check_resumable, comparison_with_paper,
                    report_tolerances, run_study, select_optimised, table3)


def build_report(parameters, excitation, out_dir, seat_test=None, **settings) -> dict:
    """Run the study (`run_study`, same arguments) and write report.html and report.json
    into `out_dir`. `seat_test`: a finished seat test, as `seat_test.read_seat_test` returns
    it, shown as a section of its own. Returns the report.json content."""
    data = run_study(parameters, excitation, out_dir, **settings)
    if seat_test is not None:
        add_seat_test(data, out_dir, *seat_test)
    write_report(out_dir, data)
    return data


def add_seat_test(data: dict, out_dir, summary: dict, images: dict[str, bytes]) -> None:
    """Put a seat test into the report's dict, its figures beside the report's (figures/)."""
    from pathlib import Path

    from .. import files
    for key, image in images.items():
        relative = f"figures/{key}.png"
        files.write_bytes(Path(out_dir) / relative, image)
        data["figures"][key] = relative
    data["seat_test"] = summary


__all__ = ["PAPER_TABLE3", "REPORT_TOLERANCE_SAMPLES", "SECTIONS", "SELECTION_RULE", "add_seat_test", "build_report",
           "check_resumable", "sections_of",
           "comparison_with_paper", "render_page", "report_tolerances", "run_study", "select_optimised", "table3",
           "write_report"]
