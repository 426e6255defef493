import subprocess
import sys

import numpy as np
import pytest

from seatrig import Parameters, SeatrigError, robustness
from seatrig import excitation as ex


def linear_stand_in(p):
    """TFE and travel linear in d_s and d_o: analytic derivatives and exceedance probabilities."""
    return 0.9 + 40.0 * (p.d_s - 1.8e-3) - 100.0 * (p.d_o - 1e-3), 0.012 + 5.0 * (p.d_s - 1.8e-3) + 2.0 * (p.d_o - 1e-3)


def test_sensitivities_of_a_linear_stand_in_are_exact():
    s = robustness.sensitivities(Parameters.nominal(), None, evaluate=linear_stand_in)
    assert s["variables"]["d_s"]["tfe"]["derivative"] == pytest.approx(40.0)
    assert s["variables"]["d_o"]["travel"]["derivative"] == pytest.approx(2.0)
    assert s["variables"]["l_o"]["tfe"]["derivative"] == pytest.approx(0.0, abs=1e-9)
    assert s["variables"]["d_s"]["tfe"]["uncertainty"] == pytest.approx(0.0, abs=1e-6)


def test_monte_carlo_probability_brackets_the_analytic_one():
    # travel = 0.012 + 5 (d_s - 1.8e-3), d_s uniform in ±0.1e-3: P(travel > 0.0122) = P(d_s > 1.84e-3) = 0.3
    p = Parameters.nominal()
    mc = robustness.monte_carlo(p, None, {"d_s": 0.1e-3}, samples=400, seed=3, travel_limit=0.0122,
                                evaluate=linear_stand_in)
    lo, hi = mc["p_exceed"]["ci95"]
    assert lo <= 0.3 <= hi and hi - lo < 0.1
    assert mc["travel"]["mean"] == pytest.approx(0.012, abs=2e-5)
    # uniform in ±X: std = X / sqrt(3)
    assert mc["tfe"]["std"] == pytest.approx(40.0 * 0.1e-3 / np.sqrt(3), rel=0.1)


@pytest.mark.slow
def test_monte_carlo_is_reproducible_with_its_seed_and_parallel_equals_serial():
    from seatrig import executors
    p = Parameters.nominal().with_design(delta_f=0.5)
    e = ex.band_limited_noise(duration=4.0, fade=1.0)
    tol = {"d_s": 0.03e-3, "F_fs": 10.0}
    a = robustness.monte_carlo(p, e, tol, samples=6, seed=1, travel_limit=0.005)
    b = robustness.monte_carlo(p, e, tol, samples=6, seed=1, travel_limit=0.005)
    c = robustness.monte_carlo(p, e, tol, samples=6, seed=2, travel_limit=0.005)
    assert a["values"] == b["values"] and a["values"] != c["values"]
    with executors.local(2) as pool:
        d = robustness.monte_carlo(p, e, tol, samples=6, seed=1, travel_limit=0.005, executor=pool)
    assert d["values"] == a["values"]


@pytest.mark.parametrize("text, message", [("d_s=0.1", None), ("d_s=±2%", None), ("d_s=+-1e-5", None),
                                           ("d_s~1", "is not NAME=±X"), ("wobble=±1", "not a numeric parameter"),
                                           ("breakaway_sign=±1", "not a numeric parameter"), ("d_s=±0", "> 0")])
def test_tolerance_parsing(text, message):
    p = Parameters.nominal()
    if message is None:
        name, width = robustness.parse_tolerance(text, p)
        assert name == "d_s" and width > 0
        if "%" in text:
            assert width == pytest.approx(0.02 * p.d_s)
    else:
        with pytest.raises(SeatrigError, match=message):
            robustness.parse_tolerance(text, p)


def test_an_impossible_tolerance_is_refused():
    with pytest.raises(SeatrigError, match="make it narrower"):
        robustness.draw_samples(Parameters.nominal(), {"delta_f": 0.2}, 50, 0)


