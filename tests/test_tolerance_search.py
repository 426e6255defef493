"""optimize --margin and the tolerance-aware search (--tolerance ... --max-exceedance P): the
answer's exceedance probability, recomputed by seatrig.robustness's own Monte Carlo, meets P;
reproducible with 1 and 2 workers; a resume gives
the same answer and refuses other tolerance settings; bad options are one line, exit 2."""

from __future__ import annotations

import csv
import dataclasses
import json
import math

import pytest

from seatrig import Parameters, executors, robustness
from seatrig.cli import main
from seatrig.errors import SeatrigError
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import OptimisationInterrupted, ToleranceConstraint, evaluate_design, optimize, penalised
from seatrig.optimisation.records import Evaluation
from seatrig.optimisation.tolerance import OVER_THE_LIMIT, largest_excess, measured, screened
from seatrig import DesignBounds
from seatrig.simulation import DEFAULT_TIMESTEP_S

from analytic_seat import analytic

PARAMS = Parameters.nominal()
# a short floor, a small budget and the tolerances the tolerance-aware answer must meet at the limit
LIMIT, BUDGET, SEED, SAMPLES, P = 0.006, 48, 0, 8, 0.25
TOLERANCES = ["d_s=±0.02e-3", "F_fs=±10%"]


@pytest.fixture(scope="module")
def floor():
    return band_limited_noise(duration=4.0)


@pytest.fixture(scope="module")
def constraint():
    return ToleranceConstraint.from_text(TOLERANCES, PARAMS, P, samples=SAMPLES, seed=SEED)


def timeless(records: list) -> list:
    """The evaluations without their wall times (which differ from run to run)."""
    return [dataclasses.replace(r, wall_time_s=None) for r in records]


def exceedance_by_robustness(design: dict, floor, limit=LIMIT, samples=SAMPLES, seed=SEED) -> dict:
    """P(travel > limit) of `design` by `seatrig robustness`'s Monte Carlo, its own way: the
    tolerances parsed at the design, the same samples and seed (by default)."""
    at = PARAMS.with_design(**design)
    tolerances = dict(robustness.parse_tolerance(t, at) for t in TOLERANCES)
    return robustness.monte_carlo(at, floor, tolerances, samples=samples, seed=seed, travel_limit=limit)


@pytest.fixture(scope="module")
def robust(floor, constraint, tmp_path_factory):
    folder = tmp_path_factory.mktemp("robust")
    return folder, optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=constraint, out_dir=folder)


def test_the_answer_meets_the_exceedance_by_robustness_s_own_monte_carlo(floor, robust):
    plain = optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED)
    assert plain.feasible and plain.travel <= LIMIT
    # How often the tolerances take the plain answer over its limit is not asserted: where the
    # short search ends, and how its travel lies among its neighbours', moves with pycma's version
    # and the machine's last bits (docs/model.md §14): 5.98 mm with pycma 4.6 on one CPU, 6 of
    # the 8 search samples over LIMIT; 5.58 mm with pycma 3.4, none; 5.19 mm on another CPU,
    # 9 of 64 fresh samples above its own travel.
    folder, result = robust
    assert result.feasible and result.travel <= LIMIT
    check = exceedance_by_robustness(result.design, floor)
    assert check["p_exceed"]["estimate"] <= P
    # the reported Monte Carlo is robustness's, sample for sample
    d = json.loads((folder / "result.json").read_text())
    tolerance = d["tolerance"]
    assert tolerance["travels"] == [v["travel"] for v in check["values"]]
    assert tolerance["p_exceed"] == check["p_exceed"] and tolerance["samples"] == SAMPLES and tolerance["seed"] == SEED
    assert tolerance["max_exceedance"] == P and tolerance["allowed_exceedances"] == 2
    assert tolerance["tolerances"] == {"F_fs": {"half_width": 10.0, "relative": True, "unit": "%"},
                                       "d_s": {"half_width": 2e-5, "relative": False, "unit": "SI"}}
    assert d["travel_limit"] == d["effective_travel_limit"] == LIMIT and d["margin"] == 0.0
    # the screen: a Monte Carlo only for the candidates that could become the answer
    measured, screened_out = tolerance["measured_candidates"], tolerance["screened_candidates"]
    assert 0 < measured < BUDGET and measured + sum(screened_out.values()) == BUDGET
    assert all(n > 0 for n in screened_out.values()), screened_out
    assert tolerance["samples_simulated"] == (measured + (d["nominal"]["p_exceed"] is not None)) * SAMPLES
    rows = list(csv.DictReader(open(folder / "evaluations.csv")))
    assert len(rows) == BUDGET and {r["screened"] for r in rows} == {"0", "1"}
    assert all(r["feasible"] == "0" and r["p_exceed"] == "" for r in rows if r["screened"] == "1")
    assert all(float(r["p_exceed"]) <= P for r in rows if r["feasible"] == "1")
    # it hides no better answer: every screened candidate within the limit is no better than the answer
    assert all(float(r["tfe"]) >= result.tfe for r in rows if r["screened"] == "1" and float(r["travel"]) <= LIMIT)


