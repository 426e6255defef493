"""The vertical rig's simulation: MuJoCo steps the seat and the occupant, the suspension's force
laws (`seatrig.forces`) act between the platform and the seat (docs/model.md §17).

The same scheme as the horizontal rig's (`seatrig.simulation`), and the same pieces: one
compiled (numba) kernel per step reads the state, evaluates the preloaded spring, the buffers
at both ends of the stroke, the mounted throttle damper and the Karnopp/Bouc-Wen friction at
the start of the step, applies the friction in discrete time with the horizontal kernel's own
`_discrete_friction`, writes the force into MuJoCo's `qfrc_applied` of the seat slide, moves the
table (mocap) to the prescribed displacement and calls MuJoCo's `mj_step` (through its C symbol
where `seatrig.mujoco_step` allows, else through the public bindings, with the same numbers).
The damper is implicit (trapezoidal) through the seat slide's joint damping; the occupant's
dampers (joint damping of its slides, backward Euler in MuJoCo) are moved to mid-step with the
previous step's accelerations. The recorded accelerations are those each step applied.

Gravity acts on every mass; the spring's preload (the weight adjustment) carries the seat and
its occupant at mid-stroke, and the sprung masses' springs carry their weight at zero stretch.
"""

from __future__ import annotations

import copy
import dataclasses
from functools import cached_property
from typing import ClassVar

import mujoco
import numpy as np

from .. import criteria, forces, iso2631, mujoco_step
from ..compiled import jit
from ..errors import SeatrigError, SimulationDiverged
from ..excitation import Excitation
from ..simulation import (DAMPER_THETA, P_BETA, P_DELTA, P_DO, P_FFS, P_GAMMA, P_H, P_KB1, P_KB3, P_KF,
                          P_M1, P_QC, P_QT, P_RATE, P_SCALE_STATIC, P_SIZE, P_THETA, P_ULIM, P_VS,
                          RecordTime, _advance_to_end, _discrete_friction, _mj_step, _stepping)
from .occupants import Occupant, occupant as occupant_named
from .parameters import VerticalParameters
from .rig import VerticalRig, build_vertical_rig

#: Deflection from mid-stroke beyond which a run is declared diverged (m): far past the buffers.
DEFLECTION_LIMIT_M = 0.3
DEFAULT_TIMESTEP_S = 1e-3
#: SEAT values (ISO 10326-1) are W_k-weighted: vertical on the seat (ISO 2631-1).
SEAT_WEIGHTING = "Wk"

# The vertical kernel's parameters after the horizontal layout's (whose slots it shares for
# the laws and `_discrete_friction`): preload, mounting ratio, gravity, platform height, the
# number of sprung masses and their k, c, springref, and the air spring (1 when it is the spring).
(V_PRELOAD, V_RATIO, V_G, V_Z0, V_NSPRUNG, V_KA, V_CA, V_REFA, V_KB, V_CB, V_REFB,
 V_AIR, V_AREA, V_VOLUME, V_POLY, V_ATM, V_SIZE) = range(P_SIZE, P_SIZE + 17)

#: Recorded channels, one row each: seat (frame + cushion) z, its velocity and acceleration
#: (absolute, from mid-stroke), the deflection, the forces, and the two sprung masses'
#: displacement and velocity relative to the cushion and their absolute acceleration.
CHANNELS = ("z", "v", "a", "u", "w", "F_k", "F_b", "F_c", "F_f", "F_fk", "F_fa",
            "x_a", "v_a", "a_a", "x_b", "v_b", "a_b")
(C_Z, C_V, C_A, C_U, C_W, C_FK, C_FB, C_FC, C_FF, C_FFK, C_FFA,
 C_XA, C_VA, C_AA, C_XB, C_VB, C_AB) = range(len(CHANNELS))
