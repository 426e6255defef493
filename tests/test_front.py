"""The front of a Pareto study: its hypervolume, the archive of every feasible
evaluation, the HV stopping rule, the two search methods (reproducible with 1 or 2 workers,
resumable after an interruption) and benchmarks/front_quality.py."""

from __future__ import annotations

import csv
import itertools
import json
import random
import subprocess
import sys
from pathlib import Path

import pytest

from seatrig import Parameters, executors
from seatrig.cli import main
from seatrig.excitation import band_limited_noise
from seatrig.optimisation import OptimisationInterrupted, pareto_study
from seatrig.optimisation.front import FrontArchive, hypervolume, reference_point
from seatrig.optimisation.gap_filling import gaps
from seatrig.optimisation.records import Evaluation
from seatrig.optimisation.stopping import HypervolumeStopping

from analytic_seat import analytic, best_within

PARAMS = Parameters.nominal()
BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def short():
    return band_limited_noise(duration=4.0)


# --- the hypervolume ---------------------------------------------------------------------------

def test_hypervolume_of_a_hand_made_front():
    # reference (10 mm, 1.0); points (2 mm, 0.9), (4 mm, 0.8), (7 mm, 0.7): the staircase of
    # rectangles 2-4 mm x 0.1, 4-7 mm x 0.2, 7-10 mm x 0.3 -> 0.2 + 0.6 + 0.9 = 1.7 mm
    front = [(0.002, 0.9), (0.004, 0.8), (0.007, 0.7)]
    assert hypervolume(front, (0.010, 1.0)) == pytest.approx(1.7e-3, rel=1e-12)
    # a dominated point, a duplicate and points outside the box add nothing
    extra = front + [(0.005, 0.85), (0.004, 0.8), (0.012, 0.1), (0.001, 1.2)]
    assert hypervolume(extra, (0.010, 1.0)) == pytest.approx(1.7e-3, rel=1e-12)
    # a point on the box edge adds zero area; none inside: zero
    assert hypervolume([(0.010, 0.5)], (0.010, 1.0)) == 0.0
    assert hypervolume([], (0.010, 1.0)) == 0.0
    # the study's reference point: the range's upper end and the nominal value
    assert reference_point(0.0228, 0.949) == (0.0228, 0.949)
    with pytest.raises(ValueError, match="nominal"):
        reference_point(0.0228, None)


def _brute_force_front(records):
    ok = [r for r in records if r.tfe is not None and r.travel is not None]
    front = []
    for i, r in enumerate(ok):
        dominated = any(q.tfe <= r.tfe and q.travel <= r.travel and (q.tfe < r.tfe or q.travel < r.travel) for q in ok)
        repeated = any(q.tfe == r.tfe and q.travel == r.travel for q in ok[:i])
        if not dominated and not repeated:
            front.append(r)
    return sorted(front, key=lambda r: r.travel)


def test_archive_keeps_exactly_the_non_dominated_feasible_evaluations():
    rng = random.Random(14)
    records = []
    for i in range(400):
        if rng.random() < 0.1:  # a failed evaluation: no numbers
            records.append(Evaluation({}, candidate=i))
            continue
        travel = rng.choice([rng.uniform(0.002, 0.03), round(rng.uniform(0.002, 0.03), 3)])  # ties too
        records.append(Evaluation({}, candidate=i, travel=travel, tfe=round(1.0 - 8 * travel + rng.uniform(0, 0.2), 2)))
    archive = FrontArchive()
    archive.extend(records)
    assert len(archive) == 400
    assert [r.candidate for r in archive.front] == [r.candidate for r in _brute_force_front(records)]
    # HV after n evaluations is the HV of the first n evaluations' front, at every n
    reference = (0.03, 1.0)
    curve = archive.attainment(reference, step=1)
    assert [n for n, _ in curve] == list(range(1, 401))
    for n in (1, 17, 200, 400):
        front = _brute_force_front(records[:n])
        assert curve[n - 1][1] == pytest.approx(hypervolume([(r.travel, r.tfe) for r in front], reference),
                                                rel=1e-12, abs=1e-15)
    # the best within a limit is the lowest TFE at or below it
    for limit in (0.002, 0.01, 0.02, None):
        within = [r for r in records if r.tfe is not None and (limit is None or r.travel <= limit)]
        best = archive.best_within(limit)
        assert (best.tfe if best else None) == (min(r.tfe for r in within) if within else None)


