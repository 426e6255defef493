"""`seatrig simulate` end to end, in a subprocess as a user runs it."""

import json
import subprocess
import sys

import numpy as np
import pytest

from seatrig import excitation as ex


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "seatrig.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def short_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "floor.csv"
    ex.band_limited_noise(duration=6.0).to_csv(path)
    return path


@pytest.mark.subprocess
def test_help_is_complete():
    out = run("--help").stdout
    for command in ("simulate", "parameters", "optimize", "pareto", "lab", "report", "render"):
        assert command in out
    assert "--excitation" in run("simulate", "--help").stdout


@pytest.mark.subprocess
def test_default_run_prints_the_summary_and_writes_json(tmp_path):
    r = run("simulate", "--json", str(tmp_path / "out.json"))
    assert r.returncode == 0, r.stderr
    assert "TFE" in r.stdout and "travel" in r.stdout and "mm" in r.stdout
    data = json.loads((tmp_path / "out.json").read_text())
    assert 0.5 < data["tfe"] < 1.5 and 0.001 < data["travel"] < 0.05
    assert data["parameters"]["d_s"] == 1.8e-3 and set(data["parameters"]) >= {"m2", "F_fs", "delta_f"}
    assert data["excitation"]["kind"] == "band_limited_noise"


@pytest.mark.subprocess
def test_csv_run_with_settings_matches_the_api(tmp_path, short_csv):
    from seatrig import Parameters, simulate
    r = run("simulate", "--excitation", str(short_csv), "--set", "d_s=1.6e-3", "--set", "delta_f=0.5",
            "--json", str(tmp_path / "r.json"), "--csv", str(tmp_path / "h.csv"))
    assert r.returncode == 0, r.stderr
    data = json.loads((tmp_path / "r.json").read_text())
    expected = simulate(Parameters.nominal().with_design(d_s=1.6e-3, delta_f=0.5), ex.load_csv(short_csv))
    assert data["tfe"] == pytest.approx(expected.tfe, rel=1e-12) and data["parameters"]["delta_f"] == 0.5
    history = np.genfromtxt(tmp_path / "h.csv", delimiter=",", names=True)
    assert history["u"].size == 6001 and np.ptp(history["u"]) == pytest.approx(data["travel"], rel=1e-6)


@pytest.mark.subprocess
@pytest.mark.parametrize("content, args, message", [
    (None, ["--excitation", "missing.csv"], "does not exist"),
    ("time,x\n0,0\n", [], "no 't' column"),
    ("t,x\n0,0\n0.001,nan\n", [], "NaN"),
    ("t,x\n0,0\n0.001,0\n0.003,0\n0.004,0\n", [], "not uniform"),
    ("t,x\n0,0\n0.001,0\n0.002,0\n", [], "at least 2 s"),
    ("t,x\n0,0\n0.002,0\n0.001,0\n", [], "not increasing"),
    ("t,x\n0,0\n0.001,zz\n", [], "not a number"),
    (None, ["--set", "wobble=3"], "unknown parameter 'wobble'"),
    (None, ["--set", "delta_f=2"], "delta_f = 2.0"),
    (None, ["--set", "d_o=-1e-3"], "d_o = -0.001"),
    (None, ["--timestep", "0"], "--timestep"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, content, args, message):
    if content is not None:
        (tmp_path / "bad.csv").write_text(content)
        args = ["--excitation", "bad.csv", *args]
    r = run("simulate", *args, "--json", "out.json", cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert not (tmp_path / "out.json").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.json")]


@pytest.mark.subprocess
def test_diverged_simulation_is_reported_not_a_number(tmp_path):
    r = run("simulate", "--set", "k_b1=0", "--set", "k_b3=0", "--set", "d_s=0.3e-3", "--set", "F_fs=0",
            "--set", "a_f=0", "--set", "b_f=1e-6", "--excitation", str(_loud_csv(tmp_path)), "--json", "o.json", cwd=tmp_path)
    assert r.returncode == 3 and "diverged" in r.stderr and "TFE" not in r.stdout
    assert not (tmp_path / "o.json").exists()


def _loud_csv(tmp_path):
    path = tmp_path / "loud.csv"
    ex.band_limited_noise(duration=10.0, rms_acceleration=30.0).to_csv(path)
    return path


@pytest.mark.subprocess
def test_parameters_lists_names_units_and_sources():
    out = run("parameters").stdout
    assert "d_s" in out and "N/m" in out and "Table 2" in out and "(design variable)" in out


@pytest.mark.subprocess
def test_simulate_load_cases(tmp_path):
    (tmp_path / "c.toml").write_text('[[case]]\nname = "light"\noperator = "light"\n[case.excitation]\n'
                                     'kind = "band_limited_noise"\nduration = 5.0\n'
                                     '[[case]]\nname = "heavy"\noperator = "heavy"\n[case.excitation]\n'
                                     'kind = "band_limited_noise"\nduration = 5.0\n')
    r = run("simulate", "--cases", "c.toml", "--set", "delta_f=0.5", "--json", "c.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    import json
    data = json.loads((tmp_path / "c.json").read_text())
    assert [c["case"] for c in data["cases"]] == ["light", "heavy"]
    assert data["cases"][0]["parameters"]["delta_f"] == 0.5 and data["cases"][0]["parameters"]["m2"] < 53.4
    assert data["worst_tfe"] == max(c["tfe"] for c in data["cases"])
    bad = run("simulate", "--cases", "missing.toml", cwd=tmp_path)
    assert bad.returncode == 2 and "does not exist" in bad.stderr


@pytest.mark.subprocess
def test_parameters_marks_each_design_variable_once():
    r = run("parameters")
    assert r.returncode == 0, r.stderr
    lines = {line.split()[0]: line for line in r.stdout.splitlines() if line.strip()}
    for name in ("d_s", "d_o", "l_o", "delta_f"):
        assert lines[name].count("(design variable)") == 1, lines[name]
    assert "(design variable)" not in lines["m1"]


@pytest.mark.subprocess
def test_a_finished_command_ignores_a_late_ctrl_c_only_when_it_is_the_process_s_own(tmp_path):
    """After the command line's own command (argv from sys.argv) has finished, SIGINT is
    ignored for the interpreter's shutdown (where a Ctrl-C would kill it with -2 instead of
    its status); main(argv) called by a script or test leaves the caller's handler alone."""
    import subprocess
    import sys
    code = ("import signal, sys\n"
            "from seatrig.cli import main\n"
            "before = signal.getsignal(signal.SIGINT)\n"
            "assert main(['parameters']) == 0 and signal.getsignal(signal.SIGINT) is before\n"
            "sys.argv = ['seatrig', 'parameters']\n"
            "status = main()\n"
            "print('ignored' if signal.getsignal(signal.SIGINT) == signal.SIG_IGN else 'armed', status)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "ignored 0"
