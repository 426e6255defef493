"""The numbers the documentation (docs/*.md, README.md) states come from a run, and fail here when they drift.

- the paper's seat on the default excitation (TFE, travel) and the hands_reference = floor
  variant, simulated here;
- the accuracy tables (docs/performance.md "Accuracy", docs/model.md §14) and the bounds their prose states,
  against a run of `scripts/accuracy.py`'s `rows()` here (the independent RK4 reference and
  seatrig at two steps; about 20 s). Travel under stick-slip moves with the last bits of the
  arithmetic, so table cells are held to a margin, not to their last digit; the stale table
  this replaced was 2.7 points off;
- the default Pareto study and the optimum at the paper's seat's own travel (docs/optimisation.md), against
  docs/default_study.json, which `python scripts/doc_numbers.py` writes from the runs (minutes:
  not repeated here).
"""

import json
import re
import sys
from pathlib import Path

import pytest

import seatrig
from seatrig import excitation as ex

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: The pages whose numbers are checked here: the accuracy (and the breakaway spikes), and the studies.
PERFORMANCE = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
OPTIMISATION = (ROOT / "docs" / "optimisation.md").read_text(encoding="utf-8")
PAGES = {path.name: path.read_text(encoding="utf-8") for path in sorted((ROOT / "docs").glob("*.md"))}
MODEL = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
STUDY = json.loads((ROOT / "docs" / "default_study.json").read_text())
#: Margins of the accuracy cells against a fresh run: percentage points, and the reference's TFE.
#: Measured spread between the newest and the lowest declared versions: up to 0.02 points for TFE
#: and 0.61 for travel (the 0.25 ms runs; the 1 ms ones are identical).
PERCENT_MARGIN = {"tfe": 0.05, "travel": 1.0}
REFERENCE_TFE_MARGIN = 2e-4


@pytest.fixture(scope="module")
def nominal():
    return seatrig.simulate(seatrig.Parameters.nominal(), ex.band_limited_noise())


@pytest.fixture(scope="module")
def accuracy_rows():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import accuracy
    finally:
        sys.path.pop(0)
    return accuracy.rows()


def test_the_paper_s_seat_numbers_are_what_simulate_gives(nominal):
    # (the docs once said 14.49 mm where the code gives 14.88)
    floor = seatrig.simulate(seatrig.Parameters.nominal().replace(hands_reference="floor"), ex.band_limited_noise())
    assert (f"on the default excitation TFE {nominal.tfe:.4f} → {floor.tfe:.4f} and s_tx "
            f"{nominal.travel * 1e3:.2f} → {floor.travel * 1e3:.2f} mm") in MODEL
    # (the last bit of TFE differs between the newest and the lowest declared versions)
    assert STUDY["pareto"]["nominal"]["tfe"] == pytest.approx(nominal.tfe, rel=1e-12)
    assert STUDY["pareto"]["nominal"]["travel"] == pytest.approx(nominal.travel, rel=1e-9)
    spikes = f"±{abs(nominal.a1).max():.1f} m/s² for the nominal design"  # the breakaway spikes
    assert f"short spikes (up to {spikes})" in PERFORMANCE and f"short spikes (up to\n  {spikes})" in MODEL
    assert STUDY["optimize"]["travel_limit"] == pytest.approx(nominal.travel, rel=1e-9)


def _table(text: str, header_start: str) -> list[list[str]]:
    start = text.index(header_start)
    lines = text[start:text.index("\n\n", start)].splitlines()
    return [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines[2:]]


def _percent(cell: str) -> float:
    return float(cell.replace("−", "-").replace("%", "").strip())


def test_the_accuracy_tables_are_a_run_of_the_accuracy_script(accuracy_rows):
    readme = _table(PERFORMANCE, "| design | RK4 ref TFE |")
    model = _table(MODEL, "| design | reference TFE |")
    assert len(readme) == len(model) == len(accuracy_rows)
    for r, a, b in zip(accuracy_rows, readme, model):
        for cells in (a, b):
            assert abs(float(cells[1]) - r["reference_tfe"]) <= REFERENCE_TFE_MARGIN, (r["name"], cells)
            assert float(cells[2]) == pytest.approx(r["reference_travel"] * 1e3, abs=0.01)
        keys = ("tfe_1ms", "travel_1ms", "tfe_025ms", "travel_025ms", "tfe_1_vs_025", "travel_1_vs_025")
        for key, cell in zip(keys, a[3:]):
            assert abs(_percent(cell) - r[key]) <= PERCENT_MARGIN[key.split("_")[0]], (r["name"], key, cell)
        for key, cell in zip(("tfe_1ms", "travel_1ms", "tfe_1_vs_025", "travel_1_vs_025"), b[3:]):
            assert abs(_percent(cell) - r[key]) <= PERCENT_MARGIN[key.split("_")[0]], (r["name"], key, cell)


