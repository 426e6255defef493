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
#: How far another machine's last bits move TFE and travel (`benchmarks/input_sensitivity.py`: the
#: paper's seat and the default study's named points on last-bit changed copies of the default
#: excitation; the largest spread, in %). A number simulated here can differ from the one the
#: reference machine wrote into the docs by that much, and no more.
SENSITIVITY = json.loads((ROOT / "docs" / "input_sensitivity.json").read_text(encoding="utf-8"))
#: Margins of the accuracy cells against a fresh run: percentage points, and the reference's TFE
#: (the independent RK4 reference has no stick-slip switching of MuJoCo's and moved by less than
#: 1e-4 between two CPUs). Between the newest and the lowest declared versions the cells moved up
#: to 0.02 points for TFE and 0.61 for travel; between two CPUs 0.11 and 5.5 points.
PERCENT_MARGIN = {"tfe": max(0.05, SENSITIVITY["max_tfe_spread_percent"]),
                  "travel": max(1.0, SENSITIVITY["max_travel_spread_percent"])}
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


def _within_the_sensitivity(stated: float, simulated: float, quantity: str) -> bool:
    """`stated` (the reference machine's) is `simulated` (this machine's) up to the last-bit
    spread of `quantity` ("tfe" or "travel"), and one rounding step of what the docs show."""
    spread = SENSITIVITY[f"max_{quantity}_spread_percent"] / 100
    return abs(stated - simulated) <= spread * abs(simulated) + (5e-5 if quantity == "tfe" else 5e-6)


def test_the_paper_s_seat_numbers_are_what_simulate_gives(nominal):
    # (the docs said 14.49 mm, then 14.88, as they were written on one CPU or another: the
    # paper's seat's travel moves by several per cent with the last bits, docs/model.md §14)
    floor = seatrig.simulate(seatrig.Parameters.nominal().replace(hands_reference="floor"), ex.band_limited_noise())
    found = re.search(r"on the default excitation TFE ([\d.]+) → ([\d.]+) and s_tx ([\d.]+) → ([\d.]+) mm", MODEL)
    assert found
    tfe, tfe_floor, travel, travel_floor = map(float, found.groups())
    assert _within_the_sensitivity(tfe, nominal.tfe, "tfe") and _within_the_sensitivity(tfe_floor, floor.tfe, "tfe")
    assert _within_the_sensitivity(travel * 1e-3, nominal.travel, "travel")
    assert _within_the_sensitivity(travel_floor * 1e-3, floor.travel, "travel")
    # the page and the studies' file were written on one machine: the same numbers
    study = STUDY["pareto"]["nominal"]
    assert (f"{study['tfe']:.4f}", f"{study['travel'] * 1e3:.2f}") == (f"{tfe}", f"{travel:.2f}")
    assert _within_the_sensitivity(study["tfe"], nominal.tfe, "tfe")
    assert _within_the_sensitivity(study["travel"], nominal.travel, "travel")
    sensitivity = {row["design_name"]: row for row in SENSITIVITY["designs"]}["the paper's seat"]
    assert (sensitivity["tfe"], sensitivity["travel"]) == (study["tfe"], study["travel"])
    # the breakaway spikes: the reference machine's peak, and this machine's within its spread
    peak, (low, high) = sensitivity["seat_acceleration_peak"], sensitivity["seat_acceleration_peak_range"]
    spikes = f"±{peak:.1f} m/s² for the nominal design"
    assert f"short spikes (up to {spikes})" in PERFORMANCE and f"short spikes (up to\n  {spikes})" in MODEL
    assert abs(abs(nominal.a1).max() - peak) <= (high - low) + 0.05
    assert STUDY["optimize"]["travel_limit"] == study["travel"]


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
            f"{p['polish']} in the polish, {p['gap_filling']} in the gap filling") in OPTIMISATION
    assert f"{p['non_dominated']} non-dominated designs,\nHV {p['hypervolume']:.4g} m × TFE" in OPTIMISATION
    assert (f"(reference: travel {p['reference_point']['travel'] * 1e3:.2f} mm, TFE "
            f"{p['reference_point']['tfe']:.4f})") in OPTIMISATION
    assert p["evaluations"] == 1 + p["corners"] + p["search"] + p["polish"] + p["gap_filling"]
    rows = {r[0]: r for r in _table(OPTIMISATION, "| point | limit (mm) | s_tx (mm) | TFE | d_s (mm) |")}
    for pt in p["points"]:
        g = pt["design"]
        assert rows[str(pt["point"])] == [
            str(pt["point"]), f"{pt['travel_limit'] * 1e3:.2f}", f"{pt['travel'] * 1e3:.2f}", f"{pt['tfe']:.3f}",
            f"{g['d_s'] * 1e3:.2f}", f"{g['d_o'] * 1e3:.2f}", f"{g['l_o'] * 1e3:.1f}", f"{g['delta_f']:.2f}",
            pt["found_by"]]
    nominal = rows["the paper's seat"]
    assert nominal[2:4] == [f"{p['nominal']['travel'] * 1e3:.2f}", f"{p['nominal']['tfe']:.3f}"]
    polished = sum(pt["found_by"].startswith("the polish of point") for pt in p["points"])
    words = {6: "six", 7: "seven", 8: "eight", 9: "nine", 10: "all ten"}
    assert f"The polish found {words[polished]} of the ten named points" in " ".join(OPTIMISATION.split())


