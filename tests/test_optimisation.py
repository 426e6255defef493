"""The CMA-ES search and the Pareto study: penalty and feasibility on an analytic stand-in,
a short real optimisation, resume equality, non-domination, and the CLI end to end."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from seatrig import DesignBounds, Parameters, simulate
from seatrig.cli import main
from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import (FAILED_OBJECTIVE, SIGMA0, OptimisationInterrupted, SearchSettings, evaluate_design,
                                  non_dominated, optimize, pareto_study, penalised, to_unit)
from seatrig.optimisation.records import Evaluation
from seatrig.optimisation.results import NamedPoint
from seatrig.optimisation.stopping import HypervolumeStopping

from analytic_seat import analytic

BOUNDS = DesignBounds()
PARAMS = Parameters.nominal()


# --- an analytic stand-in for the simulation (analytic_seat): under travel <= 10 mm the optimum is
# x_i = 0.5, TFE = 1.14 ----------------------------------------------------------------------------

def analytic_failing(parameters, excitation, design, timestep=None):
    """Raises for d_s in the upper 30 % of its range (an evaluation that crashes)."""
    if to_unit(design, BOUNDS)[0] > 0.7:
        raise RuntimeError("solver blew up")
    return analytic(parameters, excitation, design, timestep)


@pytest.fixture(scope="module")
def short():
    return band_limited_noise(duration=8)


def test_penalty_marks_feasibility_and_grows_with_the_excess():
    ok = penalised(Evaluation({}, tfe=0.9, travel=0.010), 0.010)
    assert ok.feasible and ok.violation == 0 and ok.objective == 0.9
    over = penalised(Evaluation({}, tfe=0.8, travel=0.011), 0.010)
    assert not over.feasible and over.violation == pytest.approx(0.1)
    assert over.objective == pytest.approx(0.8 + 10 * 0.1)
    assert penalised(Evaluation({}, tfe=0.8, travel=0.012), 0.010).objective > over.objective
    failed = penalised(Evaluation({}, error="diverged"), 0.010)
    assert not failed.feasible and failed.objective == FAILED_OBJECTIVE
    assert penalised(Evaluation({}, tfe=0.7, travel=0.5), None).feasible  # no limit


def test_an_evaluation_is_written_as_the_record_it_was_read_from_then_judged():
    record = {"design": dict(PARAMS.design), "tfe": 0.9, "vdv_ratio": 0.88, "travel": 0.01, "diverged": False,
              "error": None, "exposure": {"seat": {"a8": 0.6}}, "max_deflection": 0.02, "buffer_contact": False,
              "wall_time_s": 0.5}
    e = Evaluation.from_record(record)
    assert e.to_record() == record and list(e.to_record()) == list(record)  # the same keys, in their order
    judged = penalised(e, 0.02).updated(generation=3, point=None)
    assert list(judged.to_record()) == [*record, "objective", "violation", "feasible", "generation", "point"]
    assert e.objective is None and judged.objective == 0.9  # a new value: the one read is unchanged
    failed = Evaluation.from_record({"design": {}, "tfe": None, "travel": None, "diverged": False, "error": "x",
                                     "wall_time_s": None})
    assert "vdv_ratio" not in failed.to_record() and failed.vdv_ratio is None and not failed.evaluated
    with pytest.raises(ValueError, match="'colour'"):
        Evaluation.from_record({**record, "colour": "red"})


def test_analytic_constrained_optimum_is_found_and_feasible(short):
    r = optimize(PARAMS, short, 0.010, budget=400, seed=3, evaluate=analytic)
    assert r.feasible and r.travel <= 0.010
    assert r.tfe == pytest.approx(1.14, abs=0.01)  # the constrained optimum, on the limit
    assert r.travel == pytest.approx(0.010, rel=0.01)
    assert np.allclose(to_unit(r.design, BOUNDS), 0.5, atol=0.06)
    # every reported number is the best feasible evaluation seen (never an infeasible one)
    feasible = [e for e in r.records if e.feasible]
    assert r.tfe == min(e.tfe for e in feasible)
    assert any(e.tfe < r.tfe for e in r.records if not e.feasible)  # the limit mattered


def test_failing_evaluations_are_infeasible_and_logged(short, tmp_path):
    r = optimize(PARAMS, short, 0.010, budget=200, seed=1, evaluate=analytic_failing, out_dir=tmp_path)
    assert r.feasible and r.failed_evaluations > 0
    assert to_unit(r.design, BOUNDS)[0] <= 0.7
    rows = list(csv.DictReader(open(tmp_path / "evaluations.csv")))
    failed = [row for row in rows if row["error"]]
    assert len(failed) == r.failed_evaluations and all("solver blew up" in row["error"] for row in failed)
    assert all(row["feasible"] == "0" and float(row["d_s"]) > 0 for row in failed)


def test_unreachable_limit_reports_the_least_violating_design(short):
    r = optimize(PARAMS, short, 0.001, budget=120, seed=0, evaluate=analytic)
    assert not r.feasible
    assert r.smallest_travel_seen >= 0.005 and r.smallest_travel_seen < 0.0055
    assert r.travel == r.smallest_travel_seen  # the least-violating design is the one reported


def test_bad_arguments_are_refused(short):
    for limit in (0.0, -0.01, math.nan, math.inf):
        with pytest.raises(SeatrigError, match="travel limit"):
            optimize(PARAMS, short, limit, evaluate=analytic)
    with pytest.raises(SeatrigError, match="budget"):
        optimize(PARAMS, short, 0.01, budget=0, evaluate=analytic)
    with pytest.raises(SeatrigError, match="unknown design variable"):
        optimize(PARAMS, short, 0.01, x0={"d_x": 1e-3}, evaluate=analytic)
    with pytest.raises(SeatrigError, match="LO < HI"):
        DesignBounds().with_text_bounds(["d_s=2e-3:1e-3"])


def test_seeded_runs_repeat_and_seeds_differ(short):
    a = optimize(PARAMS, short, 0.010, budget=80, seed=5, evaluate=analytic)
    b = optimize(PARAMS, short, 0.010, budget=80, seed=5, evaluate=analytic)
    c = optimize(PARAMS, short, 0.010, budget=80, seed=6, evaluate=analytic)
    assert a.records == b.records and a.to_dict() == b.to_dict()
    assert a.records != c.records


def _interrupt_after(generation):
    def progress(info):
        if info["generation"] == generation:
            raise KeyboardInterrupt
    return progress


def test_resume_after_interruption_gives_the_uninterrupted_answer(short, tmp_path):
    full = optimize(PARAMS, short, 0.010, budget=160, seed=2, evaluate=analytic, out_dir=tmp_path / "a")
    with pytest.raises(OptimisationInterrupted) as caught:
        optimize(PARAMS, short, 0.010, budget=160, seed=2, evaluate=analytic, out_dir=tmp_path / "b",
                 progress=_interrupt_after(4))
    assert caught.value.generation == 4 and not (tmp_path / "b" / "result.json").exists()
    # np.random used in between must not matter: each search draws from its own generator
    np.random.seed(12345)
    resumed = optimize(PARAMS, short, 0.010, budget=160, seed=2, evaluate=analytic, out_dir=tmp_path / "b",
                       resume=True)
    assert resumed.records == full.records and resumed.reused_evaluations == 1 + 4 * 8  # nominal, 4 generations
    assert resumed.to_dict() == {**full.to_dict(), "reused_evaluations": resumed.reused_evaluations}
    assert {**json.loads((tmp_path / "a" / "result.json").read_text()), "reused_evaluations": 0} == \
        {**json.loads((tmp_path / "b" / "result.json").read_text()), "reused_evaluations": 0}
    assert not list((tmp_path / "b").glob("checkpoint*"))  # the journal is the run's only storage
    # other settings are refused, so is a folder with nothing to resume
    with pytest.raises(SeatrigError, match="other settings"):
        optimize(PARAMS, short, 0.011, budget=160, seed=2, evaluate=analytic, out_dir=tmp_path / "b", resume=True)
    with pytest.raises(SeatrigError, match="nothing to resume"):
        optimize(PARAMS, short, 0.010, evaluate=analytic, out_dir=tmp_path / "empty", resume=True)
    # a tampered journal line is detected by its checksum and simulated again: the same answer
    journal = tmp_path / "b" / "journal.jsonl"
    lines = journal.read_bytes().split(b"\n")
    lines[4] = lines[4].replace(b'"tfe":', b'"tfe":1', 1)
    journal.write_bytes(b"\n".join(lines))
    again = optimize(PARAMS, short, 0.010, budget=160, seed=2, evaluate=analytic, out_dir=tmp_path / "b", resume=True)
    # the nominal, every candidate and the final re-simulation came back from the journal but the damaged one
    assert again.records == full.records and again.reused_evaluations == 1 + again.evaluations + 1 - 1
    assert {**again.to_dict(), "reused_evaluations": 0} == {**full.to_dict(), "reused_evaluations": 0}


def test_short_real_optimisation_beats_nominal_within_the_limit(short, tmp_path):
    nominal = simulate(PARAMS, short)
    limit = nominal.travel
    r = optimize(PARAMS, short, limit, budget=48, seed=0, out_dir=tmp_path)
    assert r.feasible and r.travel <= limit
    assert r.tfe < nominal.tfe - 0.005
    assert r.nominal["tfe"] == nominal.tfe and r.nominal["travel"] == nominal.travel
    check = simulate(PARAMS.with_design(**r.design), short)  # the reported numbers are a simulation's
    assert (check.tfe, check.travel) == (r.tfe, r.travel)
    d = json.loads((tmp_path / "result.json").read_text())
    assert set(d["design"]) == {"d_s", "d_o", "l_o", "delta_f"}
    assert d["tfe"] == r.tfe and d["travel_limit"] == limit and d["evaluations"] == r.evaluations == 48
    assert d["excitation"]["fingerprint"] == short.fingerprint


def test_evaluate_design_reports_divergence_without_raising(short):
    ok = evaluate_design(PARAMS, short, PARAMS.design)
    assert ok["error"] is None and ok["tfe"] > 0 and ok["travel"] > 0 and ok["wall_time_s"] > 0
    bad = evaluate_design(PARAMS, short, {**PARAMS.design, "d_s": -1.0})
    assert bad["tfe"] is None and "d_s" in bad["error"]


# --- the Pareto study ------------------------------------------------------------------------

def _dominates(a, b):
    return a.tfe <= b.tfe and a.travel <= b.travel and (a.tfe < b.tfe or a.travel < b.travel)


def _without_reuse(study: dict) -> dict:
    """A study's dict without the counts of journaled evaluations a resume reused."""
    strip = lambda d: {k: v for k, v in d.items() if k != "reused_evaluations"}
    return {**strip(study), "points": [strip(p) for p in study["points"]],
            "dominated": [strip(p) for p in study["dominated"]]}


