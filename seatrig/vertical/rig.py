"""Builds the compiled vertical MuJoCo rig (models/vertical_rig.xml) for a seat and an occupant.

As `seatrig.rig` does for the horizontal rig: the MJCF holds the mechanism (and
vertical_scene.xml the stage); masses, stiffnesses, dampings, the sprung masses' static sag
and gravity are written into the spec with `mujoco.MjSpec` from `VerticalParameters` and the
`Occupant`, and the sprung bodies an occupant does not have are deleted.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from ..errors import SeatrigError
from ..rig import INTEGRATORS, delete_element, model_file, set_value
from .occupants import Occupant
from .parameters import VerticalParameters

SEAT_JOINT = "seat_slide"
PLATFORM_BODY = "platform"
#: The sprung occupant bodies and their joints, in the order of Occupant.masses.
SPRUNG = (("occupant_a", "occupant_a_slide"), ("occupant_b", "occupant_b_slide"))
#: Slide-only bodies: rotational inertia never enters, but must be positive.
_INERTIA = 1e-3


def build_spec(parameters: VerticalParameters, occupant: Occupant, timestep: float = 1e-3,
               scene: bool = False) -> mujoco.MjSpec:
    """The editable MjSpec with the seat's and the occupant's values written in (not compiled)."""
    spec = mujoco.MjSpec.from_file(model_file("vertical_scene.xml" if scene else "vertical_rig.xml"))
    frame = spec.body("seat_frame")
    frame.mass, frame.inertia = parameters.m_frame, np.full(3, _INERTIA)
    rigid = spec.body("occupant_rigid")
    rigid.mass, rigid.inertia = occupant.rigid_mass, np.full(3, _INERTIA)
    g = parameters.gravity
    for i, (body_name, joint_name) in enumerate(SPRUNG):
        body = spec.body(body_name)
        if i >= len(occupant.masses):
            delete_element(spec, body)
            continue
        body.mass, body.inertia = occupant.masses[i], np.full(3, _INERTIA)
        joint = spec.joint(joint_name)
        set_value(joint, "stiffness", occupant.stiffnesses[i])
        set_value(joint, "damping", occupant.dampings[i])
        # MuJoCo's joint spring pulls towards springref: at q = 0 it carries the mass's weight
        joint.springref = occupant.masses[i] * g / occupant.stiffnesses[i]
    spec.option.gravity = [0.0, 0.0, -g]
    spec.option.timestep = timestep
    spec.option.integrator = INTEGRATORS["euler"]
    return spec


@dataclasses.dataclass(frozen=True)
class VerticalRig:
    """A compiled vertical rig and the addresses the kernel needs (sprung: qpos/dof per mass)."""

    model: mujoco.MjModel
    seat_qpos: int
    seat_dof: int
    sprung_qpos: tuple[int, ...]
    sprung_dof: tuple[int, ...]
    platform_mocap: int


def build_vertical_rig(parameters: VerticalParameters, occupant: Occupant, timestep: float = 1e-3,
                       scene: bool = False) -> VerticalRig:
    """The compiled vertical rig for this seat and occupant (checked for what was written)."""
    if not (np.isfinite(timestep) and 0 < timestep <= 0.01):
        raise SeatrigError(f"timestep {timestep!r} s is not allowed: must be in (0, 0.01]")
    model = build_spec(parameters, occupant, timestep, scene).compile()
    n = len(occupant.masses)
    joints = [model.joint(j) for _, j in SPRUNG[:n]]
    rig = VerticalRig(model=model, seat_qpos=int(model.joint(SEAT_JOINT).qposadr[0]),
                      seat_dof=int(model.joint(SEAT_JOINT).dofadr[0]),
                      sprung_qpos=tuple(int(j.qposadr[0]) for j in joints),
                      sprung_dof=tuple(int(j.dofadr[0]) for j in joints),
                      platform_mocap=int(model.body(PLATFORM_BODY).mocapid[0]))
    _check_written(rig, parameters, occupant)
    return rig


def _check_written(rig: VerticalRig, parameters: VerticalParameters, occupant: Occupant) -> None:
    """The compiled model carries every value written (no placeholder left)."""
    m = rig.model
    expected = {"seat_frame mass": (m.body("seat_frame").mass[0], parameters.m_frame),
                "occupant_rigid mass": (m.body("occupant_rigid").mass[0], occupant.rigid_mass),
                "total mass": (float(np.sum(m.body_mass)), parameters.m_frame + occupant.total_mass)}
    for i, (body, joint) in enumerate(SPRUNG[:len(occupant.masses)]):
        jid = m.joint(joint).id
        expected[f"{body} mass"] = (m.body(body).mass[0], occupant.masses[i])
        expected[f"{joint} stiffness"] = (m.jnt_stiffness[jid], occupant.stiffnesses[i])
        expected[f"{joint} damping"] = (m.dof_damping[rig.sprung_dof[i]], occupant.dampings[i])
    wrong = [name for name, (actual, want) in expected.items() if not np.isclose(actual, want, rtol=1e-12, atol=1e-12)]
    if wrong:
        raise RuntimeError(f"the compiled vertical rig does not carry {', '.join(wrong)}: check the MJCF and build_spec")
