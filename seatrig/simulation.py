"""The simulation loop: MuJoCo steps the rig, the suspension force laws act on the seat frame.

Per step, one compiled (numba) kernel reads the state, evaluates the spring, buffer, damper
and Karnopp/Bouc-Wen friction laws of `seatrig.forces` at the start of the step, writes the
total suspension force into MuJoCo's `qfrc_applied` of the seat slide, moves the table
(mocap) to the prescribed floor displacement, calls MuJoCo's own `mj_step` (through its C
entry point, so no Python runs per step; or through the public bindings where that fast
path is not available, `seatrig.mujoco_step`), records into preallocated arrays, and
advances the Bouc-Wen state exactly over the step's change of deflection. The criteria are computed
afterwards, vectorised (`seatrig.criteria`).

What a fixed 1 ms Euler step needs to stay accurate (chosen by measurement against an
independent RK4 integration, README "Accuracy"):
- the Bouc-Wen state is advanced exactly (eq. 12 is rate independent);
- Karnopp stick in discrete time (`_discrete_friction`): sticking holds w exactly, and a
  slip step that would jump across the stick window ends at its edge;
- the throttle damper is implicit (trapezoidal) through MuJoCo's implicit joint damping of
  the seat slide, D = DAMPER_THETA dF_c/dw, set on the Stepper's own model copy each step;
- the body's dampers are moved to mid-step velocities with the previous step's
  accelerations (MuJoCo's Euler has the tendon c12 explicit and the joint c2, c23 implicit);
- the recorded accelerations are those each step applied, (v_new - v) / h.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import logging
import threading
from functools import cached_property

import mujoco
import numpy as np
from numba import types

from . import criteria, forces, iso2631, mujoco_step
from .compiled import jit
from .errors import SeatrigError, SimulationDiverged
from .excitation import Excitation
from .parameters import Parameters
from .rig import Rig, build_rig

_log = logging.getLogger(__name__)

#: Deflection beyond which a run is declared diverged (m): far past the buffers' reach.
DEFLECTION_LIMIT_M = 0.2
DEFAULT_TIMESTEP_S = 1e-3
#: Implicitness of the damper over a step: 1/2 is the trapezoidal rule (second order).
DAMPER_THETA = 0.5


class _WarningRouter:
    """MuJoCo's warning handler (mju_warning) while Steppers run: each message goes to the
    list of the thread whose Stepper raised it, and on to seatrig's log.

    MuJoCo's default prints warnings on stdout and appends them to MUJOCO_LOG.TXT in the
    working folder; a seatrig run reports a diverged state itself (SimulationDiverged), so
    they go to the logger `seatrig.simulation` (shown by `seatrig --verbose`). MuJoCo's
    handler is one per process, while Steppers may advance in several threads at once (a
    thread-pool engine): the handler is installed by the first thread to enter and removed
    by the last to leave (under a lock), and routes a message by the thread it is called in
    (MuJoCo calls it from C inside `mj_step`, in the thread running the kernel). It only
    collects (raising from C would be lost); each thread logs its own messages when its
    steps end. A handler the user installed before is left in place and gets every message.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._users = 0
        self._installed = False
        self._sinks: dict[int, list[str]] = {}

    def _receive(self, message: str) -> None:
        sink = self._sinks.get(threading.get_ident())
        if sink is not None:
            sink.append(message)
        else:  # mj_step called by other code of this process meanwhile
            _log.warning("MuJoCo: %s", message)

    @contextlib.contextmanager
    def collecting(self):
        me = threading.get_ident()
        messages: list[str] = []
        with self._lock:
            if self._users == 0:
                self._installed = mujoco.get_mju_user_warning() is None
                if self._installed:
                    mujoco.set_mju_user_warning(self._receive)
            self._users += 1
            outer = self._sinks.get(me)
            self._sinks[me] = messages
        try:
            yield
        finally:
            with self._lock:
                if outer is None:
                    del self._sinks[me]
                else:
                    self._sinks[me] = outer
                self._users -= 1
                if self._users == 0 and self._installed:
                    mujoco.set_mju_user_warning(None)
                    self._installed = False
            for message in messages:
                _log.warning("MuJoCo: %s", message)


