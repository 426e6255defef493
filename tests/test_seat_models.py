"""The seat model as a choice (`seatrig.seat_models`, `--model`): the vertical seat through
simulate, optimize, pareto and compare, the refusals, and the journal that names its model."""

import json
import pickle
import subprocess
import sys

import pytest

from seatrig import excitation as ex
from seatrig.errors import SeatrigError
from seatrig.optimisation import SearchSettings, optimize, pareto_study
from seatrig.seat_models import HorizontalModel, ModelEvaluation, seat_model
from seatrig.vertical.parameters import VERTICAL_DESIGN_VARIABLES, VerticalDesignBounds, VerticalParameters
from seatrig.vertical.simulation import simulate_vertical


def run(*args):
    return subprocess.run([sys.executable, "-m", "seatrig.cli", *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def floor():
    return ex.band_limited_noise(duration=4.0)


@pytest.fixture(scope="module")
def short_csv(tmp_path_factory, floor):
    path = tmp_path_factory.mktemp("csv") / "floor.csv"
    floor.to_csv(path)
    return path


def test_the_models_by_name():
    vertical = seat_model("vertical", "wei_griffin")
    assert vertical.variables == VERTICAL_DESIGN_VARIABLES and vertical.weighting == "Wk"
    assert isinstance(vertical.bounds(), VerticalDesignBounds) and vertical.nominal() == VerticalParameters()
    assert vertical.describe()["occupant"] == "wei_griffin" and vertical.describe()["name"] == "vertical"
    assert seat_model().name == "horizontal" and seat_model().weighting == "Wd"
    assert seat_model("vertical").occupant == "giacomin"
    with pytest.raises(SeatrigError, match="unknown model 'sideways': allowed are horizontal, vertical"):
        seat_model("sideways")
    with pytest.raises(SeatrigError, match="unknown occupant 'nobody'"):
        seat_model("vertical", "nobody")
    with pytest.raises(SeatrigError, match="--occupant applies to the vertical seat"):
        seat_model("horizontal", "giacomin")


def test_the_vertical_criterion_is_seat_over_100(floor):
    model = seat_model("vertical", "giacomin")
    p = VerticalParameters().with_design(spring_rate=15e3)
    run_ = model.simulate(p, floor, 1e-3)
    direct = simulate_vertical(p, "giacomin", floor)
    assert run_.criterion == direct.seat_percent / 100.0 and run_.travel == direct.travel
    assert run_.buffer_contact == direct.buffer_contact and run_.max_deflection == float(abs(direct.u).max())
    evaluation = pickle.loads(pickle.dumps(model.evaluation))  # what a worker process receives
    assert isinstance(evaluation, ModelEvaluation) and evaluation.seat_model == model
    record = evaluation(VerticalParameters(), floor, {"spring_rate": 15e3, "d_o": 1e-3, "delta_f": 0.3}, 1e-3,
                        full=True)
    assert record["tfe"] == run_.criterion and record["travel"] == run_.travel and record["error"] is None
    assert record["max_deflection"] == run_.max_deflection and record["vdv_ratio"] == run_.vdv_ratio
    bad = evaluation(VerticalParameters(), floor, {"d_s": 1.6e-3}, 1e-3)
    assert bad["tfe"] is None and "unknown design variable 'd_s'" in bad["error"]


def test_vertical_optimize_meets_its_limit_and_beats_the_nominal_seat(floor, tmp_path):
    model = seat_model("vertical", "giacomin")
    nominal = model.simulate(VerticalParameters(), floor, 1e-3)
    limit = 1.1 * nominal.travel
    search = SearchSettings(bounds=model.bounds(), budget=21, seed=3)
    assert search.popsize == 7  # pycma's default for the vertical seat's 3 variables
    result = optimize(VerticalParameters(), floor, limit, search, evaluate=model.evaluation, out_dir=tmp_path / "run")
    assert result.feasible and result.travel <= limit and result.tfe < nominal.criterion
    assert set(result.design) == set(VERTICAL_DESIGN_VARIABLES)
    again = model.simulate(VerticalParameters().with_design(**result.design), floor, 1e-3)
    assert again.criterion == result.tfe and again.travel == result.travel
    d = json.loads((tmp_path / "run" / "result.json").read_text())
    assert d["model"]["name"] == "vertical" and d["model"]["criterion"] == "SEAT/100"
    # the answer's engineering figures (with the occupant's preload) and its exposure on the z axis
    assert d["engineering"] == model.engineering(d["parameters"]) and d["engineering"]["preload_N"] > 0
    assert d["exposure"]["axis"] == "z" and d["exposure"]["seat_percent"] == pytest.approx(100 * d["tfe"], rel=1e-12)
    assert d["units"]["spring_rate"] == "N/m" and "d_s" not in d["units"]
    header = (tmp_path / "run" / "evaluations.csv").read_text().splitlines()[0].split(",")
    assert header[3:6] == list(VERTICAL_DESIGN_VARIABLES)
    # the journal names the model: a horizontal resume of it is refused, in one line
    from seatrig.parameters import Parameters
    with pytest.raises(SeatrigError, match="other settings"):
        optimize(Parameters.nominal(), floor, limit, budget=16, seed=3, out_dir=tmp_path / "run", resume=True)
    # ... and so is one for another occupant
    other = seat_model("vertical", "rigid75")
    with pytest.raises(SeatrigError, match="other settings \\(model"):
        optimize(VerticalParameters(), floor, limit, search, evaluate=other.evaluation, out_dir=tmp_path / "run",
                 resume=True)


@pytest.mark.parametrize("method, budget", [("epsilon", 14), ("comocma", 40), ("surrogate", 80)])
def test_vertical_pareto_front_is_monotone_and_its_points_feasible(floor, tmp_path, method, budget):
    model = seat_model("vertical", "giacomin")
    study = pareto_study(VerticalParameters(), floor, 3, None, SearchSettings(bounds=model.bounds(), budget=budget, seed=1),
                         evaluate=model.evaluation, out_dir=tmp_path / "study", fill=0, method=method)
    assert len(study.points) >= 2 and all(p.feasible and p.travel <= p.travel_limit for p in study.points)
    travels, values = [p.travel for p in study.points], [p.tfe for p in study.points]
    assert travels == sorted(travels) and values == sorted(values, reverse=True)
    front = [(r["travel"], r["tfe"]) for r in study.front]
    assert all(t1 < t2 and v1 > v2 for (t1, v1), (t2, v2) in zip(front, front[1:]))
    d = json.loads((tmp_path / "study" / "pareto.json").read_text())
    assert d["model"]["name"] == "vertical" and d["points"][0]["model"]["name"] == "vertical"
    assert d["hypervolume"]["units"] == "m x SEAT/100"
    assert (tmp_path / "study" / "points" / "01" / "design.toml").is_file()


def test_horizontal_settings_record_the_model():
    from seatrig.evaluation import evaluate_design
    from seatrig.seat_models import model_of
    assert model_of(evaluate_design) == HorizontalModel()
    assert model_of(evaluate_design).describe() == {"name": "horizontal", "criterion": "TFE", "weighting": "Wd",
                                                    "design_variables": ["d_s", "d_o", "l_o", "delta_f"]}


@pytest.mark.subprocess
def test_simulate_model_vertical_gives_simulate_verticals_numbers(short_csv, tmp_path):
    r = run("simulate", "--model", "vertical", "--occupant", "giacomin", "--excitation", str(short_csv),
            "--set", "spring_rate=14e3", "--json", str(tmp_path / "v.json"))
    assert r.returncode == 0, r.stderr
    direct = simulate_vertical(VerticalParameters(spring_rate=14e3), "giacomin", ex.load_csv(short_csv))
    d = json.loads((tmp_path / "v.json").read_text())
    assert d["seat_percent"] == pytest.approx(direct.seat_percent, rel=1e-12)
    assert d["travel"] == pytest.approx(direct.travel, rel=1e-12) and d["model"]["occupant"] == "giacomin"
    assert f"SEAT          {direct.seat_percent:.2f} %" in r.stdout


@pytest.mark.subprocess
def test_optimize_and_compare_model_vertical(short_csv, tmp_path):
    r = run("optimize", "--model", "vertical", "--excitation", str(short_csv), "--travel-limit", "0.03",
            "--budget", "14", "--workers", "1", "--out", str(tmp_path / "opt"), "-q")
    assert r.returncode == 0, r.stderr
    assert "SEAT/100" in r.stdout
    d = json.loads((tmp_path / "opt" / "result.json").read_text())
    assert d["feasible"] and d["travel"] <= 0.03 and d["tfe"] <= d["nominal"]["tfe"]
    (tmp_path / "soft.toml").write_text("spring_rate = 6000.0\n")
    r = run("compare", "--model", "vertical", str(tmp_path / "soft.toml"), str(tmp_path / "opt" / "result.json"),
            str(tmp_path / "opt" / "design.toml"), "--excitation", str(short_csv), "--json", str(tmp_path / "c.json"))
    assert r.returncode == 0, r.stderr
    c = json.loads((tmp_path / "c.json").read_text())
    assert c["model"]["name"] == "vertical" and [x["criterion"] for x in c["designs"][1:]] == [d["tfe"], d["tfe"]]
    assert c["designs"][1]["travel"] == d["travel"]
    direct = simulate_vertical(VerticalParameters(spring_rate=6000.0), "giacomin", ex.load_csv(short_csv))
    assert c["designs"][0]["criterion"] == pytest.approx(direct.seat_percent / 100, rel=1e-12)


@pytest.mark.subprocess
@pytest.mark.parametrize("args, message", [
    (["simulate", "--model", "vertical", "--set", "d_s=1.6e-3"], "unknown vertical seat parameter 'd_s' in --set"),
    (["simulate", "--model", "sideways"], "unknown model 'sideways': allowed are horizontal, vertical"),
    (["simulate", "--model", "vertical", "--occupant", "nobody"], "unknown occupant 'nobody'"),
    (["simulate", "--occupant", "giacomin"], "--occupant applies to the vertical seat"),
    (["optimize", "--model", "vertical", "--travel-limit", "0.02", "--bounds", "d_s=1e-3:2e-3", "--out", "x"],
     "unknown design variable 'd_s' in --bounds of the vertical seat"),
    (["render", "--model", "vertical", "--out", "x"], "seatrig render does not take --model vertical (yet): allowed is --model horizontal"),
    (["explore", "--model", "vertical", "--occupant", "nobody"], "unknown occupant 'nobody'"),
    (["simulate", "--model", "vertical", "--csv", "h.csv"], "--csv writes the horizontal seat's records"),
])
def test_bad_model_combinations_exit_2_with_one_line(args, message, tmp_path):
    r = subprocess.run([sys.executable, "-m", "seatrig.cli", *args], capture_output=True, text=True, timeout=300,
                       cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert len(r.stderr.strip().splitlines()) == 1 and message in r.stderr, r.stderr
    assert not (tmp_path / "x").exists()


def test_vertical_robustness_goes_through_the_model(floor):
    from seatrig import robustness
    model = seat_model("vertical", "giacomin")
    p = VerticalParameters()
    sens = robustness.sensitivities(p, floor, model=model)
    assert list(sens["variables"]) == list(VERTICAL_DESIGN_VARIABLES)
    assert sens["tfe"] == model.simulate(p, floor, 1e-3).criterion
    name, width = robustness.parse_tolerance("spring_rate=±5%", p)
    assert (name, width) == ("spring_rate", 500.0)
    mc = robustness.monte_carlo(p, floor, {name: width}, samples=3, seed=2, travel_limit=0.05, model=model)
    drawn = robustness.draw_samples(p, {name: width}, 3, 2)
    assert [v["tfe"] for v in mc["values"]] == [model.simulate(s, floor, 1e-3).criterion for s in drawn]


@pytest.mark.subprocess
def test_pareto_and_robustness_model_vertical_cli(short_csv, tmp_path):
    r = run("pareto", "--model", "vertical", "--occupant", "giacomin", "--excitation", str(short_csv), "--points", "3",
            "--budget", "14", "--fill", "0", "--seed", "1", "--workers", "1", "--out", str(tmp_path / "p"), "-q")
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "p" / "pareto.json").read_text())
    assert d["model"]["name"] == "vertical" and d["model"]["occupant"] == "giacomin"
    points = d["points"]
    assert all(p["feasible"] and p["travel"] <= p["travel_limit"] for p in points)
    assert [p["travel"] for p in points] == sorted(p["travel"] for p in points)
    assert [p["tfe"] for p in points] == sorted((p["tfe"] for p in points), reverse=True)
    assert "spring_rate" in (tmp_path / "p" / "pareto.csv").read_text().splitlines()[0]
    r = run("robustness", "--model", "vertical", "--excitation", str(short_csv), "--tolerance", "F_fs=±10%",
            "--samples", "2", "--workers", "1", "--out", str(tmp_path / "r"), "-q")
    assert r.returncode == 0, r.stderr
    rob = json.loads((tmp_path / "r" / "robustness.json").read_text())
    assert rob["model"]["name"] == "vertical" and list(rob["sensitivities"]["variables"]) == list(VERTICAL_DESIGN_VARIABLES)


def test_the_api_takes_the_model_by_name(floor):
    from seatrig import api
    result = api.optimize(VerticalParameters(), floor, 0.05, model="vertical", budget=7, seed=1)
    assert result.settings["model"]["name"] == "vertical" and set(result.design) == set(VERTICAL_DESIGN_VARIABLES)
    assert result.to_dict()["model"]["occupant"] == "giacomin"


def test_a_vertical_result_is_never_read_as_a_horizontal_seat(tmp_path, capsys):
    from seatrig.cli import main
    result = tmp_path / "result.json"
    result.write_text(json.dumps({"model": seat_model("vertical").describe(), "design": {"spring_rate": 1e4, "d_o": 1e-3,
                                  "delta_f": 0.3}, "parameters": VerticalParameters().to_dict(), "tfe": 0.5}))
    study = tmp_path / "study"
    study.mkdir()
    (study / "pareto.json").write_text(json.dumps({"schema": "seatrig-pareto/2", "model": {"name": "vertical"},
                                                   "points": []}))
    for args, message in ((["simulate", "--parameters", str(result)], "give --model vertical to read it"),
                          (["compare", str(result), str(result)], "give --model vertical to read it"),
                          (["robustness", "--from", str(result), "--tolerance", "F_fs=±10%", "--out",
                            str(tmp_path / "r")], "--from/--compare reads only the horizontal seat's results"),
                          (["robustness", "--model", "vertical", "--from", str(result), "--tolerance", "F_fs=±10%",
                            "--out", str(tmp_path / "r")], "--from reads the horizontal seat's results")):
        assert main(args) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "r").exists()
    pytest.importorskip("bokeh")
    assert main(["explore", "--study", str(study), "--no-browser"]) == 2
    assert "give --model vertical to read it" in capsys.readouterr().err