CHANNEL_DOCS = {
    "z": "seat (frame and cushion) displacement from mid-stroke's rest height (m, absolute)",
    "v": "seat velocity (m/s)", "a": "seat acceleration (m/s^2): the cushion/occupant interface's vibration",
    "u": "suspension deflection from mid-stroke u = z - z_platform (m, seat up positive)",
    "w": "suspension relative velocity du/dt (m/s)",
    "F_k": "spring force: coil rate u - preload, or the air spring's (N, positive resisting +u)",
    "F_b": "end-stop buffer force (N, positive resisting +u)",
    "F_c": "mounted damper force at the seat (N, positive resisting +w)",
    "F_f": "friction force (N, positive resisting +w)", "F_fk": "Bouc-Wen friction state (N)",
    "F_fa": "active force on the seat relative to the platform (N)",
    "x_a": "sprung mass a's displacement relative to the cushion (m, 0 at static rest)",
    "v_a": "sprung mass a's velocity relative to the cushion (m/s)",
    "a_a": "sprung mass a's absolute acceleration (m/s^2)",
    "x_b": "sprung mass b's displacement relative to the cushion (m)",
    "v_b": "sprung mass b's velocity relative to the cushion (m/s)",
    "a_b": "sprung mass b's absolute acceleration (m/s^2)"}


def kernel_parameters(p: VerticalParameters, occ: Occupant, rig: VerticalRig, timestep: float) -> np.ndarray:
    """The seat, the occupant (and the step, s) as the flat float vector the kernel reads."""
    vec = np.zeros(V_SIZE)
    side_mass = p.m_frame + occ.rigid_mass  # what moves with the cushion
    supported = p.m_frame + occ.total_mass
    vec[[P_RATE, P_KB1, P_KB3, P_QC, P_QT, P_DELTA, P_FFS, P_VS, P_KF, P_BETA, P_GAMMA, P_M1]] = [
        p.spring_rate, p.k_b1, p.k_b3, p.q_C, p.q_T, p.delta_f, p.F_fs, p.v_s, p.friction_stiffness(supported),
        p.beta_f, p.gamma_f, side_mass]
    vec[P_DO:P_DO + len(forces.DAMPER_PARAMETERS)] = p.damper_arguments()
    vec[P_SCALE_STATIC] = 1.0  # delta_f scales the static threshold too (docs/model.md §6)
    vec[P_ULIM], vec[P_H], vec[P_THETA] = DEFLECTION_LIMIT_M, timestep, DAMPER_THETA
    vec[V_PRELOAD], vec[V_RATIO], vec[V_G] = p.preload(supported), p.mounting_ratio, p.gravity
    vec[V_Z0] = rig.model.body_pos[rig.model.body("platform").id, 2]
    vec[V_NSPRUNG] = len(occ.masses)
    vec[V_AIR] = 1.0 if p.spring_type == "air" else 0.0
    vec[V_AREA], vec[V_VOLUME], vec[V_POLY], vec[V_ATM] = p.air_area, p.air_volume, p.polytropic_index, p.atmosphere
    for i, (k_slot, c_slot, ref_slot) in enumerate(((V_KA, V_CA, V_REFA), (V_KB, V_CB, V_REFB))[:len(occ.masses)]):
        vec[k_slot], vec[c_slot] = occ.stiffnesses[i], occ.dampings[i]
        vec[ref_slot] = occ.masses[i] * p.gravity / occ.stiffnesses[i]
    return vec


@jit
def vertical_forces(u, w, F_fk, body_force, floor_acc, p):
    """(F_k, F_b, F_c, F_f, F_fa) at one instant: the vertical seat's laws with parameters `p`.

    `body_force` is the sprung masses' push on the cushion (N, up positive); the cushion side
    (frame, cushion, rigid occupant mass) weighs p[P_M1] g.
    """
    if p[V_AIR] > 0.5:  # levelled: the gauge pressure at mid-stroke carries the preload
        F_k = forces.air_spring_force(u, p[V_PRELOAD] / p[V_AREA], p[V_AREA], p[V_VOLUME], p[V_POLY], p[V_ATM])
    else:
        F_k = forces.preloaded_spring_force(u, p[P_RATE], p[V_PRELOAD])
    F_b = forces.buffer_force(u, p[P_KB1], p[P_KB3], p[P_QC], p[P_QT])
    F_c = forces.mounted_damper_force(w, p[V_RATIO], *forces.damper_arguments_at(p, P_DO))
    F_fa = forces.active_force(F_k, F_b, F_c, body_force - p[P_M1] * p[V_G], p[P_M1], floor_acc)
    F_f = forces.friction_force(w, F_fa, F_fk, p[P_DELTA], p[P_FFS], p[P_VS], False, True)
    return F_k, F_b, F_c, F_f, F_fa


