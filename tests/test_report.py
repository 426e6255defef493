"""`seatrig report` end to end on a short excitation and a tiny budget."""

import base64
import csv
import json
import re
import shutil
from html import unescape
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from seatrig import Parameters, iso2631, report, robustness, simulate
from seatrig import excitation as ex
from seatrig.cli import build_parser, main
from seatrig.errors import SimulationDiverged
from seatrig.report import page, study

ARGS = ["--duration", "6", "--budget", "8", "--points", "3"]


class Page(HTMLParser):
    """What a reader sees of the page: sections, tables (rows of cell texts) and the text of
    elements with an id, all by id; the images' sources."""

    def __init__(self, text: str):
        super().__init__()
        self.sections, self.tables, self.texts, self.images, self.row_classes = [], {}, {}, [], {}
        self._table = self._row = self._cell = None
        self._open: list[tuple[str, str | None]] = []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "section":
            self.sections.append(attrs.get("id"))
        if tag == "img":
            self.images.append(attrs.get("src", ""))
            return
        if tag == "table":
            self._table = attrs.get("id")
            self.tables[self._table] = []
            self.row_classes[self._table] = []
        elif tag == "tr" and self._table is not None:
            self._row = []
            self.tables[self._table].append(self._row)
            self.row_classes[self._table].append(attrs.get("class"))
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []
        self._open.append((tag, attrs.get("id")))
        if attrs.get("id"):
            self.texts[attrs["id"]] = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "table":
            self._table = self._row = None
        while self._open:
            if self._open.pop()[0] == tag:
                break

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)
        for _, element_id in self._open:
            if element_id:
                self.texts[element_id] += data

    def text(self, element_id: str) -> str:
        return " ".join(self.texts[element_id].split())


def _run(out, *extra) -> tuple:
    assert main(["report", "--out", str(out), *extra]) == 0
    return out, json.loads((out / "report.json").read_text()), (out / "report.html").read_text()


@pytest.fixture(scope="module")
def report_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("report"), *ARGS)