_WARNINGS = _WarningRouter()


def _mujoco_warnings_logged():
    """MuJoCo's warnings raised meanwhile in this thread sent to seatrig's log, not the terminal
    (`_WarningRouter`; safe with Steppers in several threads)."""
    return _WARNINGS.collecting()


@contextlib.contextmanager
def _stepping():
    """What the kernels step in: MuJoCo's warnings go to seatrig's log (`_mujoco_warnings_logged`)
    and the bindings' stage timer is paused (`mujoco_step.timer_paused`: about 40 % of the step's
    time with MuJoCo 4.1, the same numbers)."""
    with _mujoco_warnings_logged(), mujoco_step.timer_paused():
        yield


class Abandoned(Exception):
    """A run given up inside `abandon_when` because its check said so: there is no result."""


#: Steps between two looks at `abandon_when`'s check: some 5 ms of a 1 kHz record's stepping.
ABANDON_CHECK_STEPS = 2000
_ABANDON = threading.local()


@contextlib.contextmanager
def abandon_when(check):
    """Within it, the Steppers' `run` on this thread steps in chunks of ABANDON_CHECK_STEPS and
    raises `Abandoned` as soon as `check()` is true: the explore page gives up a design that a
    newer slider value has replaced, instead of finishing its simulation first. A run that is
    not abandoned gives the same record bit for bit (the state carries between chunks)."""
    before = getattr(_ABANDON, "check", None)
    _ABANDON.check = check
    try:
        yield
    finally:
        _ABANDON.check = before


def _advance_to_end(stepper) -> None:
    """`stepper.advance` over the rest of its excitation, in chunks under `abandon_when`."""
    check = getattr(_ABANDON, "check", None)
    if check is None:
        stepper.advance(stepper.excitation.n - stepper.position)
        return
    while stepper.position < stepper.excitation.n:
        if check():
            raise Abandoned(f"abandoned at t = {stepper.position * stepper.timestep:.3f} s")
        stepper.advance(ABANDON_CHECK_STEPS)


# mj_step(const mjModel*, mjData*) by symbol, pointers passed as integers (same calling
# convention): the fast path's one call (`seatrig.mujoco_step`)
_mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))

# Layout of the kernel's parameter vector.
(P_RATE, P_KB1, P_KB3, P_QC, P_QT, P_DO, P_LO, P_AA, P_AB, P_ALPHA, P_NU, P_RHO, P_ZT, P_ZX,
 P_DELTA, P_FFS, P_VS, P_KF, P_BETA, P_GAMMA, P_M1, P_K12, P_C12, P_K2, P_C2, P_HANDS_FLOOR,
 P_BREAK_VEL, P_SCALE_STATIC, P_ULIM, P_H, P_THETA, P_C23, P_SIZE) = range(33)

# the damper's parameters fill consecutive slots, read by forces.damper_arguments_at(p, P_DO)
assert P_ZX == P_DO + len(forces.DAMPER_PARAMETERS) - 1

#: Recorded channels, in the order of the kernel's output rows.
CHANNELS = ("q1", "q2", "q3", "v1", "v2", "v3", "a1", "a2", "a3", "u", "w",
            "F_k", "F_b", "F_c", "F_f", "F_fk", "F_fa")
(C_Q1, C_Q2, C_Q3, C_V1, C_V2, C_V3, C_A1, C_A2, C_A3, C_U, C_W,
 C_FK, C_FB, C_FC, C_FF, C_FFK, C_FFA) = range(len(CHANNELS))