def test_gaps_are_the_staircase_rectangles_inside_the_reference_box():
    front = [Evaluation({}, travel=travel, tfe=tfe)
             for travel, tfe in ((0.002, 1.1), (0.004, 0.9), (0.005, 0.66), (0.009, 0.62), (0.012, 0.6))]
    found = gaps(front, "tfe", (0.010, 1.0))
    # pair 0: TFE clipped at 1.0 -> 2 mm x 0.1; pair 1: 1 mm x 0.24; pair 2: 4 mm x 0.04;
    # pair 3: travel clipped at 10 mm -> 1 mm x 0.02; largest first
    assert [i for _, i in found] == [1, 0, 2, 3]
    assert [g for g, _ in found] == pytest.approx([2.4e-4, 2e-4, 1.6e-4, 2e-5])
    assert gaps(front[:1], "tfe", (0.01, 1.0)) == []


def test_hv_stopping_rule():
    rule = HypervolumeStopping(fraction=0.01, window=4)
    reference = (1.0, 1.0)
    growing = [(0.5, 1 - 0.1 * k) for k in range(1, 9)]  # each better than the last
    assert rule.reason(growing, reference, since=0) is None
    stalled = growing + [(0.9, 0.99)] * 4  # dominated points: no growth over the last 4
    assert "hypervolume grew by 0 %" in rule.reason(stalled, reference, since=0)
    assert rule.reason(stalled, reference, since=9) is None  # this search has made only 3 evaluations
    assert HypervolumeStopping(fraction=0.0).reason(stalled, reference, 0) is None  # off
    assert rule.reason(stalled, None, 0) is None  # no reference point (the nominal design failed)
    # a limit's search stops only once its own best within the limit has settled as well
    def judged(feasible, tfe):
        return Evaluation({}, tfe=tfe, feasible=feasible)
    settled = [judged(True, 0.9)] * 4 + [judged(True, 0.8995)] * 4
    still_gaining = [judged(True, 0.9)] * 4 + [judged(True, 0.85)] * 4
    first_within_late = [judged(False, 0.7)] * 4 + [judged(True, 0.9)] * 4
    assert "this limit's best improved by 0.0556 %" in rule.limit_also_settled(settled, "tfe", "HV rested")
    assert rule.limit_also_settled(still_gaining, "tfe", "HV rested") is None
    assert rule.limit_also_settled(first_within_late, "tfe", "HV rested") is None
    assert rule.limit_also_settled([judged(False, 0.7)] * 8, "tfe", "HV rested") is None
    for bad in ({"fraction": 1.0}, {"fraction": -0.1}, {"window": 0}, {"fraction": float("nan")}):
        with pytest.raises(Exception, match="not allowed"):
            HypervolumeStopping(**bad)


# --- the study's front -------------------------------------------------------------------------