@pytest.fixture(scope="module")
def seat_test_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("seat_test") / "st"
    assert main(["seat-test", "--class", "EM8", "--runs", "2", "--duration", "16", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def changed_run(tmp_path_factory, seat_test_folder):
    """A run with --set F_fs (and a finer step): what depends on the run must follow it; and
    with a seat test's section."""
    out = tmp_path_factory.mktemp("report_changed")
    return _run(out, "--duration", "5", "--budget", "8", "--points", "2", "--set", "F_fs=100",
                "--timestep", "0.0005", "--workers", "1", "--seat-test", str(seat_test_folder))


def test_the_front_s_best_subsets_are_a_sentence_of_their_own(report_run):
    _, data, html = report_run
    text = " ".join(unescape(re.sub(r"<[^>]+>", " ", html)).split())
    subsets = data["pareto"]["front_measures"]["best_subsets"]
    assert "within its travel limit. The best " + ", ".join(str(b["k"]) for b in subsets) + " of its designs keep" in text


def test_a_seat_test_becomes_a_section_with_its_own_numbers(changed_run, report_run, seat_test_folder):
    out, data, html = changed_run
    summary = json.loads((seat_test_folder / "seat_test.json").read_text())
    assert data["seat_test"] == summary
    parsed = Page(html)
    assert parsed.sections == [s.replace("_", "-") for s in page.sections_of(data)]
    assert parsed.sections.index("seat-test") == parsed.sections.index("criterion-comparison") + 1
    assert float(parsed.text("seat-test-seat")) == round(summary["seat_percent"], 2)
    rows = parsed.tables["seat-test-runs"]
    assert [float(r[3]) for r in rows[1:-1]] == [round(run["seat_percent"], 2) for run in summary["runs"]]
    for key in ("seat_test_input_psd", "seat_test_transmissibility", "seat_test_damping"):
        embedded = base64.b64encode((out / data["figures"][key]).read_bytes()).decode("ascii")
        assert f"data:image/png;base64,{embedded}" in parsed.images
    assert "seat-test" not in Page(report_run[2]).sections  # no seat test given, no section


def test_table3_in_the_html_equals_the_json(report_run):
    _, data, html = report_run
    table = Page(html).tables["table3-values"]
    simulated = dict(zip(study.TABLE_COLUMNS, table[1][1:]))
    measured = dict(zip(study.TABLE_COLUMNS, table[2][1:]))
    assert table[1][0] == "this simulation" and table[2][0] == "paper (measured)"
    for key, text in simulated.items():
        assert float(text) == data["table"][key], key
    assert measured["conventional_tfe"] == "1.050" and measured["optimised_travel_mm"] == "14.8"
    assert measured["tfe_improvement_percent"] == "14.2" and measured["travel_improvement_percent"] == "18.6"


def test_the_numbers_are_the_simulation(report_run):
    _, data, _ = report_run
    noise = ex.band_limited_noise(duration=6.0)
    conventional = simulate(Parameters.nominal(), noise)
    optimised = simulate(Parameters.nominal().with_design(**data["optimised"]["design"]), noise)
    raw = data["table_raw"]
    assert raw["conventional_tfe"] == pytest.approx(conventional.tfe, rel=1e-12)
    assert raw["optimised_travel_mm"] == pytest.approx(optimised.travel * 1e3, rel=1e-12)
    assert raw["tfe_improvement_percent"] == pytest.approx(100 * (1 - optimised.tfe / conventional.tfe), rel=1e-12)
    for key, value in raw.items():
        assert data["table"][key] == round(value, 3 if key.endswith("tfe") else (2 if key.endswith("mm") else 1))


def test_the_optimised_design_is_chosen_as_the_paper_does(report_run):
    """The lowest-TFE point without buffer contact; where every point touches the buffers,
    the one with the smallest deflection, and the note says so (either way, checked)."""
    _, data, _ = report_run
    p = Parameters.nominal()
    noise = ex.band_limited_noise(duration=6.0)
    runs = {pt["point"]: simulate(p.with_design(**pt["design"]), noise) for pt in data["pareto"]["points"]}
    chosen = data["optimised"]["pareto_point"]
    inside = [n for n, r in runs.items() if not r.buffer_contact]
    if inside:
        assert data["selection_note"] == ""
        assert chosen == min(inside, key=lambda n: runs[n].tfe)
        assert data["optimised"]["max_deflection"] <= p.q_C and not data["optimised"]["buffer_contact"]
    else:
        deflection = {n: float(np.max(np.abs(r.u))) for n, r in runs.items()}
        assert chosen == min(deflection, key=deflection.get)
        assert data["optimised"]["buffer_contact"]
        assert f"smallest deflection ({deflection[chosen] * 1e3:.2f} mm)" in data["selection_note"]
    assert data["optimised"]["tfe"] == pytest.approx(runs[chosen].tfe, rel=1e-12)


SELECTION_DESIGNS = {2: dict(d_s=2.2e-3, d_o=0.7e-3, l_o=30e-3, delta_f=1.0),  # stiff: inside the free travel
                     4: dict(d_s=2.0e-3, d_o=0.8e-3, l_o=20e-3, delta_f=1.0),
                     5: dict(d_s=2.2e-3, d_o=0.9e-3, l_o=13e-3, delta_f=0.8),
                     7: dict(d_s=1.407e-3, d_o=0.836e-3, l_o=5.01e-3, delta_f=0.277),  # lowest TFE, on the buffers
                     8: dict(d_s=1.6e-3, d_o=1.2e-3, l_o=5e-3, delta_f=0.3)}


@pytest.mark.parametrize("numbers", [(2, 4, 5, 7, 8), (7, 8)], ids=["some-inside", "all-on-the-buffers"])
def test_the_selection_rule(numbers):
    """Against the rule worked out here from each point's own simulation: the lowest-TFE
    point without buffer contact, else the smallest deflection with a note."""
    p = Parameters.nominal()
    noise = ex.band_limited_noise(duration=6.0)
    runs = {n: simulate(p.with_design(**SELECTION_DESIGNS[n]), noise) for n in numbers}
    front = {"points": [{"point": n, "design": SELECTION_DESIGNS[n], "tfe": runs[n].tfe, "travel": runs[n].travel,
                         "travel_limit": runs[n].travel} for n in numbers]}
    inside = [n for n in numbers if float(np.max(np.abs(runs[n].u))) <= p.q_C]
    chosen, result, note = report.select_optimised(front, p, noise)
    if inside:
        assert runs[7].tfe < min(runs[n].tfe for n in inside)  # the rule must skip point 7
        assert chosen["point"] == min(inside, key=lambda n: runs[n].tfe) and note == ""
    else:
        deflection = {n: float(np.max(np.abs(runs[n].u))) for n in numbers}
        assert chosen["point"] == min(deflection, key=deflection.get)
        assert f"smallest deflection ({deflection[chosen['point']] * 1e3:.2f} mm)" in note
    assert result.tfe == runs[chosen["point"]].tfe


def test_the_pareto_points_keep_the_studys_numbers(report_run):
    """One numbering: the page, report.json and the figure use pareto.csv's `point`."""
    out, data, html = report_run
    with open(out / "pareto" / "pareto.csv", newline="") as f:
        rows = {int(r["point"]): r for r in csv.DictReader(f)}
    kept = [pt["point"] for pt in data["pareto"]["points"]]
    assert kept and set(kept) <= set(rows)
    for pt in data["pareto"]["points"]:
        assert float(rows[pt["point"]]["tfe"]) == pytest.approx(pt["tfe"], rel=1e-12)
        assert float(rows[pt["point"]]["d_s"]) == pytest.approx(pt["design"]["d_s"], rel=1e-12)
    chosen = data["optimised"]["pareto_point"]
    assert float(rows[chosen]["d_o"]) == pytest.approx(data["optimised"]["design"]["d_o"], rel=1e-12)
    parsed = Page(html)
    table = parsed.tables["pareto-points"]
    assert [int(r[0]) for r in table[1:]] == kept
    assert parsed.row_classes["pareto-points"][1 + kept.index(chosen)] == "selected"
    assert f"Pareto point {chosen} " in parsed.text("selection")
    assert kept == sorted(rows)  # pareto.csv holds the kept points, under the same numbers
    removed = [pt["point"] for pt in data["pareto"]["removed"]]
    assert set(kept).isdisjoint(removed) and set(kept + removed) <= set(range(1, data["settings"]["points"] + 1))
    for n in removed:
        assert f"point {n} (" in parsed.text("pareto-removed")


def test_every_section_renders_the_runs_numbers(report_run):
    _, data, html = report_run
    parsed = Page(html)
    assert parsed.sections == [s.replace("_", "-") for s in page.SECTIONS]
    # the Pareto points: study number, travel limit, travel, TFE, design in mm
    for row, pt in zip(parsed.tables["pareto-points"][1:], data["pareto"]["points"], strict=True):
        assert row[2] == f"{pt['travel'] * 1e3:.2f}" and row[3] == f"{pt['tfe']:.4f}"
        assert float(row[1]) == pytest.approx(pt["travel_limit"] * 1e3, rel=1e-3)
        assert float(row[4]) == pytest.approx(pt["design"]["d_s"] * 1e3, rel=1e-3)
        assert float(row[7]) == pytest.approx(pt["design"]["delta_f"], rel=1e-3)
    # design variables: conventional and optimised in the shown unit
    design = {r[0]: r for r in parsed.tables["design-variables-table"][1:]}
    assert set(design) == set(data["optimised"]["design"])
    for name, value in data["optimised"]["design"].items():
        scale = 1e3 if design[name][1] == "mm" else 1.0
        assert float(design[name][3]) == pytest.approx(value * scale, rel=1e-3)
        assert float(design[name][2]) == pytest.approx(data["conventional"]["design"][name] * scale, rel=1e-3)
    # lab: the identified figures of both designs beside the model's
    lab = {r[0]: r[1:] for r in parsed.tables["lab-figures"][1:]}
    for (title, key, model), cells in zip(page.LAB_ROWS, lab.values(), strict=True):
        expected = [data["lab"]["conventional"][key], data["lab"]["conventional"][model],
                    data["lab"]["optimised"][key], data["lab"]["optimised"][model]]
        assert [float(c) for c in cells] == pytest.approx(expected, rel=1e-4), title
    assert "triangle 0.1 Hz 15 mm (whole suspension)" in html and data["lab_tests_text"] in html
    # robustness: each design in each case, worst TFE, tolerance p95 and exceedance
    rb = data["robustness"]
    rows = {r[0]: r[1:] for r in parsed.tables["robustness-table"][1:]}
    assert list(rows) == list(rb["designs"])
    for label, row in rb["designs"].items():
        cells = rows[label]
        for i, case in enumerate(row["cases"]):
            assert cells[2 * i] == f"{case['tfe']:.3f}" and cells[2 * i + 1] == f"{case['travel'] * 1e3:.2f}"
        assert cells[-3] == f"{row['worst_tfe']:.3f}"
        assert float(cells[-2]) == pytest.approx(row["tolerances"]["tfe_p95"], rel=1e-3)
        assert cells[-1].startswith(f"{row['tolerances']['p_exceed']['estimate']:.2f} [")
    # parameters and how to rerun
    params = {r[0]: r[1] for r in parsed.tables["parameters-table"][1:]}
    assert float(params["F_fs"]) == data["parameters"]["F_fs"] and float(params["k12"]) == data["parameters"]["k12"]
    rerun = {r[0]: r[1] for r in parsed.tables["rerun-table"]}
    assert rerun["seed"] == "0" and rerun["Pareto points"] == "3" and rerun["budget per point"] == "8"
    assert rerun["version mujoco"] == data["versions"]["mujoco"]
    assert parsed.text("rerun-command") == data["rerun_command"]
    assert "--duration 6 --points 3 --budget 8 --seed 0" in data["rerun_command"]


def test_the_page_is_self_contained_and_records_how_to_rerun(report_run):
    out, data, html = report_run
    embedded = []
    for src in Page(html).images:
        kind, _, payload = src.partition(",")
        assert kind == "data:image/png;base64"
        embedded.append(base64.b64decode(payload))
    # every figure file is on the page (the front alone is panel (a) of the Pareto figure)
    figures = {key: (out / path).read_bytes() for key, path in data["figures"].items() if key != "pareto_front"}
    assert sorted(embedded) == sorted(figures.values()) and len(embedded) == 7
    assert "pareto_hypervolume" in data["figures"]  # the front's HV after n evaluations
    # the best 10-, 20-, 50-design subsets' share of the front's HV, in the JSON and on the page
    subsets = data["pareto"]["front_measures"]["best_subsets"]
    assert [b["k"] for b in subsets] == [10, 20, 50]
    assert all(f"{100 * b['fraction_of_front']:.2f}" in Page(html).text("pareto-hypervolume") for b in subsets)
    assert all(image[:8] == b"\x89PNG\r\n\x1a\n" for image in embedded)
    assert not re.search(r'(src|href)="(?!data:)', html), "the page refers to an outside file"
    for word in ("mujoco", "numpy", "matplotlib", "cma"):
        assert word in data["versions"]
    assert data["settings"]["seed"] == 0 and data["excitation"]["duration_s"] == pytest.approx(6.0)
    assert data["excitation"]["fingerprint"] in html
    assert "N/m" in html and "paper Table 2" in html  # parameters with units and sources
    assert set(data["lab"]) == {"conventional", "optimised"}
    assert data["lab"]["conventional"]["spring_rate"] == pytest.approx(Parameters.nominal().spring_rate, rel=0.02)


def test_the_comparison_says_what_is_true_of_the_run(report_run):
    _, data, html = report_run
    t = data["table"]
    sentence = data["comparison_sentence"]
    if t["tfe_improvement_percent"] > 0 and t["travel_improvement_percent"] > 0:
        assert sentence.startswith("Both criteria improve, as in the paper")
    elif t["tfe_improvement_percent"] > 0:
        assert sentence.startswith("The direction of the change differs from the paper's for the travel")
    elif t["travel_improvement_percent"] > 0:
        assert sentence.startswith("The direction of the change differs from the paper's for TFE")
    else:
        assert sentence.startswith("Neither criterion improves here")
    assert (f"TFE {t['conventional_tfe']:.3f} → {t['optimised_tfe']:.3f} (improvement "
            f"{t['tfe_improvement_percent']:.1f} %)") in sentence
    assert f"s_tx {t['conventional_travel_mm']:.2f} → {t['optimised_travel_mm']:.2f} mm" in sentence
    assert "a 6 s 'band_limited_noise' excitation" in sentence
    assert "Every parameter has the paper's value" in sentence  # a run of the nominal seat
    assert f"simulated Pareto point {data['optimised']['pareto_point']} itself" in sentence
    assert "restored as v_s = 0.001 m/s, a_f = 2450 N/(m kg), b_f = 161000 N/m" in sentence
    assert "sgn(F_fa) (Karnopp) where the extracted text reads sgn(w)" in sentence
    assert data["changed_parameters"] == []
    assert "changed-parameters" not in Page(html).texts
    for reason in data["comparison"]["reasons"]:
        assert reason in unescape(html)


def test_a_changed_parameter_changes_the_text_and_the_tolerance(changed_run):
    _, data, html = changed_run
    parsed = Page(html)
    rb = data["robustness"]
    assert rb["tolerances"]["F_fs"] == pytest.approx(10.0, rel=1e-12)  # 10 % of the run's 100 N
    assert "F_fs ±10 % (±10 N)" in parsed.text("tolerances") and "15 N" not in parsed.text("tolerances")
    assert data["changed_parameters"] == [{"name": "F_fs", "value": 100.0, "nominal": 150.0, "unit": "N",
                                           "text": "F_fs = 100 N (paper 150 N)"}]
    assert parsed.text("changed-parameters") == "Changed from the paper's values for this run: F_fs = 100 N (paper 150 N)."
    assert "Changed from the paper's values for this run: F_fs = 100 N (paper 150 N)." in data["comparison_sentence"]
    assert "Every parameter has the paper's value" not in data["comparison_sentence"]
    assert "--set F_fs=100.0" in data["rerun_command"] and "--timestep 0.0005" in data["rerun_command"]


def test_a_changed_seat_is_the_base_of_every_design_the_report_shows(changed_run):
    # (lab --compare built the optimised design on the paper's seat: a breakaway of 0.204 x 150 N, not x 100 N)
    from seatrig.engineering import engineering_figures
    _, data, html = changed_run
    seat = Parameters.nominal().replace(F_fs=100.0)
    for label, design in (("conventional", data["conventional"]["design"]), ("optimised", data["optimised"]["design"])):
        expected = engineering_figures(seat.with_design(**design))
        assert data[label]["engineering"] == expected
        assert data["lab"][label]["breakaway_force_model"] == pytest.approx(expected["breakaway_friction_force_N"],
                                                                           rel=1e-12)
    rows = Page(html).tables["engineering-table"]
    assert rows[4][2:] == [f"{data[k]['engineering']['breakaway_friction_force_N']:.4g}"
                           for k in ("conventional", "optimised")]


def test_the_tolerance_monte_carlo_runs_with_the_reports_timestep(changed_run):
    """Recomputed here sample by sample with simulate() at the run's 0.5 ms step."""
    _, data, _ = changed_run
    rb = data["robustness"]
    p = Parameters.nominal().replace(F_fs=100.0)
    floor = ex.band_limited_noise(duration=5.0, sample_rate=2000.0)
    samples = robustness.draw_samples(p, rb["tolerances"], rb["samples"], data["settings"]["seed"])

    def p95(step):
        return float(np.percentile([simulate(s, floor, timestep=step).tfe for s in samples], 95))

    at_run_step = p95(0.0005)
    assert abs(at_run_step - p95(0.001)) > 1e-6  # the step matters, so the check below can fail
    assert rb["designs"]["conventional"]["tolerances"]["tfe_p95"] == pytest.approx(at_run_step, rel=1e-12)


@pytest.mark.slow
def test_a_failed_nominal_evaluation_is_said_not_formatted(tmp_path, monkeypatch):
    """The study's evaluations of the nominal design fail, the candidates' do not: the report
    still comes out and says what failed (it used to format None and crash)."""
    from seatrig import evaluation
    nominal = Parameters.nominal().design

    def failing_nominal(real):
        def simulate(parameters, excitation, timestep):
            if parameters.design == nominal and parameters.m2 == Parameters.nominal().m2:
                raise SimulationDiverged("simulation diverged at t = 0.123 s: stand-in fault")
            return real(parameters, excitation, timestep)
        return simulate

    # both ways an evaluation simulates: in full (the designs written out) and criteria only
    monkeypatch.setattr(evaluation, "simulate", failing_nominal(evaluation.simulate))
    monkeypatch.setattr(evaluation, "simulate_criteria", failing_nominal(evaluation.simulate_criteria))
    data = report.build_report(Parameters.nominal(), ex.band_limited_noise(duration=5.0), tmp_path / "r", points=2,
                               budget=8, tolerance_samples=2)
    html = (tmp_path / "r" / "report.html").read_text()
    parsed = Page(html)
    assert data["pareto"]["nominal"]["tfe"] is None
    assert "evaluation of the nominal design failed" in data["pareto"]["nominal"]["error"]
    assert "evaluation of the nominal design failed" in parsed.text("pareto-nominal")
    conventional = data["robustness"]["designs"]["conventional"]
    assert conventional["worst_tfe"] is None and "stand-in fault" in conventional["error"]
    row = {r[0]: r[1:] for r in parsed.tables["robustness-table"][1:]}["conventional"]
    assert row[0] == page.MISSING and row[-3] == page.MISSING
    assert "conventional: case 'paper': simulation diverged at t = 0.123 s: stand-in fault" in unescape(html)


def test_a_diverging_conventional_design_is_reported_as_diverged(tmp_path, monkeypatch, capsys):
    def diverging(parameters, excitation, timestep):
        raise SimulationDiverged("simulation diverged at t = 1.000 s: stand-in")

    monkeypatch.setattr(study, "simulate", diverging)
    assert main(["report", "--out", str(tmp_path / "r"), *ARGS]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) > 0 and err[-1].startswith("seatrig: the conventional (nominal) design diverged")
    assert "Traceback" not in "\n".join(err)
    assert not (tmp_path / "r" / "report.html").exists()


def test_the_model_choices_follow_the_runs_options():
    nominal = study.model_choices(Parameters.nominal())
    assert any("sgn(F_fa) (Karnopp) where the extracted text reads sgn(w)" in c for c in nominal)
    assert any("left out (zeta_extra = 0)" in c for c in nominal)
    assert not any("floor" in c for c in nominal)
    other = study.model_choices(Parameters.nominal().replace(breakaway_sign="velocity", zeta_extra=0.5,
                                                             hands_reference="floor", v_s=2e-3))
    assert not any("sgn(F_fa)" in c for c in other)  # as extracted: nothing to say
    assert any("is zeta_extra = 0.5" in c for c in other) and any("against the floor" in c for c in other)
    assert any("v_s = 0.002 m/s" in c for c in other)
    changed = [c["text"] for c in study.changed_parameters(Parameters.nominal().replace(zeta_extra=0.5,
                                                                                         hands_reference="floor"))]
    assert changed == ["zeta_extra = 0.5 (paper 0)", "hands_reference = floor (paper inertial)"]


def test_the_report_runs_where_pareto_runs():
    """Same engine options and defaults as `pareto`; a negative seed is refused when read."""
    parser = build_parser()
    report_args = parser.parse_args(["report"])
    pareto_args = parser.parse_args(["pareto", "--out", "x"])
    for option in ("workers", "scheduler", "dask_local"):
        assert getattr(report_args, option) == getattr(pareto_args, option), option
    assert report_args.workers is None  # every core
    assert parser.parse_args(["report", "--scheduler", "tcp://h:8786"]).scheduler == "tcp://h:8786"
    assert parser.parse_args(["report", "--dask-local", "2"]).dask_local == 2


@pytest.mark.parametrize("options, named", [(["--seed", "-1"], "--seed: '-1' must be >= 0"),
                                            (["--workers", "2", "--dask-local", "2"], "not allowed with")])
def test_a_negative_seed_or_two_engines_are_refused_when_read(tmp_path, capsys, options, named):
    with pytest.raises(SystemExit) as stop:
        main(["report", "--out", str(tmp_path / "a"), *options])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err
    assert not (tmp_path / "a").exists()


def test_the_page_escapes_text_of_the_run(report_run, tmp_path):
    out, data, _ = report_run
    hostile = dict(data, selection_note="<script>alert(1)</script> & co")
    html = page.render_page(hostile, out)
    assert "<script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt; &amp; co" in html


def test_resume_on_another_excitation_is_refused(report_run, capsys):
    out, _, _ = report_run
    before = (out / "report.json").read_bytes()
    assert main(["report", "--out", str(out), "--duration", "5", "--budget", "8", "--points", "3", "--resume"]) == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if line.startswith("seatrig: error")]
    assert len(errors) == 1 and "another excitation" in errors[0]
    assert (out / "report.json").read_bytes() == before  # nothing half-written, nothing replaced


def test_resume_in_a_pareto_folder_of_another_excitation_is_refused(report_run, tmp_path, capsys):
    out, _, _ = report_run
    copy = tmp_path / "copy"
    shutil.copytree(out / "pareto", copy / "pareto")  # the study without the report
    assert main(["report", "--out", str(copy), "--duration", "5", "--budget", "8", "--points", "3", "--resume"]) == 2
    assert "excitation" in capsys.readouterr().err
    assert not (copy / "report.html").exists()


def test_bad_inputs_exit_2(tmp_path, capsys):
    assert main(["report", "--out", str(tmp_path / "a"), "--points", "1"]) == 2
    assert main(["report", "--out", str(tmp_path / "b"), "--duration", "6", "--excitation", "x.csv"]) == 2
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["report", "--out", str(blocker / "sub"), *ARGS]) == 2
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_robustness_section_compares_across_cases_and_tolerances(report_run):
    _, data, html = report_run
    rb = data["robustness"]
    assert set(rb["designs"]) == {"conventional", "paper-style optimum", "robust optimum"}
    for row in rb["designs"].values():
        assert [c["case"] for c in row["cases"]] == ["paper", "light", "heavy"]
        assert row["worst_tfe"] == max(c["tfe"] for c in row["cases"])
        lo, hi = row["tolerances"]["p_exceed"]["ci95"]
        assert 0.0 <= lo <= row["tolerances"]["p_exceed"]["estimate"] <= hi <= 1.0
    if rb["robust_feasible"]:
        assert all(c["travel"] <= rb["travel_limit"] for c in rb["designs"]["robust optimum"]["cases"])
    else:
        assert "found no design meeting the limit" in html
    assert rb["tolerances"] == {"d_s": 0.01e-3, "d_o": 0.02e-3, "l_o": 0.2e-3, "F_fs": 15.0}
    assert "Beyond the paper: other operators and manufacturing tolerances" in html


