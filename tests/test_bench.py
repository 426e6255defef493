"""The benchmark (benchmarks/bench.py) measures what it says it measures.

Speed itself is not asserted (timed verdicts are flaky on a loaded machine); what is checked
is what each figure is the time *of*: the bare loops step the model `simulate` steps for as
many steps as they divide by, the full runs are the real simulation, the duration runs
simulate the excitation they name, the recorded-excitation tasks are small when shared and
give the unshared answers, and the targets' verdicts follow from the numbers with the
thresholds docs/performance.md documents.
"""

import hashlib
import json
import math
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from seatrig.evaluation import evaluate_design
from seatrig.excitation import band_limited_noise
from seatrig.parameters import Parameters
from seatrig.simulation import Stepper, simulate

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import bench  # noqa: E402  (a development tool beside the package, not in it)

NOMINAL = Parameters.nominal()
TIMESTEP = 1e-3


def _mjb_digest(model) -> str:
    """The compiled model's binary image, hashed here, not by the benchmark's code."""
    image = np.empty(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, image)
    return hashlib.sha256(image.tobytes()).hexdigest()[:16]


def _finite_positive(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """One quick benchmark through the CLI, its stdout and its JSON: one repetition of each
    figure (not the quick default, so that the tests also see --repeats reach every figure)."""
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench.py"), "--quick", "--repeats", "1",
                           "--json", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout, json.loads(out.read_text())


def test_step_cost_times_the_full_simulation_against_bare_steps_of_its_own_model():
    excitation = band_limited_noise(duration=4.0)
    cost = bench.measure_step_cost(NOMINAL, excitation, TIMESTEP, repeats=1)
    # the bare loops stepped the model simulate steps (simulate = Stepper(..., scene=False).run())
    assert cost["bare_model_fingerprint"] == _mjb_digest(Stepper(NOMINAL, excitation, TIMESTEP, scene=False).model)
    # ... for as many steps as the per-step figures are divided by
    assert cost["steps"] == excitation.n
    for key in ("bare_nstep_reached_time_s", "bare_python_loop_reached_time_s"):
        assert cost[key] == pytest.approx(excitation.n * TIMESTEP, rel=1e-9), key
    # the timed full runs are the full simulation: the same criteria as simulate's, bit for bit
    result = simulate(NOMINAL, excitation, TIMESTEP)
    assert (cost["full_tfe"], cost["full_travel_m"]) == (float(result.tfe), float(result.travel))


def _report(ratio=1.2, real_time=400.0, efficiency=0.95, pareto_s=None, longest_s=60.0, peak_mb=300.0,
            evaluations=None):
    return {"step_cost": {"ratio": ratio, "real_time_factor": real_time},
            "throughput": {"efficiency": efficiency}, "pareto": {"wall_s": pareto_s, "evaluations": evaluations},
            "durations": [{"duration_s": 10.0, "peak_rss_mb": 250.0},
                          {"duration_s": longest_s, "peak_rss_mb": peak_mb}]}


# The thresholds as docs/performance.md's table documents them (not the module's constants).
@pytest.mark.parametrize("target, report, met", [
    ("step_ratio_le_1.6", _report(ratio=1.599), True),
    ("step_ratio_le_1.6", _report(ratio=1.601), False),
    ("real_time_factor_ge_300", _report(real_time=300.5), True),
    ("real_time_factor_ge_300", _report(real_time=299.5), False),
    ("scaling_ge_0.9N", _report(efficiency=0.901), True),
    ("scaling_ge_0.9N", _report(efficiency=0.899), False),
    ("pareto_le_60s", _report(pareto_s=59.9), True),
    ("pareto_le_60s", _report(pareto_s=60.1), False),
    ("pareto_le_60s", _report(pareto_s=None), None),
    ("pareto_evaluations_le_800", _report(evaluations=800), True),
    ("pareto_evaluations_le_800", _report(evaluations=801), False),
    ("pareto_evaluations_le_800", _report(evaluations=None), None),
    ("memory_1h_lt_2GB", _report(longest_s=3600.0, peak_mb=2047.0), True),
    ("memory_1h_lt_2GB", _report(longest_s=3600.0, peak_mb=2049.0), False),
    ("memory_1h_lt_2GB", _report(longest_s=600.0, peak_mb=100.0), None),  # no 1 h run: not measured
])
def test_target_verdicts_follow_the_measured_numbers(target, report, met):
    verdict = bench.check_targets(report)[target]
    assert verdict["met"] is met
    expected_value = {"step_ratio_le_1.6": report["step_cost"]["ratio"],
                      "real_time_factor_ge_300": report["step_cost"]["real_time_factor"],
                      "scaling_ge_0.9N": report["throughput"]["efficiency"],
                      "pareto_le_60s": report["pareto"]["wall_s"],
                      "pareto_evaluations_le_800": report["pareto"]["evaluations"],
                      "memory_1h_lt_2GB": report["durations"][-1]["peak_rss_mb"] if met is not None else None}[target]
    assert verdict["value"] == expected_value


@pytest.mark.subprocess
def test_quick_benchmark_reports_what_it_ran(quick_run):
    _, report = quick_run
    assert report["quick"] is True and report["repeats"] == 1 != bench.QUICK_REPEATS
    cores = report["machine"]["cores_usable"]
    assert isinstance(cores, int) and 1 <= cores <= report["machine"]["cores_total"]
    excitation = band_limited_noise(duration=10.0)  # the quick benchmark's excitation
    assert report["excitation"]["fingerprint"] == excitation.fingerprint
    step = report["step_cost"]
    assert step["bare_model_fingerprint"] == _mjb_digest(Stepper(NOMINAL, excitation, TIMESTEP, scene=False).model)
    assert step["bare_nstep_reached_time_s"] == pytest.approx(excitation.n * TIMESTEP, rel=1e-9)
    result = simulate(NOMINAL, excitation, TIMESTEP)
    assert (step["full_tfe"], step["full_travel_m"]) == (float(result.tfe), float(result.travel))
    for key in ("bare_mj_step_nstep_s", "bare_mj_step_python_loop_s", "full_simulation_s", "simulate_only_s",
                "criteria_per_step_s"):
        assert 1e-9 < step[key] < 1e-2, key  # seconds per 1 ms step of a 2-body rig: sane, not fast
    for key in ("ratio", "real_time_factor", "bare_real_time_factor"):
        assert _finite_positive(step[key]), key
    through = report["throughput"]
    assert through["workers"] == cores and through["evaluations"] % cores == 0
    for key in ("one_worker_per_s", "n_workers_per_s", "speedup", "machine_speedup_pure_cpu"):
        assert _finite_positive(through[key]), key
    assert report["pareto"]["wall_s"] is None and "skipped" in report["pareto"]["status"]


@pytest.mark.subprocess
def test_quick_benchmark_duration_runs_simulate_the_excitation_they_name(quick_run):
    _, report = quick_run
    rows = report["durations"]
    assert [row["duration_s"] for row in rows] == list(bench.QUICK_DURATIONS_S)
    for row in rows:
        excitation = band_limited_noise(duration=row["duration_s"], sample_rate=1.0 / TIMESTEP)
        result = simulate(NOMINAL, excitation, TIMESTEP)
        assert row["samples"] == round(row["duration_s"] * 1000) + 1
        assert (row["tfe"], row["travel_m"]) == (float(result.tfe), float(result.travel))
        assert row["peak_rss_mb"] >= row["baseline_rss_mb"] > 0
    # the recorded time history grows in proportion to the duration (60 s / 10 s)
    assert rows[1]["record_mb"] / rows[0]["record_mb"] == pytest.approx(rows[1]["samples"] / rows[0]["samples"],
                                                                        rel=1e-3)


@pytest.mark.subprocess
def test_quick_benchmark_shared_recorded_excitation_is_small_and_gives_the_same_answers(quick_run, tmp_path):
    _, report = quick_run
    sharing = report["sharing"]
    assert sharing["kind"] == "csv" and sharing["stand_in"] == "ExcitationRef"
    samples = sharing["samples"]
    assert samples == round(bench.SHARING_EXCITATION_S * 1000) + 1
    # unshared, each task carried the three float64 arrays; shared, a fingerprint-sized handle
    assert sharing["unshared_task_bytes"] > 3 * 8 * samples
    assert sharing["shared_task_bytes"] < 2000
    # both paths give what this process computes for the same recorded file and designs
    recorded = bench.recorded_copy(band_limited_noise(duration=bench.SHARING_EXCITATION_S), str(tmp_path))
    expected = [evaluate_design(NOMINAL, recorded, d, TIMESTEP)["tfe"]
                for d in bench.sample_designs(sharing["evaluations"])]
    assert sharing["tfe_unshared"] == expected and sharing["tfe_shared"] == expected
    assert _finite_positive(sharing["unshared_per_s"]) and _finite_positive(sharing["shared_per_s"])


@pytest.mark.subprocess
def test_quick_benchmark_evaluation_cost_times_the_two_evaluations_of_the_same_numbers(quick_run):
    _, report = quick_run
    cost = report["evaluation_cost"]
    excitation = band_limited_noise(duration=10.0)
    full = simulate(NOMINAL, excitation, TIMESTEP)  # the nominal design, computed here from the full record
    assert cost["tfe_vdv_ratio_travel"] == [full.tfe, full.vdv_ratio, full.travel] and cost["identical"] is True
    assert cost["excitation_s"] == excitation.duration and cost["repeats"] == 1
    for key in ("criteria_only_s", "full_record_s"):
        assert 1e-4 < cost[key] < 60, key
    assert cost["saving_vs_full"] == pytest.approx(1 - cost["criteria_only_s"] / cost["full_record_s"])
    assert cost["full_record_mb"] == pytest.approx(17 * cost["criteria_only_record_mb"])


@pytest.mark.subprocess
def test_quick_benchmark_compares_processes_and_threads_on_the_same_designs(quick_run):
    _, report = quick_run
    pools = report["pools"]
    cores = report["machine"]["cores_usable"]
    assert pools["workers"] == cores and pools["evaluations"] == 2 * cores and pools["identical_records"] is True
    for key in ("processes_per_s", "threads_per_s", "threads_over_processes"):
        assert _finite_positive(pools[key]), key
    # the start-up runs an evaluation: it cannot take less than that evaluation did
    assert pools["threads_startup_s"] >= pools["first_evaluation_s"] > 0
    assert pools["processes_startup_s"] > 0 and pools["default_pool"] == "processes"


def test_pool_start_child_reports_its_own_first_evaluation():
    row = bench.pool_start_child("threads", 1, True, TIMESTEP)
    assert row["engine_to_first_result_s"] >= row["first_evaluation_s"] > 0


@pytest.mark.subprocess
def test_quick_benchmark_table_shows_the_measured_numbers(quick_run):
    stdout, report = quick_run
    assert f"{report['step_cost']['ratio']:.3f}x" in stdout
    assert f"{report['sharing']['unshared_task_bytes']:,d}" in stdout
    assert f"{report['sharing']['shared_task_bytes']:,d}" in stdout
    assert "TFEs identical" in stdout
    assert f"{report['evaluation_cost']['criteria_only_s'] * 1e3:.1f} ms" in stdout and "numbers identical" in stdout
    pools = report["pools"]
    assert f"{pools['processes_per_s']:.2f} / {pools['threads_per_s']:.2f}" in stdout and "records identical" in stdout
    assert f"{pools['processes_startup_s']:.2f} / {pools['threads_startup_s']:.2f} s" in stdout


@pytest.mark.subprocess
def test_bad_repeats_are_refused(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench.py"), "--repeats", "0"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--repeats" in done.stderr and "Traceback" not in done.stderr
    with pytest.raises(SystemExit) as exc:
        bench.main(["--repeats", "0"])
    assert exc.value.code == 2


def test_unwritable_json_is_refused_before_measuring(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert bench.main(["--quick", "--json", str(blocker / "sub" / "bench.json")]) == 2
    assert "cannot be written" in capsys.readouterr().err