#: What each channel of a SimulationResult is (its attribute's docstring).
CHANNEL_DOCS = {
    "q1": "seat frame position q1 (m, absolute)", "q2": "body mass m2 position q2 (m, absolute)",
    "q3": "body mass m3 position q3 (m, absolute)", "v1": "seat frame velocity (m/s)",
    "v2": "mass m2 velocity (m/s)", "v3": "mass m3 velocity (m/s)",
    "a1": "seat frame acceleration (m/s^2): the seat's vibration", "a2": "mass m2 acceleration (m/s^2)",
    "a3": "mass m3 acceleration (m/s^2)", "u": "suspension deflection u = q1 - floor x (m)",
    "w": "suspension relative velocity w = du/dt (m/s)", "F_k": "spring force (N, positive resisting +u)",
    "F_b": "end-stop buffer force (N, positive resisting +u)", "F_c": "damper force (N, positive resisting +w)",
    "F_f": "friction force (N, positive resisting +w)", "F_fk": "Bouc-Wen friction state (N)",
    "F_fa": "active force (N)"}
#: What a criteria-only run (`Stepper(..., record="criteria")`) records per sample: the seat
#: frame's acceleration for TFE and the VDV ratio; the travel comes from the running min/max of u.
CRITERIA_CHANNELS = ("a1",)
#: What a Stepper records: every channel, or only what the optimiser's criteria need.
RECORDS = ("full", "criteria")


def kernel_parameters(p: Parameters, timestep: float) -> np.ndarray:
    """The parameters (and the step, s) as the flat float vector the compiled kernel reads."""
    vec = np.zeros(P_SIZE)
    vec[[P_RATE, P_KB1, P_KB3, P_QC, P_QT, P_DELTA, P_FFS, P_VS, P_KF, P_BETA, P_GAMMA, P_M1, P_K12, P_C12, P_K2,
         P_C2]] = [p.spring_rate, p.k_b1, p.k_b3, p.q_C, p.q_T, p.delta_f, p.F_fs, p.v_s, p.friction_stiffness,
                   p.beta_f, p.gamma_f, p.m1, p.k12, p.c12, p.k2, p.c2]
    vec[P_DO:P_DO + len(forces.DAMPER_PARAMETERS)] = p.damper_arguments()
    vec[P_HANDS_FLOOR] = 1.0 if p.hands_reference == "floor" else 0.0
    vec[P_BREAK_VEL] = 1.0 if p.breakaway_sign == "velocity" else 0.0
    vec[P_SCALE_STATIC] = 1.0 if p.delta_f_scales_static else 0.0
    vec[P_ULIM] = DEFLECTION_LIMIT_M
    vec[P_C23] = p.c23
    vec[P_H] = timestep
    vec[P_THETA] = DAMPER_THETA
    return vec


@jit
def suspension_forces(u, w, F_fk, body_force, floor_acc, p):
    """(F_k, F_b, F_c, F_f, F_fa) at one instant: the laws of `forces` with parameters `p`."""
    F_k = forces.spring_force(u, p[P_RATE])
    F_b = forces.buffer_force(u, p[P_KB1], p[P_KB3], p[P_QC], p[P_QT])
    F_c = forces.damper_force(w, *forces.damper_arguments_at(p, P_DO))
    F_fa = forces.active_force(F_k, F_b, F_c, body_force, p[P_M1], floor_acc)
    F_f = forces.friction_force(w, F_fa, F_fk, p[P_DELTA], p[P_FFS], p[P_VS],
                                p[P_BREAK_VEL] > 0.5, p[P_SCALE_STATIC] > 0.5)
    return F_k, F_b, F_c, F_f, F_fa


