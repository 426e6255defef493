"""`seatrig seat-test` and `seatrig.vertical.seat_test` (docs/model.md §18): SEAT from the written
runs, the runs' agreement, the verdict, refusals, and the damping test against the analytic
resonance of a linear mass-spring-damper."""

import json
import math

import numpy as np
import pytest

from seatrig import cli, forces, iso2631
from seatrig.errors import SeatrigError
from seatrig.vertical import VerticalParameters
from seatrig.vertical.seat_test import damping_test, parse_limits, runs_agree, verdict

#: Short records keep the test quick: the shortest a class allows is 15.2 s (10 periods of 0.89 Hz
#: between 2 s fades).
DURATION = "16"


@pytest.fixture(scope="module")
def test_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("seat_test") / "out"
    status = cli.main(["seat-test", "--class", "EM6", "--runs", "2", "--duration", DURATION, "--out", str(out),
                       "--limit", "seat=50", "--limit", "damping=1.2"])
    assert status == 0
    return out, json.loads((out / "seat_test.json").read_text())


def test_seat_from_the_run_files_is_the_reported_one(test_run):
    out, summary = test_run
    assert summary["class"] == "EM6" and len(summary["runs"]) == 2
    values = []
    for k, row in enumerate(summary["runs"], start=1):
        lines = (out / f"run_{k}.csv").read_text().splitlines()
        assert lines[0] == "t,floor_a,seat_a"
        t, floor_a, seat_a = np.loadtxt(lines[1:], delimiter=",").T
        rate = 1.0 / (t[1] - t[0])
        seat = 100 * iso2631.weighted_rms(seat_a, rate, "Wk") / iso2631.weighted_rms(floor_a, rate, "Wk")
        assert seat == pytest.approx(row["seat_percent"], rel=1e-6)
        values.append(seat)
    assert summary["seat_percent"] == pytest.approx(np.mean(values), rel=1e-6)
    assert summary["runs_agree"] == bool(np.all(np.abs(np.array(values) / np.mean(values) - 1) <= 0.05))
    for name in ("input_psd.png", "seat_transmissibility.png", "damping_test.png"):
        assert (out / name).stat().st_size > 0


def test_the_verdict_follows_the_limits(test_run):
    _, summary = test_run
    assert summary["limits"] == {"seat": 50.0, "damping": 1.2}
    d = summary["damping_test"]
    assert d["resonance_hz"] > 0 and d["peak_transmissibility"] > 1
    criteria = summary["verdict"]["criteria"]
    assert criteria["seat"]["passed"] == (summary["seat_percent"] <= 50.0)
    assert criteria["damping"]["passed"] == (d["peak_transmissibility"] <= 1.2)
    assert summary["verdict"]["passed"] == (criteria["seat"]["passed"] and criteria["damping"]["passed"])


def test_the_page_shows_the_summary_s_numbers_and_figures(test_run):
    from html.parser import HTMLParser

    out, summary = test_run

    class Texts(HTMLParser):
        def __init__(self, text):
            super().__init__()
            self.by_id, self.seat_cells, self.images, self._open = {}, {}, [], []
            self.feed(text)

        def handle_starttag(self, tag, attrs):
            attrs = dict(attrs)
            if tag == "img":
                self.images.append(attrs["src"])
                return
            self._open.append((tag, attrs.get("id"), attrs.get("data-seat")))

        def handle_endtag(self, tag):
            while self._open and self._open.pop()[0] != tag:
                pass

        def handle_data(self, data):
            for _, element_id, run in self._open:
                if element_id:
                    self.by_id[element_id] = self.by_id.get(element_id, "") + data
                if run:
                    self.seat_cells[int(run)] = self.seat_cells.get(int(run), "") + data

    page = Texts((out / "seat_test.html").read_text())
    assert float(page.by_id["seat-test-seat"]) == round(summary["seat_percent"], 2)
    assert {k: float(v) for k, v in page.seat_cells.items()} == \
           {row["run"]: round(row["seat_percent"], 2) for row in summary["runs"]}
    d = summary["damping_test"]
    assert f"resonance at {d['resonance_hz']:.3f} Hz" in page.by_id["seat-test-damping"]
    assert f"peak transmissibility {d['peak_transmissibility']:.3f}" in page.by_id["seat-test-damping"]
    verdict = "pass" if summary["verdict"]["passed"] else "FAIL"
    assert page.by_id["seat-test-verdict"].startswith(f"Verdict: {verdict}")
    assert len(page.images) == 3 and all(src.startswith("data:image/png;base64,") for src in page.images)