def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("method, budget", [("epsilon", 16), ("comocma", 48), ("surrogate", 32)])
def test_study_front_is_the_archive_of_every_feasible_evaluation(short, tmp_path, method, budget):
    study = pareto_study(PARAMS, short, 3, None, budget=budget, seed=3, out_dir=tmp_path, method=method)
    d = study.to_dict()
    rows = _rows(tmp_path / "evaluations.csv")
    assert len(rows) == d["evaluations"]
    records = [Evaluation({}, travel=float(r["travel"]), tfe=float(r["tfe"])) if r["tfe"] else Evaluation({})
               for r in rows]
    assert [(r["travel"], r["tfe"]) for r in d["front"]] == [(r.travel, r.tfe) for r in _brute_force_front(records)]
    front_csv = _rows(tmp_path / "front.csv")
    assert [float(r["travel"]) for r in front_csv] == [r["travel"] for r in d["front"]]
    hv = d["hypervolume"]
    ref = (hv["reference_point"]["travel"], hv["reference_point"]["tfe"])
    assert ref == (d["travel_range"][1], d["nominal"]["tfe"])
    assert hv["value"] == pytest.approx(hypervolume([(r["travel"], r["tfe"]) for r in d["front"]], ref), rel=1e-12)
    assert hv["attainment"][-1] == [d["evaluations"], hv["value"]]
    assert all(a[1] <= b[1] for a, b in itertools.pairwise(hv["attainment"]))  # HV never falls
    # each named point is the archive's best within its limit, simulated again in full
    for p in d["points"]:
        within = [r for r in d["front"] if r["travel"] <= p["travel_limit"]]
        assert p["tfe"] == min(r["tfe"] for r in within) and p["exposure"]["seat"]["a8"] > 0
    saved = json.loads((tmp_path / "pareto.json").read_text())
    assert saved["points"] == d["points"] and saved["hypervolume"] == hv and saved["method"] == method
    # the best k-design subsets' HV (no reference front given: nothing measured against one)
    from seatrig.optimisation.front_measures import best_subset_hypervolume
    measures = saved["front_measures"]
    assert measures == d["front_measures"] and measures["reference_front"] is None
    pairs = [(r["travel"], r["tfe"]) for r in d["front"]]
    assert [b["k"] for b in measures["best_subsets"]] == [10, 20, 50]
    for b in measures["best_subsets"]:
        assert b["hypervolume"] == best_subset_hypervolume(pairs, ref, b["k"])[0] <= hv["value"] * (1 + 1e-12)
        assert b["fraction_of_front"] == pytest.approx(b["hypervolume"] / hv["value"], rel=1e-12)


def test_study_measured_against_a_reference_front(short, tmp_path):
    # the reference front: a first study's front.csv; a second study (another seed) against it,
    # and the first one against its own front (zero gap, 100 %)
    first = pareto_study(PARAMS, short, 3, None, budget=16, seed=3, out_dir=tmp_path / "a").to_dict()
    from seatrig.optimisation.front_measures import read_reference_front, staircase_gap
    known = read_reference_front(tmp_path / "a" / "front.csv")
    assert known == [(r["travel"], r["tfe"]) for r in first["front"]]
    itself = pareto_study(PARAMS, short, 3, None, budget=16, seed=3, reference_front=known).to_dict()
    own = itself["front_measures"]["reference_front"]
    assert own["hv_fraction"] == 1.0 and own["staircase_gap"]["percent"] == 0.0
    other = pareto_study(PARAMS, short, 3, None, budget=16, seed=4, reference_front=known).to_dict()
    theirs = other["front_measures"]["reference_front"]
    ref = (other["hypervolume"]["reference_point"]["travel"], other["hypervolume"]["reference_point"]["tfe"])
    pairs = [(r["travel"], r["tfe"]) for r in other["front"]]
    assert theirs["hv_fraction"] == pytest.approx(hypervolume(pairs, ref) / hypervolume(known, ref), rel=1e-12)
    assert theirs["staircase_gap"] == staircase_gap(pairs, known).to_dict()
    lo, hi = other["travel_range"]
    assert theirs["staircase_gap_over_limits"] == staircase_gap(pairs, known, (lo, hi)).to_dict()


@pytest.mark.parametrize("method, budget", [("epsilon", 16), ("comocma", 48), ("surrogate", 32)])
def test_seeded_study_is_the_same_with_one_or_two_workers(short, method, budget):
    serial = pareto_study(PARAMS, short, 3, None, budget=budget, seed=5, method=method).to_dict()
    engine = executors.local(2)
    try:
        pooled = pareto_study(PARAMS, short, 3, None, budget=budget, seed=5, method=method, executor=engine).to_dict()
    finally:
        engine.shutdown()
    strip = lambda d: {k: v for k, v in d.items() if k != "versions"}
    assert pooled["front"] == serial["front"] and pooled["hypervolume"] == serial["hypervolume"]
    assert [strip(p) for p in pooled["points"]] == [strip(p) for p in serial["points"]]


def _without_reuse(d: dict) -> dict:
    """A study's dict without what differs between two runs of it: the count of journaled
    evaluations reused and the corner evaluations' wall times."""
    strip = lambda p: {k: v for k, v in p.items() if k not in ("reused_evaluations", "wall_time_s")}
    return {**strip(d), "points": [strip(p) for p in d["points"]], "dominated": [strip(p) for p in d["dominated"]],
            "corners": [strip(c) for c in d["corners"]]}