def test_the_comparison_with_the_paper_is_docs_default_study_json():
    p, o, pick = STUDY["pareto"], STUDY["optimize"], STUDY["pareto"]["report_pick"]
    text = " ".join(OPTIMISATION.split())
    assert f"(the optimum above) is of the same size ({100 * (1 - o['tfe'] / o['nominal_tfe']):.1f} %)" in text
    assert f"our nominal TFE is {p['nominal']['tfe']:.3f}, not 1.050" in text
    assert (f"point {pick['point']} (the one `seatrig report` picks: max |u| {pick['max_deflection'] * 1e3:.1f} mm,"
            in text) and pick["note"] == ""
    assert (f"has TFE {100 * (pick['tfe'] / p['nominal']['tfe'] - 1):+.1f} % and travel "
            f"{100 * (pick['travel'] / p['nominal']['travel'] - 1):+.1f} % against nominal") in text
    assert pick["tfe"] < p["nominal"]["tfe"] and pick["travel"] < p["nominal"]["travel"]  # "both lower"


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
    # the other CPU's travel of the paper's seat (docs/model.md §14) is quoted once, as that
    other = "14.88"
    assert sum(text.count(other) for text in (README, *PAGES.values())) == 1
    assert f"The paper's seat's travel was {other} mm on the CPU that wrote these pages before" in " ".join(MODEL.split())


def test_the_readme_is_short_and_gives_the_two_commands_ci_runs():
    assert len(README.splitlines()) <= 150  # the rest is the site (docs/)
    assert "\npip install . && seatrig pareto --out results\n" in README
    assert '\npip install ".[test]" && pytest -q\n' in README
    assert 'pip install ".[test]" && pytest -q\n' in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def _medians_as_quoted(data: dict, floor: str, run: str) -> str:
    """How docs/optimisation.md quotes a front-quality run's medians: HV, staircase gap over the
    limits, named points at their travel, evaluations, wall time in the study."""
    m = data["excitations"][floor]["summary"][run]
    return (f"on the {floor} floor {100 * m['median_hv_fraction']:.2f} %, "
            f"{m['median_staircase_gap_over_limits_percent']:+.2f} %, "
            f"{m['median_worst_named_point_excess_at_its_travel_percent']:+.2f} %, "
            f"{m['median_evaluations']:.0f} evaluations, {m['median_wall_s']:.1f} s")