# --- what the two seats mean for the operator ---------------------------------------------------

#: The levels of the operator table (ISO/TR 25398 fore-aft, track-type tractors), lowest first.
TR25398_LEVELS = [("dozing", 0.74), ("transfer", 0.87), ("ripping", 1.25)]


def _floor_at(noise, level):
    """The floor scaled here, independently of seatrig.exposure: its W_d RMS set to `level`."""
    if level is None:
        return noise
    s = level / iso2631.weighted_rms(noise.a, noise.sample_rate, "Wd")
    return ex.Excitation(noise.x * s, noise.v * s, noise.a * s, noise.sample_rate, {"kind": "test"})


def test_the_operator_table_against_independent_numbers(report_run):
    """Each design simulated here on a floor scaled here; a_w and VDV recomputed with
    seatrig.iso2631 (not seatrig.exposure); A(8), hours and caution zone from their formulas."""
    _, data, _ = report_run
    table = data["operator_exposure"]
    assert [(lv["name"], lv["target_floor_a_w"]) for lv in table["levels"]] == [("this run's floor", None),
                                                                                   *TR25398_LEVELS]
    noise = ex.band_limited_noise(duration=6.0)
    designs = {"conventional": Parameters.nominal(),
               "optimised": Parameters.nominal().with_design(**data["optimised"]["design"])}
    for level in table["levels"]:
        target = level["target_floor_a_w"]
        floor = _floor_at(noise, target)
        floor_aw = iso2631.weighted_rms(floor.a, floor.sample_rate, "Wd")
        if target is not None:
            assert level["floor_a_w"] == pytest.approx(target, rel=1e-3)  # the floor is scaled to the level
        assert level["floor_a_w"] == pytest.approx(floor_aw, rel=1e-9)
        assert set(level["designs"]) == set(designs)
        for label, parameters in designs.items():
            row = level["designs"][label]
            assert row["error"] is None, (level["name"], label)
            result = simulate(parameters, floor)
            seat_aw = iso2631.weighted_rms(result.a1, result.sample_rate, "Wd")
            seat_vdv = iso2631.vdv(result.a1, result.sample_rate, "Wd")
            record_s = result.a1.size / result.sample_rate  # samples x interval, as ISO 2631-1's T
            a8 = 1.4 * seat_aw * (8.0 / 8.0) ** 0.5
            assert row["a8"] == pytest.approx(a8, rel=1e-9), (level["name"], label)
            assert row["hours_to_eav"] == pytest.approx(8.0 * (0.5 / a8) ** 2, rel=1e-9)
            assert row["vdv_exposure"] == pytest.approx(1.4 * seat_vdv * (8 * 3600 / record_s) ** 0.25, rel=1e-9)
            assert row["hours_to_eav_vdv"] == pytest.approx(record_s * (9.1 / (1.4 * seat_vdv)) ** 4 / 3600,
                                                         rel=1e-9)
            assert row["seat_percent"] == pytest.approx(100 * seat_aw / floor_aw, rel=1e-9)
            assert row["seat_percent_vdv"] == pytest.approx(
                100 * seat_vdv / iso2631.vdv(floor.a, floor.sample_rate, "Wd"), rel=1e-9)
            # ISO 2631-1 Annex B at 8 h: 0.43-0.86 m/s^2 (eq. B.1), 8.5-17 m/s^1.75 (eq. B.2)
            assert row["caution_zone_a_w"] == ("below" if a8 < 0.43 else "above" if a8 > 0.86 else "within")
            vdv_e = row["vdv_exposure"]
            assert row["caution_zone_vdv"] == ("below" if vdv_e < 8.5 else "above" if vdv_e > 17 else "within")
            assert row["buffer_contact"] == result.buffer_contact
    # the seat was simulated again, not scaled: its SEAT changes with the floor's level
    own, ripping = table["levels"][0]["designs"], table["levels"][-1]["designs"]
    assert abs(own["conventional"]["seat_percent"] - ripping["conventional"]["seat_percent"]) > 0.5