@pytest.mark.parametrize("method, budget, stop_at", [("epsilon", 24, (2, 2)), ("comocma", 64, (None, 3)),
                                                     ("surrogate", 48, (None, 3)), ("surrogate", 48, ("polish", 2))])
def test_interrupted_study_resumes_to_the_same_front(short, tmp_path, method, budget, stop_at):
    reference = pareto_study(PARAMS, short, 3, None, budget=budget, seed=1, method=method).to_dict()
    seen = []

    def interrupt(info):
        seen.append((info.get("point"), info["generation"]))
        if (info.get("point"), info["generation"]) == stop_at:
            raise KeyboardInterrupt

    with pytest.raises(OptimisationInterrupted):
        pareto_study(PARAMS, short, 3, None, budget=budget, seed=1, method=method, out_dir=tmp_path,
                     progress=interrupt)
    assert seen[-1] == stop_at
    journal = tmp_path / "journal.jsonl"
    journaled = len(journal.read_text().splitlines())
    again = pareto_study(PARAMS, short, 3, None, budget=budget, seed=1, method=method, out_dir=tmp_path,
                         resume=True)
    # replayed from the journal alone: the nominal and the 16 corners, and then what the searches
    # had evaluated before the interruption
    if method == "comocma":  # three iterations, each one kernel's incumbent and its 8 candidates
        before = 1 + 16 + 3 * (1 + 8)
    elif stop_at[0] == "polish":  # the whole surrogate search and the polish's first two rounds (one per limit)
        before = 1 + 16 + again.search.evaluations + 2 * 3
    elif method == "surrogate":  # the Sobol start of 16 and two rounds of 8
        assert again.search.initial == 16
        before = 1 + 16 + 16 + 2 * 8
    else:  # the soft end's search (point 3) and point 2's first two generations of 8
        before = 1 + 16 + again.search.evaluations_per_point[3] + 2 * 8
    assert journaled == 1 + before  # its header and every evaluation before the interruption
    # every one of them is reused (a later candidate that repeats a journaled design of its search
    # is taken from the journal too: one did with the lowest declared pycma), and only the others are
    # simulated and journaled (and then each named point's full simulation)
    assert again.reused_evaluations >= before
    assert len(journal.read_text().splitlines()) - journaled == \
        again.evaluations - again.reused_evaluations + len(again.points)
    assert _without_reuse(again.to_dict()) == _without_reuse(reference)


# --- the command line and the measurement script -----------------------------------------------