def test_without_the_screen_every_candidate_gets_its_monte_carlo(floor):
    everyone = ToleranceConstraint.from_text(TOLERANCES, PARAMS, P, samples=SAMPLES, seed=SEED, screen=False)
    result = optimize(PARAMS, floor, LIMIT, budget=16, seed=SEED, tolerance=everyone)
    assert result.tolerance["measured_candidates"] == 16 and result.tolerance["samples_simulated"] == 17 * SAMPLES
    assert all(r.tolerance["screened"] is False for r in result.records)
    assert all(r.feasible == (r.travel <= LIMIT and r.tolerance["p_exceed"]["count"] <= 2)
               for r in result.records)


@pytest.mark.slow
def test_the_search_repeats_with_two_worker_processes(floor, constraint, robust):
    _, serial = robust
    with executors.local(2) as pool:
        parallel = optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=constraint, executor=pool)
    assert timeless(parallel.records) == timeless(serial.records) and parallel.design == serial.design
    assert parallel.tolerance == serial.tolerance


class Counting:
    """evaluate_design that counts the simulations it finishes and is interrupted (Ctrl-C in
    the middle of a generation) when it starts its `stop_at`-th one."""

    def __init__(self, stop_at: int | None = None):
        self.finished, self.stop_at = 0, stop_at

    def __call__(self, parameters, excitation, design, timestep=DEFAULT_TIMESTEP_S, full=False):
        if self.stop_at is not None and self.finished + 1 == self.stop_at:
            raise KeyboardInterrupt
        self.finished += 1
        return evaluate_design(parameters, excitation, design, timestep, full)


def test_resume_gives_the_same_answer_and_refuses_other_tolerance_settings(floor, constraint, robust, tmp_path):
    _, full = robust
    first = Counting(stop_at=60)  # in the second or third generation's samples
    with pytest.raises(OptimisationInterrupted):
        optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=constraint, out_dir=tmp_path,
                 evaluate=first)
    rest = Counting()
    resumed = optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=constraint, out_dir=tmp_path,
                       resume=True, evaluate=rest)
    assert timeless(resumed.records) == timeless(full.records)
    assert resumed.design == full.design and resumed.tolerance == full.tolerance
    # nothing lost, nothing simulated twice: the nominal, the candidates, their samples and the final run
    assert first.finished + rest.finished == 1 + BUDGET + full.tolerance["samples_simulated"] + 1
    assert resumed.reused_evaluations > 0  # the unfinished generation's evaluations came from the journal
    for other in (ToleranceConstraint.from_text(TOLERANCES, PARAMS, 0.125, samples=SAMPLES, seed=SEED),
                  ToleranceConstraint.from_text(["d_s=±0.03e-3", "F_fs=±10%"], PARAMS, P, samples=SAMPLES, seed=SEED),
                  ToleranceConstraint.from_text(TOLERANCES, PARAMS, P, samples=12, seed=SEED),
                  None):
        with pytest.raises(SeatrigError, match=r"other settings \(tolerance = "):
            optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=other, out_dir=tmp_path, resume=True)
    with pytest.raises(SeatrigError, match=r"other settings \(margin = 0.0, now 0.0005\)"):
        optimize(PARAMS, floor, LIMIT, budget=BUDGET, seed=SEED, tolerance=constraint, margin=0.0005,
                 out_dir=tmp_path, resume=True)