@jit
def _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk, prev):
    """Sample i up to MuJoCo's step (as `seatrig.simulation._before_step`). `prev` holds the
    previous step's relative accelerations of the sprung masses. Returns (status, z, v, u, w,
    F_k, F_b, F_c, F_f, F_fa, xa, va, xb, vb): status 0 to step on, 1 non-finite, 2 too far."""
    sq, sd, aq, ad, bq, bd, mocap = idx[0], idx[1], idx[2], idx[3], idx[4], idx[5], idx[6]
    n = xs.shape[0]
    nsprung = int(p[V_NSPRUNG])
    z, v = qpos[sq], qvel[sd]
    xa = qpos[aq] if nsprung > 0 else 0.0
    va = qvel[ad] if nsprung > 0 else 0.0
    xb = qpos[bq] if nsprung > 1 else 0.0
    vb = qvel[bd] if nsprung > 1 else 0.0
    u = z - xs[i]
    w = v - vs[i]
    status = 0.0
    if not (np.isfinite(u) and np.isfinite(w) and np.isfinite(va) and np.isfinite(vb)):
        status = 1.0
    elif abs(u) > p[P_ULIM]:
        status = 2.0
    if status != 0.0:
        return status, z, v, u, w, 0.0, 0.0, 0.0, 0.0, 0.0, xa, va, xb, vb
    half_h = 0.5 * p[P_H]
    # the sprung masses' push on the cushion: joint springs at the step's start, their
    # (implicit) dampers at mid-step velocity
    body = 0.0
    if nsprung > 0:
        body += p[V_KA] * (xa - p[V_REFA]) + p[V_CA] * (va + half_h * prev[0])
        qfrc[ad] = p[V_CA] * half_h * prev[0]
    if nsprung > 1:
        body += p[V_KB] * (xb - p[V_REFB]) + p[V_CB] * (vb + half_h * prev[1])
        qfrc[bd] = p[V_CB] * half_h * prev[1]
    F_k, F_b, F_c, F_f, F_fa = vertical_forces(u, w, F_fk, body, acc_s[i], p)
    # the damper implicit through the seat slide's joint damping D (trapezoidal for theta = 1/2);
    # qfrc_applied cancels MuJoCo's -D v and references D to the platform
    D = p[P_THETA] * forces.mounted_damper_tangent(w, p[V_RATIO], *forces.damper_arguments_at(p, P_DO))
    damping[sd] = D
    m_eff = p[P_M1] + p[P_H] * D
    F_f = _discrete_friction(w, F_f, F_fa, acc_s[i], vs[i + 1] - vs[i] if i + 1 < n else 0.0, m_eff, p)
    qfrc[sd] = -(F_k + F_b + F_c + F_f) + D * (v + p[P_H] * acc_s[i])
    mocap_pos[mocap, 2] = p[V_Z0] + xs[i]
    return status, z, v, u, w, F_k, F_b, F_c, F_f, F_fa, xa, va, xb, vb


@jit
def _after_step(i, qpos, qvel, idx, xs, p, out, before, F_fk, prev):
    """Sample i after MuJoCo's step: record it, advance the Bouc-Wen state exactly over the
    step's change of deflection, keep the sprung masses' relative accelerations in `prev`."""
    sq, sd, ad, bd = idx[0], idx[1], idx[3], idx[5]
    n = xs.shape[0]
    nsprung = int(p[V_NSPRUNG])
    _, z, v, u, w, F_k, F_b, F_c, F_f, F_fa, xa, va, xb, vb = before
    h = p[P_H]
    a = (qvel[sd] - v) / h
    ra = (qvel[ad] - va) / h if nsprung > 0 else 0.0
    rb = (qvel[bd] - vb) / h if nsprung > 1 else 0.0
    prev[0], prev[1] = ra, rb
    out[C_Z, i], out[C_V, i], out[C_A, i], out[C_U, i], out[C_W, i] = z, v, a, u, w
    out[C_FK, i], out[C_FB, i], out[C_FC, i], out[C_FF, i] = F_k, F_b, F_c, F_f
    out[C_FFK, i], out[C_FFA, i] = F_fk, F_fa
    out[C_XA, i], out[C_VA, i], out[C_AA, i] = xa, va, a + ra if nsprung > 0 else 0.0
    out[C_XB, i], out[C_VB, i], out[C_AB, i] = xb, vb, a + rb if nsprung > 1 else 0.0
    x_next = xs[i + 1] if i + 1 < n else xs[i]
    return forces.bouc_wen_step(F_fk, (qpos[sq] - x_next) - u, p[P_KF], p[P_BETA], p[P_GAMMA])


