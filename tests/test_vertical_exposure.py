"""The vertical seat's operator exposure (ISO 2631-1 on the z axis: W_k, k = 1) and its
engineering figures in the result files: against a W_k filter built here from ISO 2631-1's
formulae with scipy, against `assess --columns t=,az=` on the run's own seat record, against
hand values of A(8), the exposure VDV and the hours; SEAT = 100 x the criterion. Kept short:
one 12 s run of the default occupant, the commands run in this process."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from scipy import signal

from seatrig import Parameters, simulate
from seatrig import excitation as ex
from seatrig import exposure
from seatrig.cli import main
from seatrig.seat_models import seat_model
from seatrig.vertical import VerticalParameters, occupant
from seatrig.vertical.engineering import KEYS, engineering_figures

DURATION_S = 12.0


@pytest.fixture(scope="module")
def floor():
    return ex.band_limited_noise(duration=DURATION_S)


@pytest.fixture(scope="module")
def run(floor):
    return seat_model("vertical").simulate(VerticalParameters(), floor, 1e-3)


@pytest.fixture(scope="module")
def floor_csv(tmp_path_factory, floor):
    path = tmp_path_factory.mktemp("platform") / "platform.csv"
    floor.to_csv(path)
    return path


#: ISO 2631-1:1997 W_k (Table 3 and Annex A): band limits f1 0.4 Hz, f2 100 Hz (Q 1/sqrt 2);
#: acceleration-velocity transition f3 = f4 = 12.5 Hz, Q4 0.63; upward step f5 2.37 Hz, Q5 0.91,
#: f6 3.35 Hz, Q6 0.91.
F1, F2, F3, F4, Q4, F5, Q5, F6, Q6 = 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91


def wk_sections():
    """W_k's four factors as analog (numerator, denominator) pairs in descending powers of s:
    H_h = s^2 / (s^2 + w1 s / Q1 + w1^2), H_l = w2^2 / (s^2 + w2 s / Q1 + w2^2),
    H_t = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2),
    H_s = (s^2 + w5 s / Q5 + w5^2) / (s^2 + w6 s / Q6 + w6^2) (its plateau 1 above the step)."""
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (F1, F2, F3, F4, F5, F6))
    q1 = 1 / math.sqrt(2)
    return [([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 ** 2]), ([w2 ** 2], [1.0, w2 / q1, w2 ** 2]),
            ([1 / w3, 1.0], [1 / w4 ** 2, 1 / (Q4 * w4), 1.0]), ([1.0, w5 / Q5, w5 ** 2], [1.0, w6 / Q6, w6 ** 2])]


def wk_analog(f):
    s = 2j * np.pi * np.asarray(f, float)
    return np.prod([np.polyval(b, s) / np.polyval(a, s) for b, a in wk_sections()], axis=0)


def wk_filtered(a, fs):
    """`a` weighted by W_k: each factor made digital by scipy's bilinear transform at fs, the
    four cascaded as second-order sections, from rest."""
    sos = []
    for b, den in wk_sections():
        bz, az = signal.bilinear(b, den, fs)
        sos.append(np.concatenate([np.pad(bz, (0, 3 - bz.size)), np.pad(az, (0, 3 - az.size))]))
    return signal.sosfilt(np.array(sos), a)


def test_the_z_exposure_is_w_k_with_k_1_against_an_independent_filter(run):
    r = run.result
    e = exposure.exposure_of(r)
    assert (e["axis"], e["weighting"], e["k_health"], e["k_comfort"], e["hours"]) == ("z", "Wk", 1.0, 1.0, 8.0)
    # the filter built here is ISO 2631-1 Table 3's W_k (x 1000: 482 at 1 Hz, 967 at 4 Hz, 1036 at 8 Hz)
    np.testing.assert_allclose(np.abs(wk_analog([1.0, 4.0, 8.0])) * 1000, [482, 967, 1036], rtol=0.005)
    fs = r.sample_rate
    for which, record in (("seat", r.seat_a), ("floor", r.floor_a)):
        aw = wk_filtered(record, fs)
        assert e[which]["a_w"] == pytest.approx(np.sqrt(np.mean(aw ** 2)), rel=1e-9)
        assert e[which]["vdv"] == pytest.approx((np.sum(aw ** 4) / fs) ** 0.25, rel=1e-9)
    # SEAT is the vertical model's criterion x 100 (the same W_k), and the VDV SEAT its VDV ratio
    assert e["seat_percent"] == pytest.approx(100 * run.criterion, rel=1e-12)
    assert e["seat_percent"] == pytest.approx(r.seat_percent, rel=1e-12)
    assert e["seat_percent_vdv"] == pytest.approx(100 * run.vdv_ratio, rel=1e-12)


def test_a8_vdv_and_hours_are_the_hand_values_with_k_1(run):
    r = run.result
    T = r.excitation.n / r.sample_rate
    for hours in (8.0, 2.0):
        e = exposure.exposure_of(r, hours)
        for which in ("seat", "floor"):
            s = e[which]
            a_w, vdv = s["a_w"], s["vdv"]
            assert s["duration_s"] == pytest.approx(T, rel=1e-12)
            assert s["a8"] == pytest.approx(a_w * math.sqrt(hours / 8.0), rel=1e-12)  # k = 1
            assert s["vdv_exposure"] == pytest.approx(vdv * (hours * 3600.0 / T) ** 0.25, rel=1e-12)
            assert s["hours_to_eav"] == pytest.approx(8.0 * (0.5 / a_w) ** 2, rel=1e-12)
            assert s["hours_to_elv"] == pytest.approx(8.0 * (1.15 / a_w) ** 2, rel=1e-12)
            assert s["hours_to_eav_vdv"] == pytest.approx(T * (9.1 / vdv) ** 4 / 3600.0, rel=1e-12)
            assert s["hours_to_elv_vdv"] == pytest.approx(T * (21.0 / vdv) ** 4 / 3600.0, rel=1e-12)
            assert s["caution_zone"]["k_a_w"] == a_w
    assert exposure.exposure_of(r, 2.0)["seat"]["a8"] == pytest.approx(0.5 * exposure.exposure_of(r)["seat"]["a8"])


def test_the_z_exposure_is_what_assess_gives_for_the_runs_seat_record(run, tmp_path, capsys):
    r = run.result
    path = tmp_path / "seat.csv"
    np.savetxt(path, np.column_stack([r.t, r.seat_a]), delimiter=",", fmt="%.12g", header="t,az", comments="")
    assert main(["assess", "--seat", str(path), "--columns", "t=t,az=az", "--json", str(tmp_path / "a.json")]) == 0
    capsys.readouterr()
    z = json.loads((tmp_path / "a.json").read_text())["axes"]["z"]
    seat = exposure.exposure_of(r)["seat"]
    assert z["weighting"] == "Wk" and z["k"] == 1.0
    for key in ("a_w", "mtvv", "vdv", "peak", "a8", "vdv_exposure", "hours_to_eav", "hours_to_elv",
                "hours_to_eav_vdv", "hours_to_elv_vdv"):
        assert z[key] == pytest.approx(seat[key], rel=1e-8), key


def test_simulate_model_vertical_json_writes_the_exposure_and_the_engineering_figures(floor_csv, tmp_path, capsys):
    out = tmp_path / "v.json"
    assert main(["simulate", "--model", "vertical", "--excitation", str(floor_csv), "--json", str(out)]) == 0
    text = capsys.readouterr().out
    d = json.loads(out.read_text())
    direct = seat_model("vertical").simulate(VerticalParameters(), ex.load_csv(floor_csv), 1e-3).result
    assert d["exposure"] == json.loads(json.dumps(exposure.exposure_of(direct)))
    assert d["exposure"]["seat_percent"] == pytest.approx(100 * d["criterion"], rel=1e-12)
    assert d["engineering"] == engineering_figures(VerticalParameters(), occupant("giacomin"))
    assert list(d["engineering"]) == list(KEYS)
    assert "ISO 2631-1, W_k z, 8 h" in text and "A(8) k=1 (m/s^2)" in text
    assert f"seat: A(8) {d['exposure']['seat']['a8']:.3f} m/s^2 for 8 h" in text
    # the moving base is the platform, in the table's head and the verdict lines (the key stays "floor")
    assert d["exposure"]["base"] == "platform" and "base" not in exposure.exposure_of(simulate(Parameters.nominal(), ex.load_csv(floor_csv)))
    assert re.search(r"ISO 2631-1, W_k z, 8 h +platform +seat", text)
    assert f"platform: A(8) {d['exposure']['floor']['a8']:.3f} m/s^2 for 8 h" in text and "\nfloor:" not in text
    assert "engineering   spring 10000 N/m, preload 883.6 N; damper" in text


def test_search_records_carry_the_exposure_and_result_files_the_engineering(floor, run):
    from seatrig.optimisation.results import _engineering
    model = seat_model("vertical")
    record = model.evaluation(VerticalParameters(), floor, VerticalParameters().design, 1e-3, full=True)
    assert record["exposure"] == exposure.exposure_of(run.result)
    light = seat_model("vertical", "giacomin", 60.0)
    p = VerticalParameters(spring_rate=2e4)
    assert _engineering(p.to_dict(), light.describe()) == engineering_figures(p, occupant("giacomin", 60.0))
    assert _engineering(p.to_dict(), light.describe())["preload_N"] == pytest.approx((p.m_frame + 60.0) * p.gravity)


def test_pareto_csv_gives_the_vertical_seat_its_own_engineering_columns(tmp_path):
    from seatrig.engineering import KEYS as HORIZONTAL_KEYS
    from seatrig.optimisation.outputs import PARETO_COLUMNS, write_pareto_csv
    model = seat_model("vertical")
    p = VerticalParameters()
    point = {"point": 1, "travel_limit": 0.02, "design": p.design, "tfe": 0.5, "travel": 0.019, "feasible": True,
             "evaluations": 7, "model": model.describe(), "engineering": model.engineering(p.to_dict())}
    write_pareto_csv(tmp_path / "v.csv", [point])
    header, row = (line.split(",") for line in (tmp_path / "v.csv").read_text().splitlines())
    assert header[-len(KEYS):] == list(KEYS) and "sliding_friction_force_N" not in header
    assert [float(x) for x in row[-len(KEYS):]] == [point["engineering"][k] for k in KEYS]
    write_pareto_csv(tmp_path / "none.csv", [])  # no point: the horizontal seat's columns, as before
    assert (tmp_path / "none.csv").read_text().splitlines()[0].split(",") == list(PARETO_COLUMNS)
    assert list(PARETO_COLUMNS[-len(HORIZONTAL_KEYS):]) == list(HORIZONTAL_KEYS)


def test_compare_model_vertical_prints_the_horizontal_tables_exposure_rows(floor_csv, tmp_path, capsys):
    from seatrig import comparison
    (tmp_path / "soft.toml").write_text("spring_rate = 6000.0\n")
    (tmp_path / "stiff.toml").write_text("spring_rate = 20000.0\nd_o = 0.0012\n")
    out = tmp_path / "c.json"
    assert main(["compare", "--model", "vertical", str(tmp_path / "soft.toml"), str(tmp_path / "stiff.toml"),
                 "--excitation", str(floor_csv), "--hours", "6", "--json", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    c = json.loads(out.read_text())
    floor = ex.load_csv(floor_csv)
    model = seat_model("vertical")
    runs = [model.simulate(VerticalParameters(**kw), floor, 1e-3)
            for kw in ({"spring_rate": 6000.0}, {"spring_rate": 20000.0, "d_o": 0.0012})]
    for d, r in zip(c["designs"], runs):
        assert d["exposure"] == json.loads(json.dumps(exposure.exposure_of(r.result, 6.0)))
        assert d["engineering"] == model.engineering(r.result.parameters.to_dict())
    # every exposure row of the horizontal seat's table, in its order, with the same labels and formats
    labels = [label for label, _, _ in comparison.EXPOSURE_ROWS]
    assert set(labels) <= {label for label, _, _ in comparison.ROWS}
    shown = [line for line in lines if line[:comparison.LABEL_WIDTH].strip() in labels]
    assert [line[:comparison.LABEL_WIDTH].strip() for line in shown] == labels
    for (label, value, fmt), line in zip(comparison.EXPOSURE_ROWS, shown):
        assert line.split()[-2:] == [comparison.cell_text(d, value, fmt) for d in c["designs"]], label
    seat = c["designs"][0]["exposure"]["seat"]
    assert f"{seat['a8']:.4f}" == shown[labels.index("seat A(8) (m/s^2)")].split()[-2]
    assert seat["a8"] == pytest.approx(seat["a_w"] * math.sqrt(6 / 8), rel=1e-12)
    assert lines[-2].startswith("platform (the same for every design): a_w ") and lines[-2].endswith("for 6 h")
    assert any(line.startswith("preload (N)") for line in lines)


def test_the_explore_readout_of_the_vertical_seat_shows_a8_and_the_hours_to_the_action_value(floor):
    from seatrig.explore.models import Seat, page_model
    model = seat_model("vertical")
    page = page_model(model)
    view = page.view(Seat(VerticalParameters(), model), floor, 1e-3)
    e = exposure.exposure_of(model.simulate(VerticalParameters(), floor, 1e-3).result)
    assert view.summary["exposure"] == e
    rows = {name: (value, note) for name, value, note in page.readout_rows(view)}
    assert rows["seat A(8)"] == (f'{e["seat"]["a8"]:.4f} m/s²', "8 h, k = 1, axis z")
    assert rows["to EU action value"] == (f'{e["seat"]["hours_to_eav"]:.3g} h', "A(8) 0.5 m/s²")
    pins = [label for label, _, _ in page.pin_rows()]
    assert "seat A(8) (m/s^2)" in pins and "preload (N)" in pins and pins.count("SEAT (%)") == 1
