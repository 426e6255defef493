"""How the simulation kernel calls MuJoCo's `mj_step`: the one place that knows.

Two paths, the same numbers:

- fast: the compiled kernel (`seatrig.simulation._run`) calls libmujoco's C `mj_step` by
  symbol, with the integer addresses `MjModel._address` and `MjData._address` (private
  attributes of the bindings), so no Python runs per step;
- public: a Python loop calls the bindings' public `mujoco.mj_step(model, data)` between
  the compiled halves of each step (slower: one Python round trip per step, measured at
  1.3 to 1.5 times the fast path's time for 60 s of the default excitation).

The fast path is used where the import-time probe (`fast_path_problem`) finds that the
installed bindings offer what it relies on; otherwise seatrig logs why and takes the public
path. Setting the environment variable `SEATRIG_MJ_STEP=public` forces the public path
(`SEATRIG_MJ_STEP=auto`, or unset, is the default). Both paths need the bindings' numpy
arrays (qpos, qvel, qfrc_applied, mocap_pos, dof_damping) to be writable views of MuJoCo's
structs, which the compiled halves write and read: bindings without them cannot run seatrig
at all, and `import seatrig` refuses them in one line (`check_bindings`).

MuJoCo's step times its own stages (`MjData.timer`) whenever its global timer callback
`mjcb_time` is set, and the bindings set it themselves since 3.3.1 ("Install timers by default
in Python bindings"; when an MjData is made where none is set, and from 3.17 at import): a
clock read at every start and end of a stage, 28 a step, for seatrig's small rig about 40 %
of the step's time with MuJoCo 4.1 (docs/performance.md). The Steppers step inside
`timer_paused()`, which takes the bindings' own timer out while they run and puts it back
after (a timer the user set with `mujoco.set_mjcb_time` is left in place); the timer only
measures, so the numbers are the same bit for bit.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import logging
import os
import threading

import mujoco
import numpy as np

from .errors import SeatrigError, one_line

_log = logging.getLogger("seatrig.simulation")

#: The MuJoCo versions this kernel was tested with (pyproject.toml declares the same range);
#: whatever the version, the probes check at import what the kernel relies on.
MUJOCO_SUPPORTED = ">=3.3, <5"
#: The environment variable that picks the path: "public" forces `mujoco.mj_step`.
ENV_VAR = "SEATRIG_MJ_STEP"
PATHS = ("auto", "public")

# A one-dof slide with a mocap body, as the rig has: what the import-time probes step.
_PROBE_XML = """<mujoco>
  <option timestep="0.001" gravity="0 0 0" integrator="Euler"/>
  <worldbody>
    <body name="table" mocap="true"/>
    <body name="mass"><joint type="slide" axis="1 0 0"/><geom type="sphere" size="0.1" mass="2"/></body>
  </worldbody>
</mujoco>"""


def _probe(step) -> str | None:
    """Step the probe model once with `step(model, data)` after writing force, velocity,
    damping and the table position through the numpy arrays; what differs from the
    hand-computed answer, or None."""
    model = mujoco.MjModel.from_xml_string(_PROBE_XML)
    data = mujoco.MjData(model)
    views = {"qpos": data.qpos, "qvel": data.qvel, "qfrc_applied": data.qfrc_applied,
             "mocap_pos": data.mocap_pos, "dof_damping": model.dof_damping}
    for name, view in views.items():
        if not (isinstance(view, np.ndarray) and view.dtype == np.float64 and view.flags.c_contiguous
                and view.flags.writeable):
            return f"give {name} as something other than a writable contiguous float64 array"
    mass, h, v0, force, damping, table_x = 2.0, 1e-3, 0.5, 4.0, 10.0, 0.3
    data.qvel[0], data.qfrc_applied[0], model.dof_damping[0], data.mocap_pos[0, 0] = v0, force, damping, table_x
    step(model, data)
    # Euler with implicit damping: (m + h D) a = F - D v0, v1 = v0 + h a, x1 = h v1
    v1 = v0 + h * (force - damping * v0) / (mass + h * damping)
    if not (np.isclose(data.qvel[0], v1, rtol=1e-9, atol=0) and np.isclose(data.qpos[0], h * v1, rtol=1e-9, atol=0)):
        return ("step differently from what the kernel assumes (forces, damping or state written through "
                "the numpy arrays do not reach mj_step, or Euler's implicit damping changed)")
    if data.xpos[1, 0] != table_x:
        return "do not move a mocap body to the mocap_pos written through the numpy array"
    return None


def binding_problem() -> str | None:
    """What both paths need from the bindings and they do not offer (one step of the probe
    model through the public `mujoco.mj_step`), or None."""
    try:
        return _probe(mujoco.mj_step)
    except Exception as exc:  # noqa: BLE001 - whatever breaks, the kernel cannot run on these bindings
        return f"fail the kernel's probe ({one_line(exc)})"


def _library_path() -> str:
    """The MuJoCo shared library the bindings load (beside them in the package)."""
    folder = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(glob.glob(os.path.join(folder, pattern)))
        if found:
            return found[0]
    raise OSError(f"no MuJoCo shared library in {folder}")


def _load_library() -> None:
    """Make libmujoco's symbols visible to numba-compiled code (mj_step by name)."""
    import llvmlite.binding
    llvmlite.binding.load_library_permanently(_library_path())