# --- the pieces, on numbers ----------------------------------------------------------------------

def test_the_quantile_travel_decides_the_count_and_the_penalty_grades_it():
    c = ToleranceConstraint((("d_s", 1e-5, False),), 0.25, samples=8)
    assert c.allowed == 2
    assert ToleranceConstraint((("d_s", 1e-5, False),), 0.29, samples=100).allowed == 29  # not 28 by rounding
    travels = [5.0, 9.0, 6.0, 8.0, 7.0, None, 4.0, 3.0]  # mm; None: a sample that failed
    # the 3rd largest (a failed sample counts as infinitely large): at most 2 exceed exactly when it is <= the limit
    assert c.quantile_travel(travels) == 8.0
    for limit in (7.9, 8.0, 8.5):
        block = measured(travels, c, limit)
        assert (block["p_exceed"]["count"] <= c.allowed) == (block["travel_quantile"] <= limit)
    record = Evaluation({}, tfe=0.9, travel=6e-3, tolerance=measured([t and t * 1e-3 for t in travels], c, 8e-3))
    assert penalised(record, 8e-3).feasible
    over = penalised(record, 7.5e-3)  # nominal within, quantile 8 mm over 7.5: graded by the quantile's excess
    assert not over.feasible and over.violation == pytest.approx(8 / 7.5 - 1)
    failed = penalised(record.updated(tolerance=measured([None] * 3 + [1e-3] * 5, c, 8e-3)), 8e-3)
    assert failed.violation == math.inf and not failed.feasible
    # a screened candidate is never feasible and ranks as if it had the largest measured excess
    excess = largest_excess([record])
    assert excess == pytest.approx(2e-3)
    shadow = Evaluation({}, tfe=0.8, travel=8.2e-3)
    shadow = shadow.updated(tolerance=screened(shadow, excess, 8e-3, OVER_THE_LIMIT))
    ranked = penalised(shadow, 8e-3)
    assert not ranked.feasible and ranked.violation == pytest.approx(10.2 / 8 - 1)


def test_a_tolerance_that_leaves_the_allowed_range_within_the_bounds_is_refused_before_anything_runs():
    with pytest.raises(SeatrigError, match=r"delta_f=±0.05 reaches an impossible value at the bound delta_f=1"):
        ToleranceConstraint.from_text(["delta_f=±0.05"], PARAMS, 0.1).check_within(PARAMS, DesignBounds())
    ToleranceConstraint.from_text(["delta_f=±0.05"], PARAMS, 0.1).check_within(
        PARAMS, DesignBounds().with_text_bounds(["delta_f=0.3:0.9"]))
    with pytest.raises(SeatrigError, match="twice"):
        ToleranceConstraint.from_text(["d_s=±1e-5", "d_s=±2%"], PARAMS, 0.1)
    for p in (-0.1, 1.0, math.nan):
        with pytest.raises(SeatrigError, match="max exceedance"):
            ToleranceConstraint.from_text(TOLERANCES, PARAMS, p)


# --- the margin ----------------------------------------------------------------------------------

def test_the_margin_moves_the_answer_below_the_limit_by_the_margin(floor):
    plain = optimize(PARAMS, floor, 0.010, budget=400, seed=3, evaluate=analytic)
    kept = optimize(PARAMS, floor, 0.010, budget=400, seed=3, evaluate=analytic, margin=0.001)
    assert plain.travel == pytest.approx(0.010, rel=0.01) and plain.travel > 0.009  # on its limit
    assert kept.feasible and kept.travel <= 0.009 and kept.travel == pytest.approx(0.009, rel=0.01)
    d = kept.to_dict()
    assert (d["travel_limit"], d["margin"], d["effective_travel_limit"]) == (0.010, 0.001, 0.010 - 0.001)
    for margin, message in ((-1e-3, ">= 0"), (0.010, "below the travel limit"), (0.02, "below the travel limit"),
                            (math.inf, "finite")):
        with pytest.raises(SeatrigError, match=message):
            optimize(PARAMS, floor, 0.010, budget=8, evaluate=analytic, margin=margin)