def test_non_dominated_filter():
    pts = [NamedPoint(i, travel, {}, tfe, travel, feasible, "", {}, 0, {}, {}, {}, 0, {})
           for i, (tfe, travel, feasible) in enumerate([(1.0, 0.005, True), (0.9, 0.010, True), (0.95, 0.012, True),
                                                        (0.5, 0.02, False)], start=1)]
    kept, removed = non_dominated(pts)
    assert [p.travel for p in kept] == [0.005, 0.010] and all(p.removed_because is None for p in kept)
    assert [p.point for p in removed] == [3, 4] and all(p.removed_because for p in removed)
    assert "dominated by the point at travel 10.000 mm" in removed[0].to_dict()["removed_because"]


BUDGET_ONLY = HypervolumeStopping(fraction=0.0)  # the searches run to their budget (or pycma's rules)


def test_pareto_study_automatic_range_is_non_dominated_and_resumable(short, tmp_path):
    """The ε-constraint method's study: one search per limit, the loosest (unconstrained) first."""
    study = pareto_study(PARAMS, short, points=4, budget=120, seed=0, evaluate=analytic, out_dir=tmp_path / "a",
                         stopping=BUDGET_ONLY, method="epsilon")
    lo, hi = study.travel_range
    assert lo == pytest.approx(1.05 * 0.005)  # the stiffest corner (all x = 0), with the margin
    assert hi == pytest.approx(0.014, abs=3e-4)  # the unconstrained optimum, x = 0.9
    pts = study.points
    assert len(pts) + len(study.dominated) == 4
    assert [p.travel for p in pts] == sorted(p.travel for p in pts)
    assert all(p.feasible and p.travel <= p.travel_limit for p in pts)
    assert not any(_dominates(a, b) for a in pts for b in pts if a is not b)
    assert pts[0].tfe > pts[-1].tfe  # stiffer costs comfort
    front = json.loads((tmp_path / "a" / "pareto.json").read_text())
    assert [p["travel"] for p in front["points"]] == [p.travel for p in pts]
    # each named point is shaped like result.json (here: the limit's own search's), then says which it is
    own = json.loads((tmp_path / "a" / "points" / "04" / "search_result.json").read_text())
    assert all(list(p) == [*own, "point", "found_by"] for p in front["points"])
    d = json.loads((tmp_path / "a" / "pareto_study.json").read_text())
    assert d["points"] == front["points"] and d["hypervolume"] == front["hypervolume"]
    rows = list(csv.DictReader(open(tmp_path / "a" / "pareto.csv")))
    assert [float(r["tfe"]) for r in rows] == [p.tfe for p in pts]
    evals = list(csv.DictReader(open(tmp_path / "a" / "evaluations.csv")))
    # every evaluation: the nominal, the 16 corners, then each point's candidates
    assert len(evals) == d["evaluations"] and {r["point"] for r in evals} == {"", "1", "2", "3", "4"}
    assert [r["kind"] for r in evals[:17]] == ["nominal"] + 16 * ["corner"]
    assert d["hypervolume"]["attainment"][-1] == [d["evaluations"], d["hypervolume"]["value"]]

    # interrupted in its third point, then resumed: the same study
    calls = []

    def stop_in_point_2(info):
        calls.append(info["point"])
        if info["point"] == 2 and info["generation"] == 3:
            raise KeyboardInterrupt

    with pytest.raises(OptimisationInterrupted):
        pareto_study(PARAMS, short, points=4, budget=120, seed=0, evaluate=analytic, out_dir=tmp_path / "b",
                     progress=stop_in_point_2, stopping=BUDGET_ONLY, method="epsilon")
    assert calls[0] == 4  # the loosest limit (the unconstrained run) comes first
    again = pareto_study(PARAMS, short, points=4, budget=120, seed=0, evaluate=analytic, out_dir=tmp_path / "b",
                         resume=True, stopping=BUDGET_ONLY, method="epsilon")
    assert _without_reuse(again.to_dict()) == _without_reuse(study.to_dict())
    with pytest.raises(SeatrigError, match="nothing to resume"):
        pareto_study(PARAMS, short, points=4, evaluate=analytic, out_dir=tmp_path / "c", resume=True)