def fast_path_problem() -> str | None:
    """What the fast path needs and the bindings do not offer, or None.

    It calls `mj_step` by symbol with `MjModel._address` and `MjData._address` and works on
    the bindings' numpy arrays in between: the probe model stepped through the same symbol
    must give the hand-computed answer (`_probe`).
    """
    try:
        import llvmlite.binding
        _load_library()
        address = llvmlite.binding.address_of_symbol("mj_step")
        if not address:
            return "export no mj_step symbol"
        step = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p)(address)

        def by_symbol(model, data):
            pointers = (getattr(model, "_address", None), getattr(data, "_address", None))
            if not all(isinstance(p, int) and p for p in pointers):
                raise _NoAddress
            step(*pointers)

        return _probe(by_symbol)
    except _NoAddress:
        return "offer no integer MjModel._address / MjData._address"
    except Exception as exc:  # noqa: BLE001 - whatever breaks, the public path remains
        return f"fail the fast path's probe ({one_line(exc)})"


class _NoAddress(Exception):
    pass


def check_bindings() -> None:
    """Refuse, in one line, MuJoCo bindings neither path can run on."""
    problem = binding_problem()
    if problem:
        raise ImportError(f"seatrig needs mujoco {MUJOCO_SUPPORTED} (tested); the installed mujoco "
                          f"{getattr(mujoco, '__version__', '?')} bindings {problem}")


def _choose() -> str | None:
    check_bindings()
    problem = fast_path_problem()
    if problem:
        _log.warning("MuJoCo's mj_step is called through the public bindings, not the compiled fast path "
                     "(slower, the same numbers): the installed mujoco %s bindings %s",
                     getattr(mujoco, "__version__", "?"), problem)
    return problem


#: Why the fast path cannot be used here (None: it can), found once at import.
FAST_PATH_PROBLEM = _choose()


def use_fast_path() -> bool:
    """Whether the kernel calls mj_step by symbol: the probe passed and `SEATRIG_MJ_STEP` is
    not "public". Read at every call, so the variable may be set at any time."""
    chosen = os.environ.get(ENV_VAR, "").strip().lower() or "auto"
    if chosen not in PATHS:
        raise SeatrigError(f"{ENV_VAR}={os.environ[ENV_VAR]!r} is not allowed: use one of {', '.join(PATHS)}")
    return chosen == "auto" and FAST_PATH_PROBLEM is None


def _timer_slot() -> ctypes.c_void_p | None:
    """libmujoco's global `mjcb_time` (the timer callback's pointer) as a ctypes view, or None
    where it cannot be found (then nothing is paused)."""
    try:
        return ctypes.c_void_p.in_dll(ctypes.CDLL(_library_path()), "mjcb_time")
    except (OSError, ValueError, AttributeError):
        return None


class _TimerPause:
    """Takes the bindings' own `mjcb_time` out while Steppers step (`paused`), puts it back
    when the last of them, in any thread, is done.

    The bindings' timer is the one set while `mujoco.get_mjcb_time()` is None (the bindings
    report only a callback the user set); a user's timer is left in place. MuJoCo reads the
    pointer at each stage, so a Stepper that starts while another runs simply steps untimed
    too; a thread that sets a timer meanwhile keeps it (it is only restored where still out).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._users = 0
        self._taken = None  # the pointer taken out, restored by the last user
        self._slot = None
        self._found = False

    def _get_slot(self) -> ctypes.c_void_p | None:
        if not self._found:
            self._slot, self._found = _timer_slot(), True
        return self._slot

    @contextlib.contextmanager
    def paused(self):
        with self._lock:
            slot = self._get_slot()
            self._users += 1
            # (looked at on every entry: the bindings may have set their timer anew meanwhile)
            if slot is not None and slot.value and mujoco.get_mjcb_time() is None:
                self._taken = slot.value
                slot.value = None
        try:
            yield
        finally:
            with self._lock:
                self._users -= 1
                if self._users == 0 and self._taken is not None:
                    if not slot.value:
                        slot.value = self._taken
                    self._taken = None


_TIMER = _TimerPause()


def timer_paused():
    """A context in which MuJoCo's step runs without the bindings' stage timer (`_TimerPause`):
    what the Steppers step in. Thread-safe; the same numbers, and `MjData.timer`'s durations
    stay zero."""
    return _TIMER.paused()
