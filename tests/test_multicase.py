"""Multi-case optimisation: worst-case (or weighted-mean) TFE with the travel limit in every case."""

import json
import subprocess
import sys

import pytest

from seatrig import Parameters, SeatrigError
from seatrig import excitation as ex
from seatrig.cases import LoadCase, builtin_cases
from seatrig.optimisation import CasesObjective, optimize


@pytest.fixture(scope="module")
def two_cases():
    floor = ex.band_limited_noise(duration=5.0, fade=1.0)
    light, heavy = [c for c in builtin_cases(Parameters.nominal(), floor) if c.name in ("light", "heavy")]
    return [light, LoadCase("heavy, rough", heavy.parameters, ex.band_limited_noise(duration=5.0, fade=1.0,
                                                                                   rms_acceleration=1.4, seed=9), 2.0)]


def test_objective_combines_the_cases(two_cases):
    from seatrig import simulate
    design = {"d_s": 1.6e-3, "d_o": 1.1e-3, "l_o": 20e-3, "delta_f": 0.5}
    worst, mean = CasesObjective(two_cases, "worst"), CasesObjective(two_cases, "mean")
    a, b = worst(None, None, design), mean(None, None, design)
    direct = [simulate(c.parameters.with_design(**design), c.excitation) for c in two_cases]
    assert [c["tfe"] for c in a["cases"]] == [r.tfe for r in direct]
    assert a["tfe"] == max(r.tfe for r in direct) and a["travel"] == max(r.travel for r in direct)
    assert b["tfe"] == pytest.approx((direct[0].tfe + 2.0 * direct[1].tfe) / 3.0)
    assert worst.fingerprint != mean.fingerprint
    with pytest.raises(SeatrigError, match="case objective"):
        CasesObjective(two_cases, "best")


def test_two_case_optimisation_never_breaks_the_limit_in_either_case(two_cases):
    objective = CasesObjective(two_cases)
    limit = 0.9 * objective(None, None, Parameters.nominal().design)["travel"]
    result = optimize(two_cases[0].parameters, two_cases[0].excitation, limit, budget=24, seed=2, evaluate=objective)
    assert result.feasible
    assert all(c["travel"] <= limit for c in result.cases) and len(result.cases) == 2
    feasible = [r for r in result.records if r.feasible]
    assert feasible and all(max(c["travel"] for c in r.cases) <= limit for r in feasible)


@pytest.mark.slow
@pytest.mark.subprocess
def test_cli_optimize_with_cases_reports_the_single_case_optimum(tmp_path):
    (tmp_path / "c.toml").write_text(
        '[[case]]\nname = "paper"\n[case.excitation]\nkind = "band_limited_noise"\nduration = 5.0\nfade = 1.0\n'
        '[[case]]\nname = "heavy"\noperator = "heavy"\n[case.excitation]\nkind = "band_limited_noise"\n'
        'duration = 5.0\nfade = 1.0\nseed = 4\n')
    r = subprocess.run([sys.executable, "-m", "seatrig.cli", "optimize", "--cases", "c.toml", "--travel-limit", "0.006",
                        "--budget", "16", "--workers", "1", "--out", "o"], capture_output=True, text=True, cwd=tmp_path,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    d = json.loads((tmp_path / "o" / "result.json").read_text())
    assert [c["case"] for c in d["cases"]] == ["paper", "heavy"] and d["cases_combined"] == "worst"
    assert all(c["travel"] <= 0.006 for c in d["cases"])
    s = d["single_case_optimum"]
    assert s["case"] == "paper" and len(s["cases"]) == 2
    assert s["meets_limit_in_every_case"] == (max(c["travel"] for c in s["cases"]) <= 0.006)