@pytest.mark.slow
@pytest.mark.subprocess
def test_cli_end_to_end(tmp_path):
    import json
    csv = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0, fade=1.0).to_csv(csv)
    r = subprocess.run([sys.executable, "-m", "seatrig.cli", "robustness", "--excitation", str(csv), "--design", "delta_f=0.5",
                        "--tolerance", "d_s=±0.02e-3", "--tolerance", "d_o=±2%", "--samples", "4", "--workers", "2",
                        "--travel-limit", "0.004", "--out", str(tmp_path / "rob")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    data = json.loads((tmp_path / "rob" / "robustness.json").read_text())
    assert (tmp_path / "rob" / "robustness.png").stat().st_size > 10_000
    assert set(data["sensitivities"]["variables"]) == {"d_s", "d_o", "l_o", "delta_f"}
    assert len(data["monte_carlo"]["values"]) == 4 and "p_exceed" in data["monte_carlo"]
    # stderr is a pipe: a plain progress line at the start of each phase and the last state of each
    progress = [line for line in r.stderr.splitlines() if line.startswith("progress: ")]
    assert progress[0].startswith("progress: sensitivities: 1/17 simulations"), r.stderr
    assert any(line.startswith("progress: sensitivities: 17/17 simulations") for line in progress)
    assert any(line.startswith("progress: Monte Carlo: 1/4 simulations") for line in progress)
    assert progress[-1].startswith("progress: Monte Carlo: 4/4 simulations") and "\r" not in r.stderr
    bad = subprocess.run([sys.executable, "-m", "seatrig.cli", "robustness", "--tolerance", "zz=1", "--out", str(tmp_path / "x")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "not a numeric parameter" in bad.stderr and bad.stderr.count("\n") == 1


def test_robustness_figure_is_a_nonempty_image(tmp_path):
    import matplotlib.image as mpimg
    from seatrig import plots
    p = Parameters.nominal()
    summary = {"sensitivities": robustness.sensitivities(p, None, evaluate=linear_stand_in),
               "monte_carlo": robustness.monte_carlo(p, None, {"d_s": 0.1e-3}, samples=50, seed=0, travel_limit=0.0122,
                                                     evaluate=linear_stand_in)}
    (path,) = plots.robustness_figures(summary, tmp_path)
    image = mpimg.imread(path)
    assert image.shape[:2] == (480, 1500) and image.std() > 0.05


def test_result_files_of_another_major_version_are_refused(tmp_path):
    import json
    from seatrig import results
    path = tmp_path / "result.json"
    path.write_text(json.dumps({"design": Parameters.nominal().design, "versions": {"seatrig": "9.0.0"}}))
    with pytest.raises(SeatrigError, match="written by seatrig 9.0.0"):
        results.best_design(path)
    path.write_text(json.dumps({"optimised": {"design": Parameters.nominal().with_design(d_s=1.5e-3).design}}))
    assert results.best_design(path)[0]["d_s"] == 1.5e-3  # a report.json's optimised design
    path.write_text("{not json")
    with pytest.raises(SeatrigError, match="cannot read"):
        results.best_design(path)


def test_monte_carlo_and_sensitivities_simulate_with_the_given_timestep():
    from seatrig import executors, simulate
    p = Parameters.nominal().with_design(delta_f=0.5)
    e = ex.band_limited_noise(duration=4.0, fade=1.0, sample_rate=2000.0)
    tol = {"d_s": 0.03e-3}
    at_half_ms = [simulate(s, e, timestep=0.0005) for s in robustness.draw_samples(p, tol, 2, 1)]
    at_1_ms = [simulate(s, e, timestep=0.001) for s in robustness.draw_samples(p, tol, 2, 1)]
    assert abs(at_half_ms[0].tfe - at_1_ms[0].tfe) > 1e-6  # the step matters, so the check below can fail
    expected = [v for r in at_half_ms for v in (r.tfe, r.travel)]
    flat = lambda mc: [v for r in mc["values"] for v in (r["tfe"], r["travel"])]
    serial = robustness.monte_carlo(p, e, tol, samples=2, seed=1, timestep=0.0005)
    assert flat(serial) == pytest.approx(expected, rel=1e-12)
    with executors.local(1) as pool:
        parallel = robustness.monte_carlo(p, e, tol, samples=2, seed=1, timestep=0.0005, executor=pool)
    assert flat(parallel) == pytest.approx(expected, rel=1e-12)
    sens = robustness.sensitivities(p, e, evaluate=None, timestep=0.0005)
    assert sens["tfe"] == pytest.approx(simulate(p, e, timestep=0.0005).tfe, rel=1e-12)


def test_cli_honours_timestep(tmp_path):
    import json
    from seatrig import simulate
    from seatrig.cli import main
    csv = tmp_path / "floor.csv"
    ex.band_limited_noise(duration=4.0, fade=1.0).to_csv(csv)
    out = tmp_path / "rob"
    assert main(["robustness", "--excitation", str(csv), "--tolerance", "d_s=±0.02e-3", "--samples", "2",
                 "--workers", "1", "--timestep", "0.0005", "--out", str(out)]) == 0
    data = json.loads((out / "robustness.json").read_text())
    floor = ex.load_csv(csv, sample_rate=2000.0)
    nominal = simulate(Parameters.nominal(), floor, timestep=0.0005)
    assert data["sensitivities"]["tfe"] == pytest.approx(nominal.tfe, rel=1e-12)
    assert data["timestep"] == 0.0005
    sample = robustness.draw_samples(Parameters.nominal(), {"d_s": 0.02e-3}, 2, 0)[0]
    assert data["monte_carlo"]["values"][0]["tfe"] == pytest.approx(simulate(sample, floor, timestep=0.0005).tfe,
                                                                    rel=1e-12)