def test_the_operator_table_in_the_html_equals_the_json(report_run):
    _, data, html = report_run
    parsed = Page(html)
    rows = parsed.tables["operator-exposure-table"]
    expected = [(lv, label, row) for lv in data["operator_exposure"]["levels"] for label, row in lv["designs"].items()]
    assert len(rows) == 1 + len(expected) == 9
    for cells, (level, label, row) in zip(rows[1:], expected, strict=True):
        assert cells[:3] == [level["name"], f"{level['floor_a_w']:.3f}", label]
        assert cells[3:] == [f"{row['a8']:.3f}", f"{row['hours_to_eav']:.3g}", f"{row['hours_to_eav_vdv']:.3g}",
                             f"{row['vdv_exposure']:.2f}", f"{row['seat_percent']:.1f}",
                             f"{row['seat_percent_vdv']:.1f}", row["caution_zone_a_w"], row["caution_zone_vdv"],
                             "yes" if row["buffer_contact"] else "no"]
    floors = parsed.text("operator-exposure-floors")
    assert "dozing 0.74, transfer 0.87, ripping 1.25 m/s²" in floors
    assert "applied at the floor" in floors and "simulated again" in floors
    assert f"floor RMS {data['operator_exposure']['levels'][0]['floor_a_w']:.3f} m/s²" in floors
    assert "operator-exposure-failures" not in parsed.texts