def test_the_surrogate_measurement_table_is_docs_front_quality_surrogate_json():
    """The table gives the medians over the seeds of docs/front_quality_surrogate.json's runs."""
    data = json.loads((ROOT / "docs" / "front_quality_surrogate.json").read_text(encoding="utf-8"))
    names = {"ε-constraint, budget 80 per limit, polish 8 per limit": "epsilon-10p-b80-hv0.001x24-fill96-polish8",
             "surrogate, budget 600, `--polish 0` (the previous default)": "surrogate-10p-b600-hv0.001x24-fill96",
             "**surrogate, budget 600, polish 8 per limit (the default)**":
                 "surrogate-10p-b600-hv0.001x24-fill96-polish8"}
    rows = _table(OPTIMISATION, "| excitation | run | evaluations | wall in the study (s) | HV / best-known | staircase")
    assert len(rows) == 2 * len(names)
    for floor, run, evaluations, wall, hv, gap, named, at_travel, subsets in rows:
        median = data["excitations"][floor]["summary"][names[run]]
        assert median["runs"] == 3
        assert float(evaluations.strip("*")) == median["median_evaluations"]
        assert float(wall.strip("*")) == round(median["median_wall_s"], 1)
        assert _percent(hv.strip("*")) == round(100 * median["median_hv_fraction"], 2)
        assert _percent(gap) == round(median["median_staircase_gap_over_limits_percent"], 2)
        assert _percent(named) == round(median["median_worst_limit_excess_vs_best_known_percent"], 2)
        assert _percent(at_travel) == round(median["median_worst_named_point_excess_at_its_travel_percent"], 2)
        shares = [float(v) for v in subsets.replace("%", "").split("/")]
        assert shares == [round(100 * median["median_best_subset_hv_fraction"][k], 2) for k in ("10", "20", "50")]
    # the default is what the table calls the default, and its polish is the code's default
    from seatrig.optimisation.polish import DEFAULT_POLISH_PER_LIMIT
    assert names["**surrogate, budget 600, polish 8 per limit (the default)**"].endswith(
        f"-polish{DEFAULT_POLISH_PER_LIMIT}")
    for floor, text in (("default", "100.94 % of it on the default floor"), ("shock", "100.69 % on the shock floor")):
        found = data["excitations"][floor]
        share = 100 * found["union_of_every_run_hypervolume"] / found["best_known_hypervolume"]
        assert f"{share:.2f} %" in text and text in " ".join(OPTIMISATION.split())
    # the targets paragraph quotes the default's medians on both floors, and every seed meets them
    text = " ".join(OPTIMISATION.split())
    default_name = names["**surrogate, budget 600, polish 8 per limit (the default)**"]
    for floor in ("default", "shock"):
        quoted = _medians_as_quoted(data, floor, default_name)
        assert quoted in text, quoted
        for run in (r for r in data["excitations"][floor]["runs"] if r["name"] == default_name):
            assert run["hv_fraction"] >= 0.995 and run["staircase_gap_over_limits"]["percent"] <= 0.5
            assert run["worst_named_point_excess_at_its_travel_percent"] <= 0.25 and run["evaluations"] <= 800
    worst = lambda floor, key: max(  # noqa: E731
        key(r) for r in data["excitations"][floor]["runs"] if r["name"] == default_name)
    assert (f"The worst seeds: on the default floor a staircase gap of "
            f"{worst('default', lambda r: r['staircase_gap_over_limits']['percent']):+.2f} % and named points "
            f"{worst('default', lambda r: r['worst_named_point_excess_at_its_travel_percent']):+.2f} % at their travel, "
            f"on the shock floor {-100 * worst('shock', lambda r: -r['hv_fraction']):.2f} % of the HV") in text
    # the measurement ran on the machine of the default study: its seed 0 is that study
    seed0 = [r for r in data["excitations"]["default"]["runs"] if r["name"] == default_name and r["seed"] == 0][0]
    assert seed0["evaluations"] == STUDY["pareto"]["evaluations"]
    # the measurement on the other CPU, quoted as medians
    other = json.loads((ROOT / "docs" / "front_quality_surrogate_other_cpu.json").read_text(encoding="utf-8"))
    assert "the default gave, as medians, " in text
    for floor in ("default", "shock"):
        quoted = _medians_as_quoted(other, floor, default_name)
        assert quoted in text, quoted
    assert other["machine"]["mujoco"] == "4.1.0" and "MuJoCo 4.1.0" in text
    mine = lambda floor: [r for r in other["excitations"][floor]["runs"] if r["name"] == default_name]  # noqa: E731
    assert (f"(a named point {max(r['worst_named_point_excess_at_its_travel_percent'] for r in mine('default')):+.2f} % "
            f"at its travel and a staircase gap of "
            f"{max(r['staircase_gap_over_limits']['percent'] for r in mine('default')):+.2f} % on the default floor, "
            f"{100 * min(r['hv_fraction'] for r in mine('shock')):.2f} % of the HV on the shock floor)") in text
    default = data["excitations"]["default"]["summary"]
    large = (f"reach {100 * default['epsilon-10p-b240-nohv-fill0']['median_hv_fraction']:.2f} % (ε 10 × 240) and "
             f"{100 * default['comocma-10p-b2400-nohv-fill0']['median_hv_fraction']:.2f} % (COMO-CMA-ES 2400)")
    assert large in " ".join(OPTIMISATION.split())


def test_the_method_paragraphs_give_the_code_s_constants():
    """The surrogate's and the polish's descriptions in docs/optimisation.md state the code's constants."""
    from seatrig.optimisation import polish, surrogate
    text = " ".join(OPTIMISATION.split())
    spaced = lambda n: f"{n:,}".replace(",", " ")  # noqa: E731
    assert f"a scrambled Sobol start of {surrogate.INITIAL} designs" in text
    assert f"a pool of {spaced(surrogate.GLOBAL_POOL)} Sobol points and {spaced(surrogate.LOCAL_POOL)} points" in text
    assert f"with a window of eight rounds ({surrogate.HV_WINDOW_ROUNDS * 8})" in text
    assert surrogate.HV_WINDOW_ROUNDS == 8
    assert f"default {polish.DEFAULT_POLISH_PER_LIMIT} evaluations per travel limit" in text
    assert f"{polish.DRAWS} Gaussian draws around the archive's best design" in text
    assert f"standard deviation {polish.SIGMA0:g} of the unit box" in text
    assert f"widens by {polish.UP:g} after" in text and f"narrows by {polish.DOWN:g} otherwise" in text
    assert f"({polish.SIGMA_RANGE[0]:g} to {polish.SIGMA_RANGE[1]:g})" in text


