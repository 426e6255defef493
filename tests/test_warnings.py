"""Library warnings are kept from the user: a diverging run says so in one line; numpy's,
scipy's and MuJoCo's own warnings appear (as log lines on stderr) only with --verbose."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import warnings
from pathlib import Path

import mujoco
import pytest

from seatrig import Parameters, SimulationDiverged
from seatrig.cli import LIBRARY_LOGGERS, main
from seatrig.excitation import sine
from seatrig.simulation import Stepper

ROOT = Path(__file__).resolve().parents[1]

# `seatrig simulate` on a floor sine of absurd amplitude (the CSV reader may refuse such a
# file, so the generated signal replaces the command's excitation), after a numpy overflow:
# MuJoCo warns from C ("Nan, Inf or huge value ...") and numpy through Python's warnings.
_DIVERGING_SIMULATE = """
import sys
import numpy as np
import seatrig.commands.simulate as command
from seatrig.excitation import sine

def huge_sine(args):
    np.square(np.array([1e300]))  # numpy: RuntimeWarning, overflow encountered in square
    return sine(2.0, 1e300, 2.0)

command.excitation_from = huge_sine
from seatrig.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _simulate_diverging(tmp_path, *options):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run([sys.executable, "-c", _DIVERGING_SIMULATE, *options, "simulate"], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.subprocess
def test_a_diverging_run_prints_one_line_and_library_warnings_only_with_verbose(tmp_path):
    quiet = _simulate_diverging(tmp_path)
    assert quiet.returncode == 3, quiet.stderr
    assert quiet.stderr.count("\n") == 1 and quiet.stderr.startswith("seatrig: simulation diverged"), quiet.stderr
    assert quiet.stdout == ""  # MuJoCo's default handler prints its warning on stdout
    assert list(tmp_path.iterdir()) == []  # ... and appends it to MUJOCO_LOG.TXT in the working folder

    verbose = _simulate_diverging(tmp_path, "--verbose")
    assert verbose.returncode == 3, verbose.stderr
    lines = verbose.stderr.splitlines()
    assert lines[-1] == quiet.stderr.strip()
    assert any("RuntimeWarning" in line and "overflow encountered in square" in line for line in lines[:-1])
    assert any("MuJoCo: Nan, Inf or huge value" in line for line in lines[:-1])
    assert all(line.startswith("seatrig: ") for line in lines)
    assert verbose.stdout == "" and list(tmp_path.iterdir()) == []


def test_mujoco_warnings_of_a_run_are_logged_not_printed(tmp_path, monkeypatch, caplog, capfd):
    monkeypatch.chdir(tmp_path)
    stepper = Stepper(Parameters.nominal(), sine(2.0, 1e300, 2.0), scene=False)
    with caplog.at_level(logging.WARNING, logger="seatrig.simulation"), pytest.raises(SimulationDiverged):
        stepper.advance(100)
    assert any(r.name == "seatrig.simulation" and "Nan, Inf or huge value" in r.getMessage() for r in caplog.records)
    out, err = capfd.readouterr()  # the C level: file descriptors 1 and 2
    assert "Nan, Inf" not in out + err
    assert list(tmp_path.iterdir()) == [] and mujoco.get_mju_user_warning() is None


def test_a_users_own_mujoco_warning_handler_is_left_in_place(caplog):
    received = []
    mujoco.set_mju_user_warning(received.append)
    try:
        stepper = Stepper(Parameters.nominal(), sine(2.0, 1e300, 2.0), scene=False)
        with caplog.at_level(logging.WARNING, logger="seatrig"), pytest.raises(SimulationDiverged):
            stepper.advance(100)
        assert mujoco.get_mju_user_warning() is not None
    finally:
        mujoco.set_mju_user_warning(None)
    assert any("Nan, Inf or huge value" in message for message in received)
    assert not any("Nan, Inf" in r.getMessage() for r in caplog.records)


def test_main_puts_warnings_and_logging_back_as_they_were(capsys):
    before_show = warnings.showwarning
    before = {name: (list(logging.getLogger(name).handlers), logging.getLogger(name).propagate)
              for name in LIBRARY_LOGGERS}
    assert main(["--verbose", "parameters"]) == 0
    assert warnings.showwarning is before_show
    assert {name: (list(logging.getLogger(name).handlers), logging.getLogger(name).propagate)
            for name in LIBRARY_LOGGERS} == before
    with pytest.warns(RuntimeWarning):  # still an ordinary Python warning outside the CLI
        warnings.warn("outside", RuntimeWarning)