def _stated(pattern: str, text: str) -> float:
    found = re.search(pattern, text)
    assert found, pattern
    return float(found.group(1))


def test_the_accuracy_prose_states_bounds_the_run_meets_and_not_loosely(accuracy_rows):
    low_friction = [r for r in accuracy_rows if r["design"].get("delta_f", 1.0) <= 0.5]
    nominal = accuracy_rows[0]
    measured = {
        "tfe_vs_reference": max(abs(r["tfe_1ms"]) for r in accuracy_rows),
        "tfe_vs_step": max(abs(r["tfe_1_vs_025"]) for r in accuracy_rows),
        "travel_vs_reference": max(abs(r["travel_1ms"]) for r in low_friction),
        "travel_vs_step": max(abs(r["travel_1_vs_025"]) for r in low_friction),
        "nominal_travel_vs_reference": abs(nominal["travel_1ms"]),
        "nominal_travel_vs_step": abs(nominal["travel_1_vs_025"]),
    }
    stated = {
        "tfe_vs_reference": [_stated(r"TFE: within ([\d.]+) % of the reference", PERFORMANCE),
                             _stated(r"\*\*TFE\*\* is within ([\d.]+) % of the reference", MODEL)],
        "tfe_vs_step": [_stated(r"within ([\d.]+) % of the 4× smaller step", PERFORMANCE),
                        _stated(r"within ([\d.]+) % of the four-times-smaller step", MODEL)],
        "travel_vs_reference": [_stated(r"s_tx: within ([\d.]+) % of the reference for δ_f ≤ 0.5", PERFORMANCE),
                                _stated(r"\*\*Travel\*\* is within ([\d.]+) % of the reference", MODEL)],
        "travel_vs_step": [_stated(r"measured up to ([\d.]+) % there on this excitation", PERFORMANCE),
                           _stated(r"travel\s+moved up to ([\d.]+) % where δ_f ≤ 0.5", MODEL)],
        "nominal_travel_vs_reference": [_stated(r"and ([\d.]+) % at the nominal δ_f = 1 \(the test", PERFORMANCE),
                                        _stated(r"within ([\d.]+) % at the\s+nominal δ_f = 1", MODEL)],
        "nominal_travel_vs_step": [_stated(r"\(([\d.]+) % at δ_f = 1;", PERFORMANCE),
                                   _stated(r"and ([\d.]+) % at δ_f = 1, so the tests", MODEL)],
    }
    for key, bounds in stated.items():
        for bound in bounds:
            # met, and not a loose bound left from another state of the code (one rounding step)
            assert measured[key] <= bound + 0.05 and bound - measured[key] <= 0.1 + PERCENT_MARGIN["travel"], \
                (key, bound, measured[key])


def test_the_default_study_paragraph_and_table_are_docs_default_study_json():
    p = STUDY["pareto"]
    assert p["method"] == "surrogate"  # the default method, which the paragraph describes
    assert (f"**{p['evaluations']} evaluations** (the paper's seat, {p['corners']} corners, "
            f"{p['search']} in the surrogate search\n({p['sobol_start']} of them its Sobol start), "
            f"{p['gap_filling']} in the gap filling") in OPTIMISATION
    assert f"{p['non_dominated']} non-dominated designs,\nHV {p['hypervolume']:.4g} m × TFE" in OPTIMISATION
    assert (f"(reference: travel {p['reference_point']['travel'] * 1e3:.2f} mm, TFE "
            f"{p['reference_point']['tfe']:.4f})") in OPTIMISATION
    assert p["evaluations"] == 1 + p["corners"] + p["search"] + p["gap_filling"]
    rows = {r[0]: r for r in _table(OPTIMISATION, "| point | limit (mm) | s_tx (mm) | TFE | d_s (mm) |")}
    for pt in p["points"]:
        g = pt["design"]
        assert rows[str(pt["point"])] == [
            str(pt["point"]), f"{pt['travel_limit'] * 1e3:.2f}", f"{pt['travel'] * 1e3:.2f}", f"{pt['tfe']:.3f}",
            f"{g['d_s'] * 1e3:.2f}", f"{g['d_o'] * 1e3:.2f}", f"{g['l_o'] * 1e3:.1f}", f"{g['delta_f']:.2f}",
            pt["found_by"]]
    nominal = rows["the paper's seat"]
    assert nominal[2:4] == [f"{p['nominal']['travel'] * 1e3:.2f}", f"{p['nominal']['tfe']:.3f}"]