def test_a_folder_that_is_not_a_seat_test_is_refused_for_the_report(tmp_path, capsys):
    from seatrig.report.seat_test import read_seat_test
    with pytest.raises(SeatrigError, match="no seat_test.json there"):
        read_seat_test(tmp_path)
    (tmp_path / "seat_test.json").write_text('{"class": "EM6"}')
    with pytest.raises(SeatrigError, match="is not a seat test's summary: it lacks class_row"):
        read_seat_test(tmp_path)
    # refused before the report's study starts: at once, exit 2, one line
    assert cli.main(["report", "--seat-test", str(tmp_path), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("seatrig: error: --seat-test") and "\n" not in err
    assert not (tmp_path / "r").exists()


def test_runs_agree_within_five_per_cent_of_their_mean():
    assert runs_agree([100.0, 104.9, 95.1])
    assert runs_agree([50.0])
    assert not runs_agree([100.0, 100.0, 116.0])  # mean 105.33: 116 is 10 % above it
    assert not runs_agree([94.0, 106.0])          # each 6 % from the mean
    assert runs_agree([95.0, 105.0])              # each exactly 5 %


def test_verdict_logic():
    assert verdict({}, 80.0, 1.5) is None
    v = verdict({"seat": 80.0}, 80.0, 9.9)
    assert v == {"criteria": {"seat": {"value": 80.0, "limit": 80.0, "passed": True}}, "passed": True}
    v = verdict({"seat": 80.0, "damping": 1.5}, 79.0, 1.6)
    assert v["criteria"]["seat"]["passed"] and not v["criteria"]["damping"]["passed"] and not v["passed"]
    assert parse_limits(["seat=75%", "damping = 2"]) == {"seat": 75.0, "damping": 2.0}
    for bad in (["seat"], ["seat=abc"], ["comfort=3"], ["seat=-1"], ["seat=1", "seat=2"], ["damping=inf"]):
        with pytest.raises(SeatrigError):
            parse_limits(bad)


def test_without_limits_the_verdict_is_null(tmp_path):
    # one run, and no damping test to speak of: the API with a given damping outcome keeps it quick
    from seatrig.vertical.seat_test import DampingTest, seat_test
    d = DampingTest(np.array([1.0, 2.0]), np.array([1.2, 0.8]), 0.016, 1.0, 1.2)
    s = seat_test(VerticalParameters(), "IT1", "rigid75", runs=1, duration=16.0, damping=d)
    summary = s.to_dict()
    assert summary["verdict"] is None and summary["verdict_note"] == "no limits given" and summary["limits"] == {}
    assert summary["runs_agree"] is True


@pytest.mark.parametrize("extra, message", [
    (["--class", "EM99"], "unknown seat-test input class"),
    (["--class", "EM6", "--limit", "seat"], "is not NAME=VALUE"),
    (["--class", "EM6", "--limit", "comfort=2"], "unknown criterion"),
    (["--class", "EM6", "--occupant", "nobody"], "unknown occupant"),
    (["--class", "EM6", "--parameters", "{bad_name}"], "unknown vertical seat parameter"),
    (["--class", "EM6", "--parameters", "{bad_toml}"], "not valid TOML"),
    (["--class", "EM6", "--parameters", "{bad_value}"], "spring_rate"),
    (["--class", "EM6", "--parameters", "{missing}"], "parameters file"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, extra, message):
    files = {"bad_name": "d_s = 1.8e-3\n", "bad_toml": "spring_rate = = 3\n", "bad_value": "spring_rate = -5.0\n"}
    for name, text in files.items():
        (tmp_path / f"{name}.toml").write_text(text)
    extra = [e.format(**{n: str(tmp_path / f"{n}.toml") for n in (*files, "missing")}) for e in extra]
    out = tmp_path / "out"
    status = cli.main(["seat-test", *extra, "--duration", DURATION, "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_a_parameters_file_is_used(tmp_path):
    from seatrig.commands.seat_test import read_parameters
    (tmp_path / "seat.toml").write_text("spring_rate = 12000\nd_o = 1.1e-3\n")
    p = read_parameters(tmp_path / "seat.toml")
    assert p.spring_rate == 12000.0 and p.d_o == 1.1e-3 and p.delta_f == VerticalParameters().delta_f
    (tmp_path / "air.toml").write_text('spring_type = "air"\nair_volume = 3e-3\n')
    assert read_parameters(tmp_path / "air.toml").spring_type == "air"
    (tmp_path / "bad.toml").write_text("spring_type = 3\n")
    with pytest.raises(SeatrigError, match="spring_type"):
        read_parameters(tmp_path / "bad.toml")


def test_damping_test_finds_the_analytic_resonance_of_a_linear_seat():
    """A linear mass-spring-damper: the rigid 75 kg mass and the seat frame on the spring and the
    damper's laminar branch, no friction: |T| = |(k + jwc) / (k - m w^2 + jwc)| peaks where
    computed here on a fine grid."""
    p = VerticalParameters().replace(delta_f=0.0, zeta_turbulent=1e-12, A_B=1.77e-4)
    c = p.mounting_ratio ** 2 * forces.damper_coefficients(1.0, *p.damper_arguments())[0]
    m, k = p.m_frame + 75.0, p.spring_rate
    f = np.linspace(0.5, 5.0, 200_001)
    w = 2 * np.pi * f
    T = np.abs((k + 1j * w * c) / (k - m * w ** 2 + 1j * w * c))
    d = damping_test(p)
    print(d.resonance_hz, f[np.argmax(T)], d.peak_transmissibility, T.max())
    assert d.resonance_hz == pytest.approx(f[np.argmax(T)], rel=5e-3)
    assert d.peak_transmissibility == pytest.approx(T.max(), rel=5e-3)
    assert math.isclose(np.interp(d.frequencies[0], f, T), d.transmissibility[0], rel_tol=1e-2)