@jit
def _run(model_ptr, data_ptr, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, state, start, stop, out):
    """Step samples [start, stop) calling mj_step by symbol (the fast path). `state`: F_fk,
    failure code, the sprung masses' previous relative accelerations. Returns -1 when all
    steps ran, else the index of the first bad sample (state[1] says why)."""
    F_fk = state[0]
    prev = state[2:4]
    for i in range(start, stop):
        before = _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk, prev)
        if before[0] != 0.0:
            state[0], state[1] = F_fk, before[0]
            return i
        _mj_step(model_ptr, data_ptr)
        F_fk = _after_step(i, qpos, qvel, idx, xs, p, out, before, F_fk, prev)
    state[0] = F_fk
    return -1


def _run_public(model, data, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, state, start, stop, out):
    """`_run` through the public `mujoco.mj_step` (the same arithmetic, the same record)."""
    F_fk = float(state[0])
    prev = state[2:4]
    for i in range(start, stop):
        before = _before_step(i, qpos, qvel, qfrc, mocap_pos, damping, idx, xs, vs, acc_s, p, F_fk, prev)
        if before[0] != 0.0:
            state[0], state[1] = F_fk, before[0]
            return i
        mujoco.mj_step(model, data)
        F_fk = _after_step(i, qpos, qvel, idx, xs, p, out, before, F_fk, prev)
    state[0] = F_fk
    return -1


class VerticalStepper:
    """Runs the vertical rig over a platform excitation (z), in one go (`run`) or in chunks."""

    def __init__(self, parameters: VerticalParameters, occupant: Occupant | str, excitation: Excitation,
                 timestep: float = DEFAULT_TIMESTEP_S, scene: bool = False):
        if not (np.isfinite(timestep) and timestep > 0):
            raise SeatrigError(f"timestep {timestep!r} s must be finite and > 0")
        occ = occupant_named(occupant) if isinstance(occupant, str) else occupant
        rate = 1.0 / timestep
        if abs(excitation.sample_rate - rate) > 1e-9 * rate:
            excitation = excitation.resampled(rate)
        self.parameters, self.occupant, self.excitation, self.timestep = parameters, occ, excitation, timestep
        self.rig = build_vertical_rig(parameters, occ, timestep, scene=scene)
        self.model = copy.copy(self.rig.model)  # the kernel sets the seat slide's damping every step
        self.data = mujoco.MjData(self.model)
        r = self.rig
        a = (r.sprung_qpos + (0, 0))[:2], (r.sprung_dof + (0, 0))[:2]
        self._idx = np.array([r.seat_qpos, r.seat_dof, a[0][0], a[1][0], a[0][1], a[1][1], r.platform_mocap],
                             dtype=np.int64)
        self._p = kernel_parameters(parameters, occ, r, timestep)
        self._state = np.zeros(4)  # F_fk, failure code, previous relative accelerations a, b
        self.out = np.zeros((len(CHANNELS), excitation.n))
        # initial state: the seat at mid-stroke on the platform's first sample, moving with it;
        # the sprung masses at static rest (their springs carry their weight); F_fk = 0
        d = self.data
        d.qpos[r.seat_qpos] = excitation.x[0]
        d.qvel[r.seat_dof] = excitation.v[0]
        d.mocap_pos[r.platform_mocap, 2] = self._p[V_Z0] + excitation.x[0]
        self.position = 0

    def advance(self, steps: int) -> None:
        """Simulate the next `steps` samples (raises SimulationDiverged)."""
        stop = min(self.position + steps, self.excitation.n)
        d, ex = self.data, self.excitation
        arrays = (d.qpos, d.qvel, d.qfrc_applied, d.mocap_pos, self.model.dof_damping, self._idx, ex.x, ex.v, ex.a,
                  self._p, self._state, self.position, stop, self.out)
        with _stepping():
            if mujoco_step.use_fast_path():
                bad = _run(self.model._address, d._address, *arrays)
            else:
                bad = _run_public(self.model, d, *arrays)
        if bad >= 0:
            t = bad * self.timestep
            why = "the state became non-finite" if self._state[1] == 1.0 else \
                f"the deflection left +/-{DEFLECTION_LIMIT_M * 1e3:g} mm"
            design = ", ".join(f"{k}={v:.4g}" for k, v in self.parameters.design.items())
            raise SimulationDiverged(f"vertical simulation diverged at t = {t:.3f} s: {why} "
                                     f"(occupant {self.occupant.name}, design {design})", time_s=t)
        self.position = stop

    def run(self) -> "VerticalResult":
        _advance_to_end(self)
        return VerticalResult(self.parameters, self.occupant, self.excitation, self.timestep, self.out)