@pytest.mark.slow
def test_cli_pareto_method_and_hv_options(short, tmp_path, capsys):
    path = tmp_path / "short.csv"
    short.to_csv(path)
    out = tmp_path / "como"
    assert main(["pareto", "--method", "comocma", "--budget", "40", "--points", "3", "--excitation", str(path),
                 "--workers", "1", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "method comocma" in printed and "hypervolume" in printed
    d = json.loads((out / "pareto_study.json").read_text())
    assert d["method"] == "comocma" and d["search"]["method"] == "comocma"
    filled = d["search"]["gap_filling"]
    polished = d["search"]["polish"]
    assert polished["evaluations"] == 3 * 8 and len(polished["step_sizes"]) == 3
    assert filled["evaluations"] <= 96 and \
        d["evaluations"] == 17 + d["search"]["evaluations"] + polished["evaluations"] + filled["evaluations"]
    assert d["search"]["evaluations"] <= 40
    assert d["stopping"] == {"rule": "hypervolume", "fraction": 1e-3, "window": 24}
    for bad in (["--hv-fraction", "1.5"], ["--hv-fraction", "x"], ["--hv-window", "0"], ["--method", "nsga"],
                ["--polish", "-1"], ["--polish", "2.5"]):
        with pytest.raises(SystemExit) as exc:
            main(["pareto", "--out", str(tmp_path / "bad"), *bad])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and bad[0] in err
    assert not (tmp_path / "bad").exists()
    # a resume with another method is refused in one line
    assert main(["pareto", "--method", "epsilon", "--budget", "40", "--points", "3", "--excitation", str(path),
                 "--workers", "1", "--out", str(out), "--resume"]) == 2
    assert "method" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.subprocess
def test_front_quality_script_quick(tmp_path):
    r = subprocess.run([sys.executable, str(BENCHMARKS / "front_quality.py"), "--quick", "--workers", "2", "--out",
                        str(tmp_path / "q")], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "q" / "front_quality.json").read_text())
    assert set(report["excitations"]) == {"default", "shock"}
    for data in report["excitations"].values():
        # the best-known front is the union of the large-budget runs: none of them exceeds it,
        # and the union of every run holds at least as much
        large = [run for run in data["runs"] if run["name"] in data["best_known_from"]]
        assert len(large) == 2 and all(0 < run["hv_fraction"] <= 1 + 1e-12 for run in large)
        assert data["union_of_every_run_hypervolume"] >= data["best_known_hypervolume"] * (1 - 1e-12)
        assert all(run["hv_fraction"] > 0 for run in data["runs"])
        assert {run["config"]["method"] for run in data["runs"]} == {"epsilon", "comocma", "surrogate"}
        for run in data["runs"]:  # the front's measures against the best-known front
            assert run["staircase_gap"]["travel_range"][0] > 0
            # (a large-budget run's named points are designs of the best-known front: none beats it)
            assert run["worst_named_point_excess_at_its_travel_percent"] >= (-1e-9 if run in large else -50)
            # (fractions of the best-known HV: a run may beat the large-budget runs, but no subset its own front)
            subsets = [run["best_subset_hv_fraction"][k] for k in ("10", "20", "50")]
            assert 0 < subsets[0] <= subsets[1] <= subsets[2] <= run["hv_fraction"] * (1 + 1e-12)
        for run in data["runs"]:
            n = [c[0] for c in run["curve_evaluations"]]
            assert n[-1] == run["evaluations"] and n == sorted(n)
            assert [c[1] for c in run["curve_wall_s"]] == [c[1] for c in run["curve_evaluations"]]
    assert (tmp_path / "q" / "front_quality.png").stat().st_size > 10_000


# --- measures of the front -------------------------------------------------------------------

def test_staircase_gap_of_a_front_equal_to_the_reference_is_zero():
    from seatrig.optimisation.front_measures import staircase_gap
    ref = [(0.002, 0.9), (0.004, 0.8), (0.007, 0.7), (0.010, 0.65)]
    gap = staircase_gap(ref, ref)
    assert gap.percent == 0.0 and (gap.lo, gap.hi) == (0.002, 0.010) and gap.uncovered_to is None
    # dominated and repeated pairs of the front change nothing
    assert staircase_gap(ref + [(0.005, 0.85), (0.004, 0.8)], ref).percent == 0.0


def test_staircase_gap_of_a_missing_point_is_the_hand_computed_one():
    from seatrig.optimisation.front_measures import staircase_gap
    ref = [(0.002, 0.9), (0.004, 0.8), (0.007, 0.7), (0.010, 0.65)]
    # without (4 mm, 0.8): on [4, 7) mm the front's best is 0.9 against 0.8: +12.5 %
    gap = staircase_gap([ref[0], ref[2], ref[3]], ref)
    assert gap.percent == pytest.approx(12.5, rel=1e-12) and gap.at_travel == 0.004
    # without (7 mm, 0.7) but with (8 mm, 0.69): on [7, 8) mm 0.8 against 0.7 (+14.29 %)
    gap = staircase_gap([ref[0], ref[1], (0.008, 0.69), ref[3]], ref)
    assert gap.percent == pytest.approx(100 * 0.1 / 0.7, rel=1e-12) and gap.at_travel == 0.007
    # a front better than the reference somewhere and equal elsewhere: 0 (the worst of the range)
    assert staircase_gap([(0.002, 0.9), (0.003, 0.8), (0.007, 0.7), (0.010, 0.65)], ref).percent == 0.0
    # a front better everywhere: negative, the worst where the reference comes closest (10 mm)
    assert staircase_gap([(0.002, 0.45)], ref).percent == pytest.approx(100 * (0.45 - 0.65) / 0.65)
    # a front whose stiffest design travels more than the reference's: infinite below it
    gap = staircase_gap(ref[1:], ref)
    assert gap.percent is None and gap.uncovered_to == 0.004 and gap.lo == 0.002
    # ... and finite over a range that starts at its stiffest design; the range clips the worst
    gap = staircase_gap([ref[1], (0.008, 0.69), ref[3]], ref, (0.004, 0.010))
    assert (gap.lo, gap.hi) == (0.004, 0.010) and gap.percent == pytest.approx(100 * 0.1 / 0.7)
    assert staircase_gap([ref[1], (0.008, 0.69), ref[3]], ref, (0.008, 0.0095)).percent == pytest.approx(
        100 * (0.69 - 0.7) / 0.7)
    # a range starting between the reference's travels: the reference's best there counts
    assert staircase_gap([(0.003, 0.9)], ref, (0.003, 0.0035)).percent == pytest.approx(0.0)
    with pytest.raises(ValueError, match="outside"):
        staircase_gap(ref, ref, (0.02, 0.03))


def test_best_subset_hypervolume_is_the_brute_force_optimum():
    from seatrig.optimisation.front_measures import best_subset_hypervolume
    rng = random.Random(23)
    reference = (1.0, 1.0)
    for trial in range(30):
        n = rng.randint(1, 9)
        xs = sorted(rng.uniform(0, 1.1) for _ in range(n))
        ys = sorted((rng.uniform(-0.1, 1.1) for _ in range(n)), reverse=True)
        front = list(zip(xs, ys)) + [(rng.uniform(0, 1), rng.uniform(0, 1)) for _ in range(2)]  # dominated ones too
        for k in (1, 2, 3, 4, 10):
            best = max(hypervolume(list(c), reference) for m in range(1, min(k, len(front)) + 1)
                       for c in itertools.combinations(front, m))
            hv, chosen = best_subset_hypervolume(front, reference, k)
            assert hv == pytest.approx(best, rel=1e-12, abs=1e-15), (trial, k)
            assert len(chosen) <= k and hypervolume(chosen, reference) == pytest.approx(hv, rel=1e-12, abs=1e-15)
    # a front of 200 pairs on a convex curve: k = 200 is the whole front's HV, fewer keep less
    front = [(t, (1 - t ** 0.5)) for t in (i / 200 for i in range(200))]
    whole = hypervolume(front, reference)
    assert best_subset_hypervolume(front, reference, 200)[0] == pytest.approx(whole, rel=1e-12)
    assert best_subset_hypervolume(front, reference, 10)[0] < best_subset_hypervolume(front, reference, 20)[0] < whole


def test_front_measures_with_and_without_a_reference_front():
    from seatrig.optimisation.front_measures import front_measures
    ref = [(0.002, 0.9), (0.004, 0.8), (0.007, 0.7)]
    m = front_measures([ref[0], ref[2]], (0.010, 1.0), ref, sizes=(1, 2))
    assert m["hv_target_fraction"] == 0.995
    whole = hypervolume(ref, (0.010, 1.0))
    mine = hypervolume([ref[0], ref[2]], (0.010, 1.0))
    assert m["reference_front"]["hv_fraction"] == pytest.approx(mine / whole)
    assert m["reference_front"]["staircase_gap"]["percent"] == pytest.approx(12.5)
    assert [s["k"] for s in m["best_subsets"]] == [1, 2]
    assert m["best_subsets"][1]["fraction_of_front"] == pytest.approx(1.0)
    assert m["best_subsets"][1]["fraction_of_reference"] == pytest.approx(mine / whole)
    alone = front_measures([ref[0], ref[2]], (0.010, 1.0), sizes=(1,))
    assert alone["reference_front"] is None and "fraction_of_reference" not in alone["best_subsets"][0]
    assert front_measures(ref, None)["best_subsets"] == []


# --- the surrogate-assisted method -------------------------------------------------------------

def _zdt1(x):
    """A two-objective problem with a known front: f1 = x0, f2 = g (1 - sqrt(x0 / g)),
    g = 1 + sum((x_i - 0.5)^2); the front is x_i = 0.5 (i > 0), f2 = 1 - sqrt(f1), of HV 2/3
    below (1, 1)."""
    import numpy as np
    g = 1 + np.sum((np.asarray(x[1:]) - 0.5) ** 2)
    return (float(x[0]), float(g * (1 - np.sqrt(x[0] / g))))


def test_surrogate_core_finds_the_front_of_an_analytic_problem():
    import numpy as np
    from seatrig.optimisation.surrogate import SurrogateCore
    core = SurrogateCore(4, np.random.default_rng(0), initial=32)
    told = 0
    while told < 32 + 20 * 8:
        x = core.ask(8)
        assert len(x) == (32 if told == 0 else 8) and all(((0 <= v) & (v <= 1)).all() for v in x)
        core.tell(x, [_zdt1(v) for v in x])
        told += len(x)
    front = core.front()
    assert len(front) > 60
    # the front's HV: 99 % of the continuous front's (a finite staircase cannot reach 100 %)
    assert hypervolume([tuple(p) for p in front], (1.0, 1.0)) > 0.985 * 2 / 3
    above = front[:, 1] - (1 - np.sqrt(front[:, 0]))  # >= 0: nothing beats the true front
    assert above.min() >= -1e-12 and np.median(above) < 0.005
    # random designs, as many, get nowhere near it
    rng = np.random.default_rng(0)
    random_front = [_zdt1(v) for v in rng.random((32 + 20 * 8, 4))]
    assert hypervolume(random_front, (1.0, 1.0)) < 0.95 * 2 / 3


def test_surrogate_rounds_end_with_a_one_fifth_rule_step_from_the_lowest_criterion_design():
    """Each round's last design is a Gaussian step from the design of lowest criterion told so
    far (on the simulations, not the surrogate); the step size grows after a step that lowered
    the criterion and shrinks after one that did not, by the 1/5 success rule's factors."""
    import numpy as np
    from seatrig.optimisation import surrogate
    core = surrogate.SurrogateCore(4, np.random.default_rng(3), initial=32)
    start = core.ask(8)
    assert len(start) == 32
    core.tell(start, [_zdt1(v) for v in start])
    successes = failures = 0
    for _ in range(25):
        told = [(np.asarray(x), np.asarray(y)) for x, y in zip(core.x, core.y) if y is not None]
        best_x, best_y = min(told, key=lambda t: t[1][1])
        sigma = core.soft_sigma
        x = core.ask(8)
        step = x[-1] - best_x
        # a step of that size (clipped at the box): within 6 sigma in every coordinate
        assert np.all(np.abs(step) <= 6 * sigma + 1e-12) and np.any(step != 0)
        y = [_zdt1(v) for v in x]
        core.tell(x, y)
        lowered = y[-1][1] < best_y[1]
        factor = surrogate.SOFT_UP if lowered else surrogate.SOFT_UP ** -0.25
        lo, hi = surrogate.SOFT_SIGMA_RANGE
        assert core.soft_sigma == pytest.approx(min(max(sigma * factor, lo), hi), rel=1e-12)
        successes += lowered
        failures += not lowered
    assert successes and failures  # both branches of the rule were taken


def test_surrogate_hv_improvement_is_the_hypervolume_gained():
    import numpy as np
    from seatrig.optimisation.surrogate import hv_improvements, non_dominated_rows
    rng = random.Random(5)
    reference = (1.0, 1.0)
    for _ in range(20):
        pairs = [(rng.uniform(0, 1.2), rng.uniform(0, 1.2)) for _ in range(rng.randint(0, 8))]
        front = non_dominated_rows(np.array(pairs).reshape(-1, 2))
        points = np.array([(rng.uniform(-0.1, 1.2), rng.uniform(-0.1, 1.2)) for _ in range(10)])
        base = hypervolume([tuple(p) for p in front], reference)
        expected = [hypervolume([tuple(p) for p in front] + [tuple(q)], reference) - base for q in points]
        assert hv_improvements(front, points, reference) == pytest.approx(expected, abs=1e-12)


def test_surrogate_study_draws_from_its_own_generator(short):
    import numpy as np
    np.random.seed(1)
    first = pareto_study(PARAMS, short, 2, None, budget=16, seed=2, method="surrogate", fill=0).to_dict()
    np.random.seed(99)  # numpy's global state changes nothing, and the method leaves it alone
    state = np.random.get_state()[1].copy()
    second = pareto_study(PARAMS, short, 2, None, budget=16, seed=2, method="surrogate", fill=0).to_dict()
    assert (np.random.get_state()[1] == state).all()
    assert second["front"] == first["front"] and second["search"] == first["search"]
    other = pareto_study(PARAMS, short, 2, None, budget=16, seed=3, method="surrogate", fill=0).to_dict()
    assert other["front"] != first["front"]


def test_surrogate_study_is_the_same_on_worker_threads(short):
    serial = pareto_study(PARAMS, short, 2, None, budget=16, seed=2, method="surrogate", fill=8).to_dict()
    with executors.local(2, pool="threads") as engine:
        threaded = pareto_study(PARAMS, short, 2, None, budget=16, seed=2, method="surrogate", fill=8,
                                executor=engine).to_dict()
    assert threaded["front"] == serial["front"] and threaded["hypervolume"] == serial["hypervolume"]
    assert [p["design"] for p in threaded["points"]] == [p["design"] for p in serial["points"]]


# --- the named points' polish ----------------------------------------------------------------

def test_polish_brings_the_named_points_onto_the_known_front(short, tmp_path):
    """With the same evaluations in all, the polished study's named points lie far nearer the
    known front than those of a study that spends them on the surrogate instead."""
    kw = dict(points=5, travel_range=None, seed=0, method="surrogate", fill=0, evaluate=analytic)
    polished_study = pareto_study(PARAMS, short, budget=64, polish=8, out_dir=tmp_path, **kw)
    plain_study = pareto_study(PARAMS, short, budget=64 + 5 * 8, polish=0, **kw)
    polished, plain = polished_study.to_dict(), plain_study.to_dict()
    assert polished["evaluations"] == plain["evaluations"] == 17 + 64 + 5 * 8
    assert polished["search"]["polish"]["evaluations"] == 40 and "polish" not in plain["search"]
    # (the journal's settings: without a polish as before it existed, so older studies still resume)
    assert polished_study.settings["polish"] == 8 and "polish" not in plain_study.settings
    excess = lambda d: max(p["tfe"] - best_within(p["travel_limit"]) for p in d["points"])  # noqa: E731
    assert min(p["tfe"] - best_within(p["travel_limit"]) for p in polished["points"]) >= -1e-12  # nothing beats it
    assert excess(polished) < 0.01 and excess(polished) < excess(plain) / 5
    rows = _rows(tmp_path / "evaluations.csv")
    assert sum(r["kind"] == "polish" for r in rows) == 40
    assert {p["found_by"] for p in polished["points"]} & {f"the polish of point {i}" for i in range(1, 6)}


def test_polish_draws_around_each_limits_best_and_widens_after_a_success():
    """Each round, one design per travel limit within a few step sizes of the archive's best
    design within that limit; the step size grows by UP after a design that met the limit
    below its centre's criterion, and shrinks by DOWN otherwise."""
    import numpy as np
    from seatrig.optimisation import polish
    from seatrig.optimisation.objective import from_unit, to_unit
    from seatrig.optimisation.settings import SearchSettings
    search = SearchSettings(seed=4)
    rng = np.random.default_rng(1)
    prior = [Evaluation(**analytic(None, None, from_unit(x, search.bounds))) for x in rng.random((40, 4))]
    archive = FrontArchive()
    archive.extend(prior)
    limits = [0.0085, 0.0095, 0.011]
    assert all(archive.best_within(limit) is not None for limit in limits)
    method = polish.LimitPolish(archive, search, limits, budget=3 * 6, prior=prior)
    successes = failures = 0
    while not method.stop():
        centres = {i: archive.best_within(limit) for i, limit in enumerate(limits)}
        sigma = list(method.sigma)
        candidates = method.ask()
        assert len(candidates) == 3
        records = [analytic(None, None, c.design) for c in candidates]
        method.tell(candidates, records)
        for c, r, i in zip(candidates, records, (2, 1, 0)):  # the softest limit first
            step = np.asarray(c.x) - to_unit(centres[i].design, search.bounds)
            assert np.all(np.abs(step) <= 6 * sigma[i] + 1e-12)
            better = r["travel"] <= limits[i] and r["tfe"] < centres[i].tfe
            lo, hi = polish.SIGMA_RANGE
            assert method.sigma[i] == pytest.approx(min(max(sigma[i] * (polish.UP if better else polish.DOWN), lo), hi))
            successes += better
            failures += not better
    assert method.evaluations == 18 and successes and failures
