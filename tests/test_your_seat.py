"""A seat that is not the paper's keeps its own values through every command.

The seat: the paper's suspension with a 70 kg operator (m2) and a 120 N static friction
(F_fs). Every command that takes it (lab, identify, optimize, pareto, compare, lab/render
--compare, robustness --from) must run that seat, write it out whole, and say so; a file a
command writes must bring the same seat back into the next command.
"""

import json
import tomllib

import pytest

from seatrig import excitation as ex
from seatrig.cli import main
from seatrig.engineering import KEYS, engineering_figures
from seatrig.parameters import Parameters

MY_SEAT = {"m2": 70.0, "F_fs": 120.0}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("your_seat")
    (d / "my_seat.toml").write_text("m2 = 70.0   # kg\nF_fs = 120.0  # N\n")
    ex.band_limited_noise(duration=6.0).to_csv(d / "floor.csv")
    return d


@pytest.fixture(scope="module")
def optimised(folder):
    """optimize on your seat: its folder."""
    out = folder / "opt"
    assert main(["optimize", "--travel-limit", "0.011", "--budget", "16", "--workers", "1", "--parameters",
                 str(folder / "my_seat.toml"), "--excitation", str(folder / "floor.csv"), "--out", str(out)]) == 0
    return out


def _simulated(folder, parameters_file):
    out = folder / f"sim_{abs(hash(str(parameters_file)))}.json"
    assert main(["simulate", "--excitation", str(folder / "floor.csv"), "--parameters", str(parameters_file),
                 "--json", str(out)]) == 0
    return json.loads(out.read_text())


def test_optimize_writes_the_whole_seat_and_simulate_reproduces_it_exactly(folder, optimised, capsys):
    result = json.loads((optimised / "result.json").read_text())
    seat = Parameters.from_dict(result["parameters"])
    assert seat == Parameters.nominal().replace(**MY_SEAT).with_design(**result["design"])
    assert result["engineering"] == engineering_figures(seat)
    toml = tomllib.loads((optimised / "design.toml").read_text())
    assert set(toml) == set(Parameters.names()) and Parameters.from_dict(toml) == seat
    for source in (optimised / "design.toml", optimised / "result.json"):  # a result.json is a parameters file too
        sim = _simulated(folder, source)
        assert (sim["tfe"], sim["travel"]) == (result["tfe"], result["travel"]), source
    capsys.readouterr()
    main(["optimize", "--travel-limit", "0.011", "--budget", "16", "--workers", "1", "--resume", "--parameters",
          str(folder / "my_seat.toml"), "--excitation", str(folder / "floor.csv"), "--out", str(optimised)])
    out = capsys.readouterr().out
    assert "your seat" in out and "m2=70 kg, F_fs=120 N" in out and "nominal" not in out


@pytest.mark.slow
def test_a_pareto_study_writes_every_named_point_as_your_seat(folder):
    out = folder / "pareto"
    assert main(["pareto", "--points", "2", "--travel-range", "0.009", "0.012", "--budget", "8", "--fill", "0",
                 "--workers", "1", "--parameters", str(folder / "my_seat.toml"), "--excitation",
                 str(folder / "floor.csv"), "--out", str(out)]) == 0
    points = json.loads((out / "pareto.json").read_text())["points"]
    rows = {int(r.split(",")[0]): r.split(",") for r in (out / "pareto.csv").read_text().splitlines()[1:]}
    header = (out / "pareto.csv").read_text().splitlines()[0].split(",")
    for p in points:
        design_file = out / "points" / f"{p['point']:02d}" / "design.toml"
        seat = Parameters.from_dict(tomllib.loads(design_file.read_text()))
        assert seat == Parameters.nominal().replace(**MY_SEAT).with_design(**p["design"])
        # the point's folder tells of one seat: its result.json is the named point (and a parameters file too)
        assert json.loads((design_file.parent / "result.json").read_text()) == p
        for source in (design_file, design_file.parent / "result.json"):
            sim = _simulated(folder, source)
            assert (sim["tfe"], sim["travel"]) == (p["tfe"], p["travel"]), source
        row = dict(zip(header, rows[p["point"]]))
        for key in KEYS:  # the engineering figures beside the design variables
            assert float(row[key]) == engineering_figures(seat)[key]