@pytest.mark.parametrize("fault, said", [(SimulationDiverged("simulation diverged at t = 2.500 s: stand-in"),
                                          "simulation diverged at t = 2.500 s: stand-in"),
                                         (ValueError("stand-in fault"), "ValueError: stand-in fault")])
def test_a_design_failing_on_a_scaled_floor_is_shown_as_missing_with_the_reason(report_run, monkeypatch, fault,
                                                                                 said):
    from seatrig.report import operator_exposure as ox
    out, data, _ = report_run
    noise = ex.band_limited_noise(duration=6.0)
    nominal = Parameters.nominal()
    best = nominal.with_design(**data["optimised"]["design"])
    conventional, optimised = simulate(nominal, noise), simulate(best, noise)
    real = ox.simulate

    def failing_on_ripping(parameters, excitation, timestep):
        if parameters == best and excitation.source.get("floor_a_w") == 1.25:
            raise fault
        return real(parameters, excitation, timestep=timestep)

    monkeypatch.setattr(ox, "simulate", failing_on_ripping)
    table = ox.operator_exposure((nominal, conventional), (best, optimised), noise, 0.001)
    failed = table["levels"][-1]["designs"]["optimised"]
    assert failed["error"] == said and failed["diverged"] == isinstance(fault, SimulationDiverged)
    assert "a8" not in failed and table["levels"][-1]["designs"]["conventional"]["error"] is None
    html = page.render_page(dict(data, operator_exposure=table), out)
    parsed = Page(html)
    rows = parsed.tables["operator-exposure-table"]
    assert rows[-1][:3] == ["ripping", "1.250", "optimised"] and rows[-1][3:] == [page.MISSING] * 9
    assert parsed.row_classes["operator-exposure-table"][-1].split() == ["failed"]
    assert rows[-2][3] == f"{table['levels'][-1]['designs']['conventional']['a8']:.3f}"
    assert parsed.text("operator-exposure-failures") == f"ripping, optimised: {said}"