@dataclasses.dataclass(frozen=True, eq=False)
class VerticalResult(RecordTime):
    """Time histories and criteria of one vertical run (SI units; `t` in s). The channels
    (CHANNELS) are attributes; `floor_a` is the platform's acceleration, `seat_a` the
    cushion/occupant interface's, `deflection` u from mid-stroke."""

    parameters: VerticalParameters
    occupant: Occupant
    excitation: Excitation
    timestep: float
    record: np.ndarray
    #: The axis of its operator exposure (`exposure.exposure_of`: z, W_k, k = 1)
    EXPOSURE_AXIS: ClassVar[str] = "z"
    #: What the exposure's tables call the moving base (`exposure.exposure_of`'s "base").
    BASE_NAME: ClassVar[str] = "platform"

    @property
    def seat_a(self): return self.a
    @property
    def deflection(self): return self.u

    @cached_property
    def travel(self) -> float:
        """max u - min u (m)."""
        return criteria.suspension_travel(self.u)

    @property
    def buffer_contact(self) -> bool:
        """Whether the seat reached either end-stop buffer (the deflection's magnitude above q_C)."""
        return bool(np.max(np.abs(self.u)) > self.parameters.q_C)

    @cached_property
    def seat_percent(self) -> float:
        """SEAT = 100 x W_k-weighted RMS on the seat / on the platform (ISO 10326-1), %."""
        return seat_value(self.floor_a, self.seat_a, self.sample_rate)

    @cached_property
    def psd_floor(self):
        """(f Hz, PSD of the platform acceleration (m/s^2)^2/Hz)."""
        return criteria.psd(self.floor_a, self.sample_rate)

    @cached_property
    def psd_seat(self):
        """(f Hz, PSD of the seat acceleration (m/s^2)^2/Hz)."""
        return criteria.psd(self.seat_a, self.sample_rate)

    @cached_property
    def transmissibility(self):
        """(f Hz, complex H1 seat/platform, coherence)."""
        return criteria.transmissibility(self.floor_a, self.seat_a, self.sample_rate)

    def summary(self) -> dict:
        return {"seat_percent": self.seat_percent, "travel": self.travel,
                "max_deflection": float(np.max(np.abs(self.u))), "buffer_contact": self.buffer_contact,
                "timestep": self.timestep, "weighting": SEAT_WEIGHTING,
                "parameters": self.parameters.to_dict(), "occupant": self.occupant.describe(),
                "excitation": self.excitation.describe()}


def seat_value(floor_a, seat_a, sample_rate: float) -> float:
    """SEAT (%) = 100 RMS(W_k seat) / RMS(W_k platform), both weighted from a zero state."""
    floor = iso2631.weighted_rms(np.asarray(floor_a, float), sample_rate, SEAT_WEIGHTING)
    if not floor > 0:
        raise SeatrigError("the platform's W_k-weighted acceleration is zero: SEAT is undefined for this input")
    return 100.0 * iso2631.weighted_rms(np.asarray(seat_a, float), sample_rate, SEAT_WEIGHTING) / floor


def simulate_vertical(parameters: VerticalParameters, occupant: Occupant | str, excitation: Excitation,
                      timestep: float = DEFAULT_TIMESTEP_S) -> VerticalResult:
    """Simulate the vertical rig with `occupant` on the seat, the platform driven by `excitation`
    (its x, v, a taken as vertical). Raises SimulationDiverged, never returns a diverged number."""
    return VerticalStepper(parameters, occupant, excitation, timestep).run()


def _channel(index: int, doc: str) -> property:
    return property(lambda self: self.record[index], doc=doc)


for _index, _name in enumerate(CHANNELS):
    setattr(VerticalResult, _name, _channel(_index, CHANNEL_DOCS[_name]))
del _index, _name