@jit
def _discrete_friction(w, F_law, F_fa, floor_acc, floor_dv, m_eff, p):
    """The friction force to apply over one step, given the law's value F_law at its start.

    Two places where a fixed step would miss what the continuous Karnopp model does:
    - sticking (|w| <= v_s, |F_fa| below the threshold) means zero relative acceleration,
      so w must not change over the step; F_fa holds it only to O(h) (the floor's
      acceleration varies within the step), so the force that keeps w exactly is applied;
    - slipping into the window: in continuous time w enters at the window's edge and sticks
      there; a step of h can jump right across the window, so the friction impulse that
      ends the step at the edge is applied instead (what the continuous model delivers).
    With (m1 + h D)(q1'' - qs'') = F_fa - F_f over the step and the floor's velocity change
    floor_dv, the force that ends the step at relative velocity w_end is
    F_fa - m_eff (w_end - w - h qs'' + floor_dv) / h.
    """
    threshold = p[P_DELTA] * p[P_FFS] if p[P_SCALE_STATIC] > 0.5 else p[P_FFS]
    if abs(F_fa) > threshold:
        return F_law  # breakaway or slip: the law's force as it is
    h = p[P_H]
    if abs(w) <= p[P_VS]:
        w_end = w  # stick
    else:
        edge = p[P_VS] if w > 0.0 else -p[P_VS]
        w_next = w + h * (F_fa - F_law) / m_eff + h * floor_acc - floor_dv
        if (w_next - edge) * edge >= 0.0:
            return F_law  # stays outside the window
        w_end = edge
    F = F_fa - m_eff * (w_end - w - h * floor_acc + floor_dv) / h
    return min(max(F, -threshold), threshold)  # friction never exceeds its static threshold


@jit
def _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk, a1_prev, a2_prev, ar3_prev):
    """Sample i up to MuJoCo's step: read the state, evaluate the laws, write the forces, the
    seat slide's damping and the table position into MuJoCo's arrays.

    Returns (status, q1, q2, q3, v1, v2, v3, u, w, F_k, F_b, F_c, F_f, F_fa): status 0 to
    step on, 1 for a non-finite state, 2 for a deflection beyond the limit (nothing written).
    """
    sq, sd, bq, bd, hq, hd, mocap = idx[0], idx[1], idx[2], idx[3], idx[4], idx[5], idx[6]
    n = xs.shape[0]
    q1, q2, q3 = qpos[sq], qpos[bq], qpos[bq] + qpos[hq]
    v1, v2, v3 = qvel[sd], qvel[bd], qvel[bd] + qvel[hd]
    u = q1 - xs[i]
    w = v1 - vs[i]
    status = 0.0
    if not (np.isfinite(u) and np.isfinite(w) and np.isfinite(v2) and np.isfinite(v3)):
        status = 1.0
    elif abs(u) > p[P_ULIM]:
        status = 2.0
    if status != 0.0:
        return status, q1, q2, q3, v1, v2, v3, u, w, 0.0, 0.0, 0.0, 0.0, 0.0
    # the body's push on the seat frame, its damping at mid-step (see below)
    half_h = 0.5 * p[P_H]
    tendon_fix = -p[P_C12] * half_h * (a2_prev - a1_prev)
    body = p[P_K12] * (q2 - q1) + p[P_C12] * (v2 - v1) - tendon_fix
    F_k, F_b, F_c, F_f, F_fa = suspension_forces(u, w, F_fk, body, acc_s[i], p)
    # The damper is stiff (c/m1 up to ~400 1/s): MuJoCo integrates it implicitly through
    # the seat slide's joint damping D = theta dF_c/dw (the trapezoidal rule for theta =
    # 1/2); qfrc_applied cancels MuJoCo's explicit -D v1 and references D to the floor.
    D = p[P_THETA] * forces.damper_tangent(w, *forces.damper_arguments_at(p, P_DO))
    damping[sd] = D
    m_eff = p[P_M1] + p[P_H] * D
    F_f = _discrete_friction(w, F_f, F_fa, acc_s[i], vs[i + 1] - vs[i] if i + 1 < n else 0.0, m_eff, p)
    # Body dampers at mid-step velocity (second order): the tendon c12 is explicit in
    # MuJoCo's Euler, the joint c2, c23 are implicit (backward Euler); both are moved to
    # the trapezoidal rule with the previous step's accelerations.
    qfrc[sd] = -(F_k + F_b + F_c + F_f) + D * (v1 + p[P_H] * acc_s[i]) - tendon_fix
    qfrc[bd] = tendon_fix + p[P_C2] * half_h * a2_prev
    qfrc[hd] = p[P_C23] * half_h * ar3_prev
    if p[P_HANDS_FLOOR] > 0.5:  # k2, c2 to the floor: MuJoCo's joint spring pulls to 0
        qfrc[bd] += p[P_K2] * xs[i] + p[P_C2] * vs[i]
    mocap_pos[mocap, 0] = xs[i]
    return status, q1, q2, q3, v1, v2, v3, u, w, F_k, F_b, F_c, F_f, F_fa


