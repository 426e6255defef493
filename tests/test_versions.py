"""Declared versions that are true, the checks that MuJoCo's bindings still offer what the
simulation kernel relies on (mj_step by symbol through the private `_address` on the fast
path), the public `mujoco.mj_step` path that gives the same record without it, and the pause of
the bindings' stage timer while Steppers step (`mujoco_step.timer_paused`)."""

from __future__ import annotations

import contextlib
import ctypes
import hashlib
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import llvmlite.binding
import mujoco
import numpy as np
import pytest
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name
from packaging.version import Version

from seatrig import mujoco_step
from seatrig.errors import SeatrigError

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
    assert mujoco_req.specifier == SpecifierSet(mujoco_step.MUJOCO_SUPPORTED)
    ceilings = [Version(s.version) for s in mujoco_req.specifier if s.operator == "<"]
    floor = [Version(s.version) for s in mujoco_req.specifier if s.operator == ">="][0]
    assert ceilings and ceilings[0] <= Version(f"{floor.major + 2}"), "an upper bound below the next untested major"
    assert mujoco_req.specifier.contains(Version(mujoco.__version__))


def test_the_installed_bindings_pass_both_probes():
    assert mujoco_step.binding_problem() is None
    assert mujoco_step.fast_path_problem() is None and mujoco_step.FAST_PATH_PROBLEM is None


def test_a_missing_mj_step_symbol_is_found_and_leaves_the_public_path(monkeypatch):
    monkeypatch.setattr(llvmlite.binding, "address_of_symbol", lambda name: None)
    assert mujoco_step.fast_path_problem() == "export no mj_step symbol"
    assert mujoco_step.binding_problem() is None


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


_REAL_MJDATA, _REAL_MJ_STEP = mujoco.MjData, mujoco.mj_step


def test_missing_addresses_are_found_and_leave_the_public_path(monkeypatch):
    monkeypatch.setattr(mujoco_step.mujoco, "MjData", type("NoAddress", (_DataWithout,), {"missing": "_address"}))
    assert "_address" in mujoco_step.fast_path_problem()
    assert mujoco_step.binding_problem() is None


@pytest.mark.parametrize("name", ["qfrc_applied", "qvel", "mocap_pos"])
def test_arrays_that_are_not_views_of_the_struct_are_found(monkeypatch, name):
    """Both paths write forces, velocities and the table position through the numpy arrays:
    an array that is a copy would be silently ignored by mj_step, so neither path can run."""
    copying = type("Copying", (_DataWithout,), {"copied": name})

    def public_step(model, data):  # the public mj_step takes the real struct, as the bindings would
        _REAL_MJ_STEP(model, data._data)

    monkeypatch.setattr(mujoco_step.mujoco, "MjData", copying)
    monkeypatch.setattr(mujoco_step.mujoco, "mj_step", public_step)
    for problem in (mujoco_step.binding_problem(), mujoco_step.fast_path_problem()):
        assert problem is not None and ("step differently" in problem or "mocap" in problem), problem


def test_bindings_neither_path_can_run_on_are_one_import_error_naming_the_version_and_the_range(monkeypatch):
    monkeypatch.setattr(mujoco_step, "binding_problem", lambda: "give qvel as something other than a writable array")
    with pytest.raises(ImportError) as caught:
        mujoco_step.check_bindings()
    message = str(caught.value)
    assert "\n" not in message
    assert f"mujoco {mujoco.__version__}" in message and mujoco_step.MUJOCO_SUPPORTED in message
    assert "give qvel as something other" in message


def _record_digest(record: str) -> str:
    """A 2 s simulation of the paper's seat (`record` "full" or "criteria"): digest of its record."""
    from seatrig.excitation import default_excitation
    from seatrig.parameters import Parameters
    from seatrig.simulation import Stepper

    stepper = Stepper(Parameters(), default_excitation().segment(0.0, 2.0), scene=False, record=record)
    stepper.advance(700)  # in two chunks: the state carried between calls is the same on both paths
    stepper.run()
    return hashlib.sha256(stepper.out.tobytes() + stepper._state.tobytes()).hexdigest()


@pytest.mark.parametrize("record", ["full", "criteria"])
def test_the_public_mj_step_path_gives_the_fast_paths_record_bit_for_bit(monkeypatch, record):
    monkeypatch.delenv(mujoco_step.ENV_VAR, raising=False)
    assert mujoco_step.use_fast_path()
    fast = _record_digest(record)
    monkeypatch.setenv(mujoco_step.ENV_VAR, "public")
    assert not mujoco_step.use_fast_path()
    assert _record_digest(record) == fast


def test_an_unknown_path_choice_is_refused_in_one_line(monkeypatch):
    monkeypatch.setenv(mujoco_step.ENV_VAR, "fastest")
    with pytest.raises(SeatrigError, match="SEATRIG_MJ_STEP='fastest' is not allowed: use one of auto, public"):
        mujoco_step.use_fast_path()