# --- the command line ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def floor_csv(floor, tmp_path_factory):
    path = tmp_path_factory.mktemp("floor") / "floor.csv"
    floor.to_csv(path)
    return str(path)


def _options(floor_csv, out, *extra):
    return ["optimize", "--travel-limit", str(LIMIT), "--excitation", floor_csv, "--budget", "16", "--seed", "0",
            "--workers", "1", "--pool", "threads", "--out", str(out), *extra]


def test_cli_writes_and_prints_the_exceedance_and_the_margin(floor_csv, tmp_path, capsys):
    out = tmp_path / "run"
    argv = _options(floor_csv, out, *[f"--tolerance={t}" for t in TOLERANCES], "--max-exceedance", str(P),
                    "--samples", str(SAMPLES), "--margin", "0.0002")
    assert main(argv) == 0
    printed = capsys.readouterr().out
    d = json.loads((out / "result.json").read_text())
    assert (d["travel_limit"], d["margin"], d["effective_travel_limit"]) == (LIMIT, 0.0002, LIMIT - 0.0002)
    assert d["travel"] <= LIMIT - 0.0002 and d["feasible"]
    p = d["tolerance"]["p_exceed"]
    assert d["tolerance"]["travel_limit"] == LIMIT - 0.0002 and p["estimate"] <= P
    assert d["tolerance"]["p_exceed_stated_limit"]["travel_limit"] == LIMIT
    lo, hi = p["ci95"]
    assert (lo, hi) == robustness.wilson_interval(p["count"], SAMPLES)
    assert f"P(travel > 5.800 mm) = {p['estimate']:.3f} (95 % CI {lo:.3f}-{hi:.3f}; {p['count']} of 8 samples)" \
        in printed and "at most 0.25 allowed" in printed
    assert "limit 6.000 mm minus margin 0.200 mm = 5.800 mm" in printed
    # a finished run resumed: the same answer, nothing simulated again
    assert main(argv + ["--resume"]) == 0
    again = json.loads((out / "result.json").read_text())
    assert {**again, "reused_evaluations": 0, "versions": None} == {**d, "reused_evaluations": 0, "versions": None}


@pytest.mark.parametrize("extra, message", [
    (["--margin", "-0.001"], "--margin -0.001 m is not allowed: must be a finite number of metres >= 0"),
    (["--margin", "0.006"], "--margin 0.006 m is not allowed: must be below the travel limit 0.006 m"),
    (["--margin", "nan"], "finite"),
    (["--tolerance", "d_s=±1e-5"], "--tolerance needs --max-exceedance P"),
    (["--max-exceedance", "0.1"], "--max-exceedance applies to the tolerance Monte Carlo"),
    (["--samples", "8"], "--samples applies to the tolerance Monte Carlo"),
    (["--tolerance", "d_s=±1e-5", "--max-exceedance", "1"], "a probability in [0, 1)"),
    (["--tolerance", "d_s=±1e-5", "--max-exceedance", "0.1", "--samples", "1"], "2 samples or more"),
    (["--tolerance", "zz=±1", "--max-exceedance", "0.1"], "not a numeric parameter"),
    (["--tolerance", "delta_f=±0.05", "--max-exceedance", "0.1"], "reaches an impossible value at the bound"),
    (["--tolerance", "d_s=±1e-5", "--max-exceedance", "0.1", "--cases", "cases.toml"], "do not go together"),
])
def test_cli_refuses_bad_margin_and_tolerance_options_in_one_line_writing_nothing(floor_csv, tmp_path, capsys,
                                                                                   extra, message):
    out = tmp_path / "x"
    try:
        code = main(_options(floor_csv, out, *extra))
    except SystemExit as exc:  # argparse's own refusals (a value that is not a finite number)
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()