@jit
def _after_step(i, qpos, qvel, idx, xs, p, out, full, before, F_fk, u_min, u_max):
    """Sample i after MuJoCo's step: record it (`before` is what `_before_step` returned) and
    advance the Bouc-Wen state. Returns (F_fk, a1, a2, a3 - a2, u_min, u_max)."""
    sq, sd, bd, hd = idx[0], idx[1], idx[3], idx[5]
    n = xs.shape[0]
    _, q1, q2, q3, v1, v2, v3, u, w, F_k, F_b, F_c, F_f, F_fa = before
    # the acceleration the step applied (with the implicit damping, not d.qacc's explicit one)
    a1 = (qvel[sd] - v1) / p[P_H]
    a2 = (qvel[bd] - v2) / p[P_H]
    ar3 = (qvel[hd] - (v3 - v2)) / p[P_H]
    if full:
        out[C_Q1, i], out[C_Q2, i], out[C_Q3, i] = q1, q2, q3
        out[C_V1, i], out[C_V2, i], out[C_V3, i] = v1, v2, v3
        out[C_A1, i], out[C_A2, i] = a1, a2
        out[C_A3, i] = (qvel[bd] + qvel[hd] - v3) / p[P_H]
        out[C_U, i], out[C_W, i] = u, w
        out[C_FK, i], out[C_FB, i], out[C_FC, i], out[C_FF, i] = F_k, F_b, F_c, F_f
        out[C_FFK, i], out[C_FFA, i] = F_fk, F_fa
    else:
        out[0, i] = a1
        u_min, u_max = min(u_min, u), max(u_max, u)
    # Bouc-Wen: exact over the step's change of deflection (rate independent).
    x_next = xs[i + 1] if i + 1 < n else xs[i]
    F_fk = forces.bouc_wen_step(F_fk, (qpos[sq] - x_next) - u, p[P_KF], p[P_BETA], p[P_GAMMA])
    return F_fk, a1, a2, ar3, u_min, u_max


@jit
def _run(model_ptr, data_ptr, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, state,
         start, stop, out, full):
    """Step samples [start, stop), calling MuJoCo's mj_step by symbol: the fast path
    (`seatrig.mujoco_step`; `_run_public` is the same loop through the public bindings).

    `state` carries between calls F_fk (state[0]), the previous step's accelerations
    (state[2:5]) and the running min and max of u (state[5], state[6]). `full`: record every
    channel of CHANNELS into `out` (one row each); otherwise record only a1 (out's one row,
    CRITERIA_CHANNELS) and keep the range of u: what TFE, the VDV ratio and the travel need.
    The stepping is the same either way, so both give the same a1 and u bit for bit.
    Returns -1 when all steps ran, else the index of the first bad sample; state[1] says why
    (1: non-finite state, 2: deflection beyond the limit).
    """
    F_fk = state[0]
    a1_prev, a2_prev, ar3_prev = state[2], state[3], state[4]
    u_min, u_max = state[5], state[6]
    for i in range(start, stop):
        before = _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk,
                              a1_prev, a2_prev, ar3_prev)
        if before[0] != 0.0:
            state[0], state[1] = F_fk, before[0]
            return i
        _mj_step(model_ptr, data_ptr)
        F_fk, a1_prev, a2_prev, ar3_prev, u_min, u_max = _after_step(i, qpos, qvel, idx, xs, p, out, full, before,
                                                                     F_fk, u_min, u_max)
    state[0] = F_fk
    state[2], state[3], state[4] = a1_prev, a2_prev, ar3_prev
    state[5], state[6] = u_min, u_max
    return -1


