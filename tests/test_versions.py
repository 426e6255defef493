"""Declared versions that are true, and the check that MuJoCo's bindings still offer what the
simulation kernel calls (mj_step by symbol through the private `_address`)."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import mujoco
import pytest
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name
from packaging.version import Version

from seatrig import simulation

ROOT = Path(__file__).resolve().parents[1]
CONSTRAINTS = ROOT / "constraints" / "lowest.txt"


def _requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    texts = list(project["dependencies"])
    for extra in project.get("optional-dependencies", {}).values():
        texts += extra
    return [Requirement(text) for text in texts]


def _pins() -> dict[str, Version]:
    pins = {}
    for line in CONSTRAINTS.read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            assert version, f"constraints/lowest.txt: {line!r} is not an exact pin NAME==VERSION"
            pins[canonicalize_name(name)] = Version(version)
    return pins


def test_every_requirement_is_pinned_at_its_floor_in_the_lowest_constraints():
    """CI installs constraints/lowest.txt once: each declared floor must be what it installs."""
    pins = _pins()
    for req in _requirements():
        floors = [Version(s.version) for s in req.specifier if s.operator == ">="]
        assert len(floors) == 1, f"{req}: declare one floor (>=) so that the lowest versions can be tested"
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is declared but not pinned in constraints/lowest.txt"
        assert pins[name] == floors[0], f"{req.name}: floor {floors[0]}, but constraints/lowest.txt pins {pins[name]}"
        assert req.specifier.contains(pins[name])


def test_the_mujoco_range_is_bounded_and_is_the_one_checked_at_import():
    (mujoco_req,) = [r for r in _requirements() if canonicalize_name(r.name) == "mujoco"]
    assert mujoco_req.specifier == SpecifierSet(simulation.MUJOCO_SUPPORTED)
    ceilings = [Version(s.version) for s in mujoco_req.specifier if s.operator == "<"]
    floor = [Version(s.version) for s in mujoco_req.specifier if s.operator == ">="][0]
    assert ceilings and ceilings[0] <= Version(f"{floor.major + 2}"), "an upper bound below the next untested major"
    assert mujoco_req.specifier.contains(Version(mujoco.__version__))


def test_the_installed_bindings_pass_the_probe():
    assert simulation._binding_problem() is None


def test_a_missing_mj_step_symbol_is_found(monkeypatch):
    monkeypatch.setattr(simulation.llvmlite.binding, "address_of_symbol", lambda name: None)
    assert simulation._binding_problem() == "export no mj_step symbol"


class _DataWithout:
    """An MjData as a future binding might give it: `_address` gone, or an array a copy."""

    missing: str | None = None
    copied: str | None = None

    def __init__(self, model):
        object.__setattr__(self, "_data", _REAL_MJDATA(model))

    def __getattr__(self, name):
        if name == self.missing:
            raise AttributeError(name)
        value = getattr(self._data, name)
        return value.copy() if name == self.copied else value


_REAL_MJDATA = mujoco.MjData


def test_missing_addresses_are_found(monkeypatch):
    monkeypatch.setattr(simulation.mujoco, "MjData", type("NoAddress", (_DataWithout,), {"missing": "_address"}))
    assert "_address" in simulation._binding_problem()


@pytest.mark.parametrize("name", ["qfrc_applied", "qvel", "mocap_pos"])
def test_arrays_that_are_not_views_of_the_struct_are_found(monkeypatch, name):
    """The kernel writes forces, velocities and the table position through the numpy arrays and
    calls mj_step on the struct's address: an array that is a copy would be silently ignored."""
    monkeypatch.setattr(simulation.mujoco, "MjData", type("Copying", (_DataWithout,), {"copied": name}))
    problem = simulation._binding_problem()
    assert problem is not None and ("step differently" in problem or "mocap" in problem), problem


def test_a_failed_probe_is_one_import_error_naming_the_version_and_the_range(monkeypatch):
    monkeypatch.setattr(simulation, "_binding_problem", lambda: "offer no MjModel._address")
    with pytest.raises(ImportError) as caught:
        simulation._check_bindings()
    message = str(caught.value)
    assert "\n" not in message
    assert f"mujoco {mujoco.__version__}" in message and simulation.MUJOCO_SUPPORTED in message
    assert "offer no MjModel._address" in message


@pytest.mark.subprocess
def test_importing_seatrig_on_unsuitable_bindings_fails_at_import_in_one_line(tmp_path):
    code = ("import llvmlite.binding\n"
            "llvmlite.binding.address_of_symbol = lambda name: None\n"
            "import seatrig\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 1
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: seatrig needs mujoco ") and simulation.MUJOCO_SUPPORTED in last
    assert f"installed mujoco {mujoco.__version__} bindings export no mj_step symbol" in last