@pytest.mark.subprocess
def test_bindings_without_the_fast_path_import_and_simulate_through_the_public_path(tmp_path):
    code = ("import logging, llvmlite.binding\n"
            "logging.basicConfig(format='%(name)s: %(message)s')\n"
            "llvmlite.binding.address_of_symbol = lambda name: None\n"
            "import seatrig\n"
            "from seatrig import mujoco_step\n"
            "from tests.test_versions import _record_digest\n"
            "assert mujoco_step.FAST_PATH_PROBLEM == 'export no mj_step symbol' and not mujoco_step.use_fast_path()\n"
            "print(_record_digest('full'))\n")
    env = dict(os.environ)
    env.pop(mujoco_step.ENV_VAR, None)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.strip().splitlines()[-1] == _record_digest("full")
    assert (f"seatrig.simulation: MuJoCo's mj_step is called through the public bindings, not the compiled fast path (slower, the same "
            f"numbers): the installed mujoco {mujoco.__version__} bindings export no mj_step symbol") in proc.stderr


# --- the bindings' stage timer, paused while Steppers step ---------------------------------------


@pytest.fixture
def timer():
    """A timer set in C, as the bindings set their own (the bindings report it as no callback),
    that counts its calls: (libmujoco's mjcb_time slot, the calls). The slot is put back as found."""
    slot = mujoco_step._timer_slot()
    assert slot is not None, "libmujoco's mjcb_time not found"
    before = slot.value
    calls = []

    def clock():
        calls.append(None)
        return float(len(calls))

    function = ctypes.CFUNCTYPE(ctypes.c_double)(clock)
    slot.value = ctypes.cast(function, ctypes.c_void_p).value
    assert mujoco.get_mjcb_time() is None
    try:
        yield slot, calls
    finally:
        slot.value = before


def _short_run(calls: list, vertical: bool = False):
    """2 s of the default floor on the horizontal or the vertical rig: (record, MjData.timer's
    total duration of mj_step, how many times the timer was called while the Stepper stepped;
    building a rig times MuJoCo's compiler, which is not stepping)."""
    from seatrig.excitation import default_excitation
    excitation = default_excitation().segment(0.0, 2.0)
    if vertical:
        from seatrig.vertical.parameters import VerticalParameters
        from seatrig.vertical.simulation import VerticalStepper
        stepper = VerticalStepper(VerticalParameters.nominal(), "giacomin", excitation)
    else:
        from seatrig.parameters import Parameters
        from seatrig.simulation import Stepper
        stepper = Stepper(Parameters.nominal(), excitation, scene=False)
    before = len(calls)
    result = stepper.run()
    return result.record, stepper.data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)].duration, len(calls) - before


def test_the_bindings_timer_is_found_where_they_set_one():
    """The bindings set `mjcb_time` themselves since 3.3.1 (when an MjData is made, from 3.17 at
    import), and report it as no callback: what timer_paused takes out."""
    slot = mujoco_step._timer_slot()
    assert slot is not None
    mujoco.MjData(mujoco.MjModel.from_xml_string("<mujoco/>"))
    if Version(mujoco.__version__) > Version("3.3.0"):
        assert slot.value and mujoco.get_mjcb_time() is None, "the bindings set no timer: timer_paused has nothing to do"


def test_steppers_step_with_the_bindings_timer_out_and_put_it_back(timer):
    slot, calls = timer
    own = slot.value
    for vertical in (False, True):
        record, timed, called = _short_run(calls, vertical)
        assert called == 0 and timed == 0.0  # never called while the Stepper stepped
        assert slot.value == own  # back in place after
    with mujoco_step.timer_paused():
        assert not slot.value
        with mujoco_step.timer_paused():  # a second Stepper at once (another thread): the last one puts it back
            assert not slot.value
        assert not slot.value
    assert slot.value == own


@pytest.mark.parametrize("path", ["auto", "public"])
@pytest.mark.parametrize("vertical", [False, True], ids=["horizontal", "vertical"])
def test_the_record_is_the_same_bit_for_bit_with_the_timer_running(monkeypatch, timer, path, vertical):
    """The timer only measures: stepping with it running (as before timer_paused) gives the same
    record to the last bit, on both paths to mj_step."""
    slot, calls = timer
    monkeypatch.setenv(mujoco_step.ENV_VAR, path)
    paused, timed, called = _short_run(calls, vertical)
    assert timed == 0.0 and called == 0
    monkeypatch.setattr(mujoco_step, "timer_paused", contextlib.nullcontext)
    running, timed, called = _short_run(calls, vertical)
    assert timed > 0.0 and called > 0  # it did run: MuJoCo timed the steps
    assert np.array_equal(paused, running)


def test_a_timer_the_user_set_is_left_in_place(timer):
    slot, _ = timer
    calls = []
    mujoco.set_mjcb_time(lambda: float(len(calls.append(None) or calls)))
    try:
        users = slot.value
        _, timed, _ = _short_run([])
        assert len(calls) > 0 and timed > 0.0 and slot.value == users
    finally:
        mujoco.set_mjcb_time(None)