def _run_public(model, data, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, state,
                start, stop, out, full):
    """`_run` with the public `mujoco.mj_step(model, data)` between the compiled halves of
    each step, in Python: the same arithmetic, so the same record bit for bit."""
    F_fk = float(state[0])
    a1_prev, a2_prev, ar3_prev = float(state[2]), float(state[3]), float(state[4])
    u_min, u_max = float(state[5]), float(state[6])
    for i in range(start, stop):
        before = _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk,
                              a1_prev, a2_prev, ar3_prev)
        if before[0] != 0.0:
            state[0], state[1] = F_fk, before[0]
            return i
        mujoco.mj_step(model, data)
        F_fk, a1_prev, a2_prev, ar3_prev, u_min, u_max = _after_step(i, qpos, qvel, idx, xs, p, out, full, before,
                                                                     F_fk, u_min, u_max)
    state[0] = F_fk
    state[2], state[3], state[4] = a1_prev, a2_prev, ar3_prev
    state[5], state[6] = u_min, u_max
    return -1


class Stepper:
    """Runs the rig over an excitation, in one go (`run`) or in chunks (videos).

    `record="full"` (default) keeps every channel of CHANNELS in `out`, and `run` gives a
    `SimulationResult`; `record="criteria"` keeps only a1 (`out` has the one row of
    CRITERIA_CHANNELS) and the range of u, and `run` gives a `CriteriaRun`: the same
    stepping, so the same TFE, VDV ratio and travel, at a fraction of the memory.
    """

    def __init__(self, parameters: Parameters, excitation: Excitation, timestep: float = DEFAULT_TIMESTEP_S,
                 scene: bool = True, record: str = "full"):
        if not (np.isfinite(timestep) and timestep > 0):
            raise SeatrigError(f"timestep {timestep!r} s must be finite and > 0")
        if record not in RECORDS:
            raise SeatrigError(f"record {record!r} is not allowed: use one of {', '.join(RECORDS)}")
        rate = 1.0 / timestep
        if abs(excitation.sample_rate - rate) > 1e-9 * rate:
            excitation = excitation.resampled(rate)
        self.parameters, self.excitation, self.timestep = parameters, excitation, timestep
        self.rig: Rig = build_rig(parameters, timestep, scene=scene)
        # the kernel sets the seat slide's implicit damping every step: work on a copy, not
        # on the compiled model the rig cache shares
        self.model = copy.copy(self.rig.model)
        self.data = mujoco.MjData(self.model)
        r = self.rig
        self._idx = np.array([r.seat_qpos, r.seat_dof, r.backrest_qpos, r.backrest_dof,
                              r.head_qpos, r.head_dof, r.platform_mocap], dtype=np.int64)
        self._p = kernel_parameters(parameters, timestep)
        # F_fk, failure code, previous accelerations a1, a2, a3 - a2, min u, max u (criteria record)
        self._state = np.array([0.0, 0.0, 0.0, 0.0, 0.0, np.inf, -np.inf])
        self.record = record
        self.out = np.empty((len(CHANNELS) if record == "full" else len(CRITERIA_CHANNELS), excitation.n))
        # Initial state (docs/model.md §8): everything moves with the floor's first sample, at rest
        # for the generated signals; springs relaxed, F_fk = 0.
        d = self.data
        d.qpos[r.seat_qpos] = d.qpos[r.backrest_qpos] = excitation.x[0]
        d.qvel[r.seat_dof] = d.qvel[r.backrest_dof] = excitation.v[0]
        d.mocap_pos[r.platform_mocap, 0] = excitation.x[0]
        self.position = 0

    def advance(self, steps: int) -> None:
        """Simulate the next `steps` samples (raises SimulationDiverged)."""
        stop = min(self.position + steps, self.excitation.n)
        d, ex = self.data, self.excitation
        arrays = (d.qpos, d.qvel, d.qfrc_applied, d.mocap_pos, self.model.dof_damping, self._idx, ex.x, ex.v, ex.a,
                  self._p, self._state, self.position, stop, self.out, self.record == "full")
        with _stepping():
            if mujoco_step.use_fast_path():
                bad = _run(self.model._address, d._address, *arrays)
            else:
                bad = _run_public(self.model, d, *arrays)
        if bad >= 0:
            t = bad * self.timestep
            why = "the state became non-finite" if self._state[1] == 1.0 else \
                f"the deflection left +/-{DEFLECTION_LIMIT_M * 1e3:g} mm"
            raise SimulationDiverged(f"simulation diverged at t = {t:.3f} s: {why} "
                                     f"(design {_design_text(self.parameters)})", time_s=t)
        self.position = stop

    def run(self) -> "SimulationResult | CriteriaRun":
        """Simulate the rest of the excitation: a `SimulationResult` (full record) or a
        `CriteriaRun` (criteria record)."""
        _advance_to_end(self)
        if self.record == "criteria":
            return CriteriaRun(self.parameters, self.excitation, self.timestep, self.out[0],
                               float(self._state[6] - self._state[5]))
        return SimulationResult(self.parameters, self.excitation, self.timestep, self.out)