def test_the_optimum_at_the_paper_s_travel_is_docs_default_study_json():
    o = STUDY["optimize"]
    g = o["design"]
    assert f"`seatrig optimize --travel-limit {o['travel_limit']!r}`" in OPTIMISATION
    assert (f"TFE **{o['nominal_tfe']:.3f} → {o['tfe']:.3f} ({100 * (o['tfe'] / o['nominal_tfe'] - 1):+.1f} %)** at "
            f"s_tx {o['travel'] * 1e3:.2f} mm ({100 * (o['travel'] / o['nominal_travel'] - 1):+.1f} %)") in OPTIMISATION
    assert (f"d_s {g['d_s'] * 1e3:.2f} mm (spring rate {o['nominal_spring_rate']:.0f} → {o['spring_rate']:.0f} N/m: "
            f"softer), d_o {g['d_o'] * 1e3:.2f} mm and l_o {g['l_o'] * 1e3:.1f} mm") in OPTIMISATION
    assert o["nominal_spring_rate"] == seatrig.Parameters.nominal().spring_rate
    assert o["spring_rate"] == seatrig.Parameters.nominal().with_design(**g).spring_rate
    for name, text in {"README.md": README, **PAGES}.items():  # the stale travel, anywhere
        assert "14.49" not in text and "0.014492" not in text, name


def test_the_readme_is_short_and_gives_the_two_commands_ci_runs():
    assert len(README.splitlines()) <= 150  # the rest is the site (docs/)
    assert "\npip install . && seatrig pareto --out results\n" in README
    assert '\npip install ".[test]" && pytest -q\n' in README
    assert 'pip install ".[test]" && pytest -q\n' in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_the_surrogate_measurement_table_is_docs_front_quality_surrogate_json():
    """The table gives the medians over the seeds of docs/front_quality_surrogate.json's runs."""
    data = json.loads((ROOT / "docs" / "front_quality_surrogate.json").read_text(encoding="utf-8"))
    names = {"ε-constraint, budget 80 per limit (the previous default)": "epsilon-10p-b80-hv0.001x24-fill96",
             "**surrogate, budget 600 (the default)**": "surrogate-10p-b600-hv0.001x24-fill96",
             "surrogate, budget 600, no HV rule": "surrogate-10p-b600-nohv-fill96"}
    rows = _table(OPTIMISATION, "| excitation | run | evaluations | wall in the study (s) | HV / best-known | staircase")
    assert len(rows) == 2 * len(names)
    for floor, run, evaluations, wall, hv, gap, named, subsets in rows:
        median = data["excitations"][floor]["summary"][names[run]]
        assert median["runs"] == 3
        assert float(evaluations.strip("*")) == median["median_evaluations"]
        assert float(wall.strip("*")) == round(median["median_wall_s"], 1)
        assert _percent(hv.strip("*")) == round(100 * median["median_hv_fraction"], 2)
        assert _percent(gap) == round(median["median_staircase_gap_over_limits_percent"], 2)
        assert _percent(named) == round(median["median_worst_limit_excess_vs_best_known_percent"], 2)
        shares = [float(v) for v in subsets.replace("%", "").split("/")]
        assert shares == [round(100 * median["median_best_subset_hv_fraction"][k], 2) for k in ("10", "20", "50")]
    for floor, text in (("default", "101.54 % of it on the default floor"), ("shock", "100.60 % on the shock floor")):
        found = data["excitations"][floor]
        share = 100 * found["union_of_every_run_hypervolume"] / found["best_known_hypervolume"]
        assert f"{share:.2f} %" in text and text in " ".join(OPTIMISATION.split())
    default = data["excitations"]["default"]["summary"]
    large = (f"reach {100 * default['epsilon-10p-b240-nohv-fill0']['median_hv_fraction']:.2f} % (ε 10 × 240) and "
             f"{100 * default['comocma-10p-b2400-nohv-fill0']['median_hv_fraction']:.2f} % (COMO-CMA-ES 2400)")
    assert large in " ".join(OPTIMISATION.split())