# --- TFE against VDV ratio on a floor with shocks ----------------------------------------------

def test_the_criterion_comparison_in_the_html_equals_the_json(report_run):
    out, data, html = report_run
    cc = data["criterion_comparison"]
    parsed = Page(html)
    assert "criterion-comparison" in parsed.sections
    rows = parsed.tables["criterion-comparison-table"]
    assert len(rows) == 3
    for cells, (criterion, label) in zip(rows[1:], (("tfe", "optimised for TFE"), ("vdv", "optimised for VDV ratio")),
                                         strict=True):
        row = cc["designs"][criterion]
        assert cells == [label, f"{row['tfe']:.4f}", f"{row['vdv_ratio']:.4f}", f"{row['travel'] * 1e3:.2f}",
                         f"{row['max_deflection'] * 1e3:.2f}", "yes" if row["buffer_contact"] else "no",
                         f"{row['a8']:.3f}", f"{row['vdv_exposure']:.2f}", f"{row['hours_to_eav']:.3g}"]
    # both at the selected design's own travel on the documented shock floor (a limit they can meet: the
    # study's limit was below every design there, and two infeasible searches were read as a finding),
    # each minimising its own criterion
    from seatrig.report.criterion_comparison import shock_floor
    selected = Parameters.nominal().with_design(**data["optimised"]["design"])
    floor = shock_floor(ex.band_limited_noise(duration=float(ARGS[1])))
    assert cc["travel_limit"] == simulate(selected, floor).travel
    assert cc["study_travel_limit"] == data["optimised"]["travel_limit"]
    assert cc["designs"]["tfe"]["feasible"] and cc["designs"]["vdv"]["feasible"]
    assert f"{cc['travel_limit'] * 1e3:.3f} mm, the selected Pareto design's own travel" in parsed.text("criterion-comparison-floor")
    assert cc["shock_floor"]["kind"] == "shock_noise" and cc["shock_floor"]["pulses"] >= 1
    assert cc["designs"]["vdv"]["vdv_ratio"] <= cc["designs"]["tfe"]["vdv_ratio"]
    assert cc["designs"]["tfe"]["tfe"] <= cc["designs"]["vdv"]["tfe"]
    for criterion in ("tfe", "vdv"):
        saved = json.loads((out / "criteria" / criterion / "result.json").read_text())
        assert saved["criterion"] == criterion and saved["design"] == cc["designs"][criterion]["design"]
    # the sentences are the run's numbers
    findings = parsed.text("criterion-comparison-findings")
    assert f"{cc['designs']['vdv']['vdv_ratio']:.4f} against {cc['designs']['tfe']['vdv_ratio']:.4f}" in findings
    floor = parsed.text("criterion-comparison-floor")
    assert f"{cc['shock_floor']['pulses']} superposed half-sine acceleration pulses of 15 m/s²" in floor