def test_pareto_study_user_range(short):
    study = pareto_study(PARAMS, short, points=3, travel_range=(0.007, 0.011), budget=400, seed=1, evaluate=analytic,
                         stopping=BUDGET_ONLY)
    assert study.travel_range == (0.007, 0.011) and study.limits == pytest.approx([0.007, 0.009, 0.011])
    assert all(p.travel <= p.travel_limit for p in study.points)
    # the analytic optimum at mean(x) = (limit - 5 mm) / 10 mm: TFE = 0.5 + 4 (0.9 - m)^2
    for p in study.points:
        m = (p.travel_limit - 0.005) / 0.01
        assert p.tfe == pytest.approx(0.5 + 4 * (0.9 - m) ** 2, abs=0.01)
    with pytest.raises(SeatrigError, match="travel range"):
        pareto_study(PARAMS, short, points=3, travel_range=(0.011, 0.007), evaluate=analytic)
    with pytest.raises(SeatrigError, match="at least 2 points"):
        pareto_study(PARAMS, short, points=1, evaluate=analytic)


# --- the command line ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def short_csv(tmp_path_factory, short):
    path = tmp_path_factory.mktemp("ex") / "short.csv"
    short.to_csv(path)
    return str(path)


def test_cli_optimize_end_to_end(short_csv, tmp_path, capsys):
    out = tmp_path / "run"
    args = ["optimize", "--travel-limit", "0.009", "--excitation", short_csv, "--budget", "16", "--seed", "1",
            "--workers", "1", "--out", str(out), "--bounds", "l_o=5e-3:25e-3"]
    assert main(args) == 0
    d = json.loads((out / "result.json").read_text())
    for key in ("design", "tfe", "travel", "travel_limit", "feasible", "evaluations", "seed", "excitation", "nominal"):
        assert key in d
    assert d["travel_limit"] == 0.009 and d["travel"] <= 0.009 and d["feasible"] and d["seed"] == 1
    assert d["bounds"]["l_o"] == [5e-3, 25e-3] and 5e-3 <= d["design"]["l_o"] <= 25e-3
    assert d["excitation"]["kind"] == "csv" and d["nominal"]["tfe"] > 0
    rows = list(csv.DictReader(open(out / "evaluations.csv")))
    assert len(rows) == d["evaluations"] == 16
    assert min(float(r["tfe"]) for r in rows if r["feasible"] == "1") == pytest.approx(d["tfe"])
    assert "TFE" in capsys.readouterr().out
    # a finished run resumed gives the same answer and simulates nothing (its final run is journaled)
    journaled = (out / "journal.jsonl").read_text().splitlines()
    assert len(journaled) == 1 + 1 + 16 + 1  # header, nominal, candidates, final re-simulation
    assert main(args + ["--resume"]) == 0
    again = json.loads((out / "result.json").read_text())
    # (every evaluation comes back from the journal: the nominal, 2 generations of 8, the final run)
    assert again["reused_evaluations"] == 1 + 16 + 1 and {**again, "reused_evaluations": 0} == d
    assert (out / "journal.jsonl").read_text().splitlines() == journaled
    assert "18 finished evaluations reused" in capsys.readouterr().out