def _design_text(p: Parameters) -> str:
    return ", ".join(f"{k}={v:.4g}" for k, v in p.design.items())


class RecordTime:
    """The time axis and the floor's motion of a run's record, for a result with `excitation`
    and `timestep` (s): the horizontal and the vertical rig's results alike."""

    @property
    def sample_rate(self) -> float:
        return 1.0 / self.timestep

    @property
    def t(self) -> np.ndarray:
        return self.excitation.t

    @property
    def floor_x(self): return self.excitation.x
    @property
    def floor_v(self): return self.excitation.v
    @property
    def floor_a(self): return self.excitation.a


@dataclasses.dataclass(frozen=True, eq=False)
class SimulationResult(RecordTime):
    """Time histories and criteria of one simulation. Arrays are in SI units; `t` in s.

    Channels: q1..q3 (m), v1..v3 (m/s), a1..a3 (m/s^2) absolute; u, w deflection and relative
    velocity; F_k, F_b, F_c, F_f the spring, buffer, damper and friction forces (N, positive
    resisting +u/+w), F_fk the Bouc-Wen state, F_fa the active force.
    """

    parameters: Parameters
    excitation: Excitation
    timestep: float
    record: np.ndarray

    @property
    def seat_a(self):
        """The seat's acceleration the criteria and the exposure weigh: the seat frame's a1 (m/s^2)."""
        return self.a1

    # --- criteria ---------------------------------------------------------------------------
    @cached_property
    def tfe(self) -> float:
        """Frequency-weighted (W_d) transmissibility factor, docs/model.md eq. 15."""
        return criteria.tfe_from(self.seat_weighted_rms, self.floor_weighted_rms)

    @cached_property
    def travel(self) -> float:
        """Suspension travel s_tx = max u - min u (m), docs/model.md eq. 16."""
        return criteria.suspension_travel(self.u)

    @cached_property
    def seat_weighted_rms(self) -> float:
        return iso2631.weighted_rms(self.a1, self.sample_rate, "Wd")

    @cached_property
    def floor_weighted_rms(self) -> float:
        return iso2631.weighted_rms(self.floor_a, self.sample_rate, "Wd")

    @cached_property
    def seat_vdv(self) -> float:
        return iso2631.vdv(self.a1, self.sample_rate, "Wd")

    @cached_property
    def floor_vdv(self) -> float:
        return iso2631.vdv(self.floor_a, self.sample_rate, "Wd")

    @property
    def vdv_ratio(self) -> float:
        """W_d-weighted VDV seat frame / floor: the `--criterion vdv` objective (`criteria.vdv_ratio`)."""
        return criteria.vdv_ratio_from(self.seat_vdv, self.floor_vdv)

    @property
    def buffer_contact(self) -> bool:
        return bool(np.max(np.abs(self.u)) > self.parameters.q_C)

    # --- spectra ----------------------------------------------------------------------------
    @cached_property
    def psd_floor(self):
        """(f Hz, PSD of the floor acceleration (m/s^2)^2/Hz)."""
        return criteria.psd(self.floor_a, self.sample_rate)

    @cached_property
    def psd_seat(self):
        """(f Hz, PSD of the seat-frame acceleration (m/s^2)^2/Hz)."""
        return criteria.psd(self.a1, self.sample_rate)

    @cached_property
    def transmissibility(self):
        """(f Hz, complex H1 seat/floor, coherence)."""
        return criteria.transmissibility(self.floor_a, self.a1, self.sample_rate)

    def summary(self) -> dict:
        """The numbers a result file records."""
        return {"tfe": self.tfe, "travel": self.travel,
                "seat_weighted_rms": self.seat_weighted_rms, "floor_weighted_rms": self.floor_weighted_rms,
                "seat_vdv": self.seat_vdv, "floor_vdv": self.floor_vdv, "vdv_ratio": self.vdv_ratio,
                "max_deflection": float(np.max(np.abs(self.u))), "buffer_contact": self.buffer_contact,
                "timestep": self.timestep, "weighting": "Wd",
                "parameters": self.parameters.to_dict(), "excitation": self.excitation.describe()}

    def to_csv(self, path) -> None:
        """Write the time histories (t, floor x/v/a and every channel) as CSV, atomically."""
        import io
        from . import files
        buf = io.StringIO()
        buf.write(",".join(["t", "floor_x", "floor_v", "floor_a", *CHANNELS]) + "\n")
        cols = np.vstack([self.t, self.floor_x, self.floor_v, self.floor_a, self.record]).T
        np.savetxt(buf, cols, delimiter=",", fmt="%.9g")
        files.write_text(path, buf.getvalue())