def test_no_conclusion_about_the_criteria_is_drawn_from_a_search_that_missed_the_limit():
    from seatrig.report.criterion_comparison import findings
    row = {"design": {"d_s": 1.8e-3}, "feasible": True, "tfe": 0.9, "vdv_ratio": 0.9, "travel": 0.015,
           "max_deflection": 0.0075, "buffer_contact": False, "a8": 0.5, "vdv_exposure": 9.0, "hours_to_eav": 8.0,
           "evaluations": 80}
    table = {"travel_limit": 0.012, "q_C": 8e-3, "designs": {"tfe": {**row, "feasible": False}, "vdv": dict(row)}}
    text = " ".join(findings(table))
    # (both searches at the same least-violating design read as "the two criteria rank the designs alike")
    assert "rank the designs alike" not in text and "no conclusion about the two criteria" in text
    table["designs"]["tfe"]["feasible"] = True
    assert "rank the designs alike" in " ".join(findings(table))


def test_ctrl_c_in_a_report_gives_the_resume_hint_and_ignores_later_interrupts(tmp_path, monkeypatch, capsys):
    """Like optimize/pareto: status 130, the hint names the folder, and from then on SIGINT is
    ignored, so a late or second one cannot end the process by the signal (status -2)."""
    import signal

    from seatrig import report
    from seatrig.cli import build_parser

    def stopped(parameters, excitation, out_dir, **kwargs):
        (Path(out_dir) / "pareto").mkdir(parents=True)
        (Path(out_dir) / "pareto" / "study.json").write_text("{}")
        raise KeyboardInterrupt
    monkeypatch.setattr(report, "build_report", stopped)
    args = build_parser().parse_args(["report", "--duration", "4", "--workers", "1", "--out", str(tmp_path / "r")])
    before = signal.getsignal(signal.SIGINT)
    try:
        assert args.func(args) == 130
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)
    err = capsys.readouterr().err
    assert f"state saved in {tmp_path / 'r'}" in err and "'seatrig report' command again with --resume" in err
