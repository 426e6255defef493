"""The example scripts run as a user copies them (short durations)."""

import subprocess
import sys
from pathlib import Path

import pytest

from seatrig import excitation as ex

pytestmark = pytest.mark.subprocess  # each script in a child process, as a user runs it

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def run(name, *args, cwd):
    r = subprocess.run([sys.executable, str(SCRIPTS / name), *map(str, args)], capture_output=True, text=True,
                       cwd=cwd, timeout=300)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_simulate_nominal(tmp_path):
    out = run("simulate_nominal.py", tmp_path / "nominal", 8, cwd=tmp_path)
    assert "TFE" in out and (tmp_path / "nominal" / "result.json").exists() and (tmp_path / "nominal" / "history.csv").exists()


def test_sweep(tmp_path):
    out = run("sweep_design_variable.py", "delta_f", 3, 8, cwd=tmp_path)
    assert len(out.strip().splitlines()) == 4


def test_measured_csv(tmp_path):
    path = tmp_path / "acc.csv"
    e = ex.band_limited_noise(duration=8.0, sample_rate=500.0)
    path.write_text("t,a\n" + "\n".join(f"{t:.4f},{a:.6g}" for t, a in zip(e.t, e.a)))
    out = run("run_measured_csv.py", path, "delta_f=0.5", cwd=tmp_path)
    assert "band-limited integration" in out and "resampled" in out and "TFE" in out