def test_identify_keeps_your_seat_and_its_file_simulates_like_it(folder, capsys):
    # records of your seat from the virtual lab, fitted back on your seat's stated body
    rec = folder / "records"
    assert main(["lab", "--parameters", str(folder / "my_seat.toml"), "--records", str(rec),
                 "--out", str(folder / "lab")]) == 0
    args = ["identify", "--parameters", str(folder / "my_seat.toml"), "--out", str(folder / "id")]
    for kind, pattern in (("spring", "force_deflection*.csv"), ("damper", "damper_*.csv"), ("friction", "friction*.csv")):
        args += [f"--{kind}", *map(str, sorted(rec.glob(pattern)))]
    assert main(args) == 0
    identified = tomllib.loads((folder / "id" / "identified.toml").read_text())
    assert identified["m2"] == 70.0  # given, not the paper's 53.4
    assert identified["F_fs"] == pytest.approx(120.0, rel=0.01)
    # k_f = a_f (m1 + m2 + m3) + b_f with the seat's own masses: b_f stays the seat's. (With the paper's
    # body it absorbed the mass difference, a_f x 16.6 kg: +25 %, 201 670 against 161 000 N/m.) k_f comes
    # within test_identify's stated 3 % (measured here -1.1 %); b_f = k_f - a_f x 98.3 kg carries 2.5x that.
    k_f = identified["a_f"] * (15.1 + 70.0 + 13.2) + identified["b_f"]
    assert k_f == pytest.approx(2.45e3 * (15.1 + 70.0 + 13.2) + 161e3, rel=0.03)
    assert identified["b_f"] == pytest.approx(161e3, rel=0.075)
    mine = _simulated(folder, folder / "my_seat.toml")
    back = _simulated(folder, folder / "id" / "identified.toml")
    assert back["tfe"] == pytest.approx(mine["tfe"], rel=0.005)
    assert back["travel"] == pytest.approx(mine["travel"], rel=0.01)


def test_lab_compare_builds_the_compared_design_on_your_seat(folder, optimised, tmp_path):
    result = json.loads((optimised / "result.json").read_text())
    design_only = tmp_path / "design_only.json"  # a result that records no other parameter
    design_only.write_text(json.dumps({"design": result["design"]}))
    for compared in (optimised / "result.json", design_only):
        js = tmp_path / f"lab_{compared.stem}.json"
        assert main(["lab", "--parameters", str(folder / "my_seat.toml"), "--compare", str(compared),
                     "--out", str(tmp_path / f"lab_{compared.stem}"), "--json", str(js)]) == 0
        data = json.loads(js.read_text())
        assert data["compare"]["breakaway_force_model"] == pytest.approx(result["design"]["delta_f"] * 120.0, rel=1e-12)
        assert data["breakaway_force_model"] == pytest.approx(120.0, rel=1e-12)


def test_render_and_robustness_take_the_compared_design_on_your_seat(folder, optimised, monkeypatch, capsys):
    from seatrig import render
    seen = {}

    def record(designs, excitation, settings, out, **kwargs):
        seen["designs"] = designs
        raise SystemExit(0)  # (the video itself is test_render's subject)
    monkeypatch.setattr(render, "render_video", record)
    with pytest.raises(SystemExit):
        main(["render", "--parameters", str(folder / "my_seat.toml"), "--compare", str(optimised),
              "--out", str(folder / "v.mp4")])
    (label, mine), (_, compared) = seen["designs"]
    assert label == "your seat" and mine == Parameters.nominal().replace(**MY_SEAT)
    result = json.loads((optimised / "result.json").read_text())
    assert compared == Parameters.from_dict(result["parameters"])
    assert main(["robustness", "--from", str(optimised / "result.json"), "--tolerance", "F_fs=±10", "--samples", "4",
                 "--workers", "1", "--excitation", str(folder / "floor.csv"), "--out", str(folder / "rob")]) == 0
    assert "your seat" in capsys.readouterr().out
    rob = json.loads((folder / "rob" / "robustness.json").read_text())
    assert rob["sensitivities"]["tfe"] == result["tfe"]  # the same seat as the answer, simulated again


def test_compare_shows_your_seat_beside_its_optimum(folder, optimised, tmp_path):
    out = tmp_path / "compare.json"
    assert main(["compare", str(folder / "my_seat.toml"), str(optimised / "result.json"), "--excitation",
                 str(folder / "floor.csv"), "--json", str(out)]) == 0
    designs = json.loads(out.read_text())["designs"]
    assert [d["parameters"]["m2"] for d in designs] == [70.0, 70.0]
    result = json.loads((optimised / "result.json").read_text())
    assert (designs[1]["tfe"], designs[1]["travel"]) == (result["tfe"], result["travel"])


def test_simulate_names_the_paper_s_seat_as_such(folder, capsys):
    assert main(["simulate", "--excitation", str(folder / "floor.csv")]) == 0
    assert "seat          the paper's seat" in capsys.readouterr().out