def test_the_last_bits_paragraph_is_docs_input_sensitivity_json():
    """docs/model.md §14 "Last bits" quotes benchmarks/input_sensitivity.py's run, which measured
    the designs docs/default_study.json names."""
    data, text = SENSITIVITY, " ".join(MODEL.split())
    rows = {row["design_name"]: row for row in data["designs"]}
    seat = rows["the paper's seat"]
    assert f"on {data['perturbations']} copies of the default excitation" in text
    assert (f"TFE spreads by up to {data['max_tfe_spread_percent']:.2f} % (the paper's seat, δ_f = 1; a median of "
            f"{data['median_tfe_spread_percent']:.2f} %), travel by up to {data['max_travel_spread_percent']:.1f} % "
            f"(the paper's seat: {seat['travel_range'][0] * 1e3:.2f} to {seat['travel_range'][1] * 1e3:.2f} mm; a "
            f"median of {data['median_travel_spread_percent']:.2f} %)") in text
    assert max(rows.values(), key=lambda r: r["tfe_spread_percent"]) is seat
    assert max(rows.values(), key=lambda r: r["travel_spread_percent"]) is seat
    assert f"is {seat['travel'] * 1e3:.2f} mm here" in text
    points = [row for row in data["designs"] if row["travel_limit"] is not None]
    over = max(points, key=lambda r: r["over_the_limit_percent"])
    assert (f"{data['named_points_over_their_limit']} of the {len(points)} go over it on some of the changed copies, "
            f"by up to {data['max_over_the_limit_percent']:.1f} % (the stiffest, at {over['travel_limit'] * 1e3:.2f} mm)"
            ) in text
    assert over is min(points, key=lambda r: r["travel_limit"])
    # the designs are the default study's named points, as the docs' studies file has them
    assert [row["design"] for row in points] == [p["design"] for p in STUDY["pareto"]["points"]]


def test_the_default_study_s_wall_time_is_docs_pareto_wall_time_json():
    data = json.loads((ROOT / "docs" / "pareto_wall_time.json").read_text(encoding="utf-8"))
    seeds = ", ".join(f"{r['wall_s']:.1f}" for r in data["runs"])
    assert [r["seed"] for r in data["runs"]] == [0, 1, 2] and data["method"] == STUDY["pareto"]["method"]
    assert data["runs"][0]["evaluations"] == STUDY["pareto"]["evaluations"]  # the same machine as the study
    text = " ".join(OPTIMISATION.split())
    assert (f"the whole command took {data['wall_s']:.1f} s wall (median of seeds 0, 1, 2: {seeds} s, "
            f"{data['evaluations']:.0f} evaluations in the median") in text
    assert f"and {data['wall_s']:.1f} s for the whole command" in text
    assert (f"| **{data['wall_s']:.1f} s**, {data['evaluations']:.0f} evaluations (`bench.measure_pareto`, seeds 0–2: "
            f"{seeds} s") in PERFORMANCE
    assert data["wall_s"] <= 60 and data["evaluations"] <= 800  # the targets the row states


def test_the_short_records_paragraph_is_docs_short_records_json():
    data = json.loads((ROOT / "docs" / "short_records.json").read_text(encoding="utf-8"))
    full, r10, r20 = data["records"]
    assert (full["duration_s"], r10["duration_s"], r20["duration_s"]) == (60.0, 10.0, 20.0)
    text = " ".join(OPTIMISATION.split())
    assert f"simulates the {data['designs']} designs of the default study nearest its front" in text
    assert (f"A 10 s record costs {r10['cost_vs_full']:.2f} of the full one, and it orders TFE well "
            f"({100 * r10['tfe_misordered_pairs']:.1f} % of the {r10['tfe_pairs_compared']} pairs 0.1–1 % apart the wrong "
            f"way; TFE bias {r10['tfe_bias_percent']:+.2f} %, spread {r10['tfe_spread_percent']:.2f} % after it)") in text
    assert (f"travel is {r10['travel_bias_percent']:+.1f} % off with a spread of {r10['travel_spread_percent']:.1f} % after "
            f"the bias ({r20['travel_spread_percent']:.1f} % at 20 s)") in text
    # the reason given holds: the short records' travel error is well over 1 %
    assert min(r10["travel_spread_percent"], r20["travel_spread_percent"]) > 1.0