@dataclasses.dataclass(frozen=True, eq=False)
class CriteriaRun(RecordTime):
    """What a criteria-only simulation keeps: the seat frame's absolute acceleration `a1`
    (m/s^2, one value per sample of `excitation`, as `SimulationResult.a1`) and the
    suspension travel `travel` = max u - min u (m, as `SimulationResult.travel`). The
    floor's side of TFE and of the VDV ratio depends on the excitation only
    (`seatrig.evaluation` computes it once per excitation)."""

    parameters: Parameters
    excitation: Excitation
    timestep: float
    a1: np.ndarray
    travel: float


def simulate(parameters: Parameters, excitation: Excitation, timestep: float = DEFAULT_TIMESTEP_S) -> SimulationResult:
    """Simulate the rig driven by `excitation` (resampled to 1/timestep if needed)."""
    return Stepper(parameters, excitation, timestep, scene=False).run()


def simulate_criteria(parameters: Parameters, excitation: Excitation,
                      timestep: float = DEFAULT_TIMESTEP_S) -> CriteriaRun:
    """`simulate`, recording only what TFE, the VDV ratio and the travel need (a1 and the
    range of u): what the optimiser's candidates run. Raises SimulationDiverged as `simulate`."""
    return Stepper(parameters, excitation, timestep, scene=False, record="criteria").run()


def _channel(index: int, doc: str) -> property:
    return property(lambda self: self.record[index], doc=doc)


# The channels as real attributes (so that dir(), help() and tab completion show them): each a
# read-only view of one row of `record`.
for _index, _name in enumerate(CHANNELS):
    setattr(SimulationResult, _name, _channel(_index, CHANNEL_DOCS[_name]))
del _index, _name