@pytest.mark.slow
def test_cli_pareto_end_to_end(short_csv, tmp_path):
    out = tmp_path / "front"
    assert main(["pareto", "--points", "3", "--travel-range", "0.006", "0.010", "--excitation", short_csv,
                 "--budget", "16", "--workers", "1", "--out", str(out)]) == 0
    d = json.loads((out / "pareto_study.json").read_text())
    assert json.loads((out / "pareto.json").read_text())["points"] == d["points"]
    assert d["travel_range"] == [0.006, 0.010] and d["travel_limits"] == pytest.approx([0.006, 0.008, 0.010])
    assert 1 <= len(d["points"]) and len(d["points"]) + len(d["dominated"]) == 3
    assert all(p["travel"] <= p["travel_limit"] and set(p["design"]) == {"d_s", "d_o", "l_o", "delta_f"}
               for p in d["points"])
    assert [p["travel"] for p in d["points"]] == sorted(p["travel"] for p in d["points"])
    rows = list(csv.DictReader(open(out / "pareto.csv")))
    assert [float(r["travel"]) for r in rows] == [p["travel"] for p in d["points"]]


def _exit_status(argv) -> int:
    """main()'s status, also for usage errors (argparse exits through SystemExit)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("extra, message", [
    (["--travel-limit", "0"], "travel-limit"),
    (["--travel-limit", "-0.01"], "travel-limit"),
    (["--travel-limit", "nan"], "finite"),
    (["--travel-limit", "inf"], "finite"),
    (["--travel-limit", "12"], "millimetres"),
    (["--travel-limit", "0.01", "--bounds", "d_s=2e-3:1e-3"], "LO < HI"),
    (["--travel-limit", "0.01", "--bounds", "d_s=1e-3:20e-3"], "d_s"),
    (["--travel-limit", "0.01", "--bounds", "k12=1:2"], "unknown design variable"),
    (["--travel-limit", "0.01", "--resume"], "nothing to resume"),
])
def test_cli_bad_input_exits_2(short_csv, tmp_path, capsys, extra, message):
    code = _exit_status(["optimize", "--excitation", short_csv, "--budget", "8", "--out", str(tmp_path / "x"), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_cli_usage_errors_exit_2(short_csv, tmp_path):
    assert _exit_status(["optimize", "--travel-limit", "0.01", "--excitation", short_csv, "--workers", "0",
                         "--out", str(tmp_path)]) == 2
    assert _exit_status(["pareto", "--points", "1", "--excitation", short_csv, "--out", str(tmp_path)]) == 2
    assert _exit_status(["pareto", "--travel-range", "0.01", "0.005", "--excitation", short_csv,
                         "--out", str(tmp_path)]) == 2
    assert _exit_status(["optimize", "--travel-limit", "0.01", "--excitation", short_csv, "--scheduler",
                         "tcp://127.0.0.1:9", "--out", str(tmp_path)]) == 2


def test_cli_nothing_to_resume_unwritable_folder_and_unreachable_limit(short_csv, tmp_path, capsys):
    out = tmp_path / "c"
    out.mkdir()
    (out / "result.json").write_text("{}")
    base = ["optimize", "--excitation", short_csv, "--budget", "8", "--workers", "1"]
    assert main(base + ["--travel-limit", "0.01", "--out", str(out), "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err and (out / "result.json").read_text() == "{}"
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(base + ["--travel-limit", "0.01", "--out", str(blocker / "sub")]) == 2
    assert "cannot be written" in capsys.readouterr().err
    assert main(base + ["--travel-limit", "0.0002", "--out", str(tmp_path / "u")]) == 2
    err = capsys.readouterr().err
    assert "below anything reached" in err and "smallest travel seen" in err
    assert json.loads((tmp_path / "u" / "result.json").read_text())["feasible"] is False


# --- the simulation step the W_d weighting can use ---------------------------------------------
# ISO 2631-1's W_d band limit is f2 = 100 Hz (the standard's table); seatrig's digital filter
# needs the sample rate above 4 f2 = 400 Hz, i.e. a step below 2.5 ms.

class CountingAnalytic:
    def __init__(self):
        self.calls = 0

    def __call__(self, parameters, excitation, design, timestep=None):
        self.calls += 1
        return analytic(parameters, excitation, design, timestep)


def test_a_step_the_weighting_cannot_filter_is_refused_before_anything_is_simulated(short, tmp_path):
    from seatrig import iso2631
    with pytest.raises(SeatrigError):  # the filter itself refuses 400 Hz: the limit is real
        iso2631.weighted_rms(np.ones(100), 1 / 0.0025)
    iso2631.weighted_rms(np.ones(100), 1 / 0.00249)
    for step in (0.005, 0.0025, 0.01):
        counting = CountingAnalytic()
        with pytest.raises(SeatrigError, match=r"W_d weighting needs a sample rate above 400 Hz.*below 0\.0025 s"):
            optimize(PARAMS, short, 0.010, budget=16, timestep=step, evaluate=counting, out_dir=tmp_path / "o")
        with pytest.raises(SeatrigError, match="above 400 Hz"):
            pareto_study(PARAMS, short, points=2, budget=16, timestep=step, evaluate=counting, out_dir=tmp_path / "p")
        assert counting.calls == 0 and not (tmp_path / "o").exists() and not (tmp_path / "p").exists()
    for step in (0.0, -1e-3, math.nan, True):
        with pytest.raises(SeatrigError, match="timestep"):
            SearchSettings(timestep=step)
    assert SearchSettings(timestep=0.002).timestep == 0.002


@pytest.mark.parametrize("command", [
    ["optimize", "--travel-limit", "0.01", "--budget", "8", "--workers", "1", "--out"],
    ["pareto", "--points", "2", "--budget", "8", "--workers", "1", "--out"],
    ["simulate", "--json"],
])
def test_cli_refuses_a_step_the_weighting_cannot_filter_when_reading_the_arguments(short_csv, tmp_path, capsys,
                                                                                    command):
    out = tmp_path / "x"
    code = _exit_status([*command, str(out), "--excitation", short_csv, "--timestep", "0.005"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert "--timestep 0.005 s is not allowed" in err[0] and "below 0.0025 s" in err[0]
    assert not out.exists()  # refused when read: nothing simulated, nothing written


# --- a nominal design that fails while candidates succeed -------------------------------------

def nominal_fails(parameters, excitation, design, timestep=None):
    if design == PARAMS.design:
        raise RuntimeError("nominal solver blew up")
    return analytic(parameters, excitation, design, timestep)


def test_cli_says_the_nominal_failed_instead_of_a_traceback(short_csv, tmp_path, capsys, monkeypatch):
    from seatrig import executors, optimisation
    from seatrig.commands import optimize as command
    real_optimize, real_study = optimisation.optimize, optimisation.pareto_study
    monkeypatch.setattr(optimisation, "optimize", lambda *a, **kw: real_optimize(*a, **{**kw, "evaluate": nominal_fails}))
    monkeypatch.setattr(optimisation, "pareto_study",
                        lambda *a, **kw: real_study(*a, **{**kw, "evaluate": nominal_fails}))
    monkeypatch.setattr(command, "engine_from", lambda args: executors.serial())  # the stand-in runs in this process
    monkeypatch.setattr(command, "_figure_writer", lambda model: None)  # (plots.pareto_figures: not this test's subject)
    assert main(["optimize", "--travel-limit", "0.010", "--excitation", short_csv, "--budget", "16",
                 "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "the paper's seat failed: RuntimeError: nominal solver blew up" in out
    nominal = json.loads((tmp_path / "o" / "result.json").read_text())["nominal"]
    assert nominal["tfe"] is None and "nominal solver blew up" in nominal["error"]
    assert main(["pareto", "--points", "2", "--travel-range", "0.007", "0.011", "--excitation", short_csv,
                 "--budget", "16", "--out", str(tmp_path / "p")]) == 0
    assert "unchanged     the paper's seat failed: RuntimeError: nominal solver blew up" in capsys.readouterr().out


# --- the settings dataclass and the progress line ---------------------------------------------

def test_search_settings_are_checked_once_and_given_one_way(short):
    s = SearchSettings(budget=16, seed=2)
    assert (s.popsize, s.sigma0, s.penalty) == (8, SIGMA0, 10.0)
    with pytest.raises(SeatrigError, match="budget 7 is not allowed"):
        SearchSettings(budget=7)
    with pytest.raises(SeatrigError, match="sigma0"):
        SearchSettings(sigma0=1.5)
    with pytest.raises(TypeError, match="not both"):
        optimize(PARAMS, short, 0.010, s, budget=16, evaluate=analytic)
    # the same search given as settings or as keywords gives the same answer
    a = optimize(PARAMS, short, 0.010, s, evaluate=analytic)
    b = optimize(PARAMS, short, 0.010, budget=16, seed=2, evaluate=analytic)
    assert a.records == b.records and a.design == b.design


def test_search_progress_line_shows_point_evaluations_and_best():
    import io
    from seatrig.commands.optimize import _search_progress
    from seatrig.progress import Progress
    shown = io.StringIO()
    bar = Progress(stream=shown, enabled=True, unit="evaluations")
    _search_progress(bar)({"generation": 2, "evaluations": 16, "budget": 32, "best_feasible_tfe": 0.81234,
                           "point": 3, "points": 4})
    _search_progress(bar)({"generation": 1, "evaluations": 8, "budget": 32, "best_feasible_tfe": None})
    bar.finish()
    first, second = shown.getvalue().split("\r")[1:]
    assert first.startswith("point 3/4 [") and "16/32 evaluations" in first and "gen 2" in first \
        and "best feasible TFE 0.8123" in first and "#" * 15 + "." * 15 in first
    assert "8/32 evaluations" in second and "best feasible TFE -" in second and second.endswith("\n")
    assert Progress(stream=io.StringIO()).mode == "lines"  # not a terminal: plain lines (tests/test_progress.py)
