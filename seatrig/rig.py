"""Builds the compiled MuJoCo rig from the MJCF files and a `Parameters` object.

The MJCF (`models/`, shipped as `seatrig.models`) holds the mechanism and the stage; the
masses, stiffnesses and dampings are written into the spec here, from the parameters, with
`mujoco.MjSpec`, so the numbers live only in `seatrig.parameters`.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from .errors import SeatrigError
from .parameters import Parameters

#: Joint and body names of the mechanism (seat_rig.xml).
SEAT_JOINT, BACKREST_JOINT, HEAD_JOINT = "seat_slide", "backrest_slide", "head_slide"
BODY_CONTACT_TENDON = "body_contact"
#: The tendons that are only drawn (seat_rig.xml: no stiffness, no damping).
DRAWN_TENDONS = ("spring_drawn", "damper_drawn")
PLATFORM_BODY = "platform"

# The body-model values written into the spec: (spec element kind, name, attribute, parameter).
_WRITES = (
    ("body", "seat_frame", "mass", "m1"),
    ("body", "backrest_body", "mass", "m2"),
    ("body", "head_body", "mass", "m3"),
    ("joint", BACKREST_JOINT, "stiffness", "k2"),
    ("joint", BACKREST_JOINT, "damping", "c2"),
    ("joint", HEAD_JOINT, "stiffness", "k23"),
    ("joint", HEAD_JOINT, "damping", "c23"),
    ("tendon", BODY_CONTACT_TENDON, "stiffness", "k12"),
    ("tendon", BODY_CONTACT_TENDON, "damping", "c12"),
)
#: The parameters that change the compiled model (the rest act in the force laws).
MODEL_PARAMETERS = tuple(sorted({w[3] for w in _WRITES} | {"q_C"}))

#: The simulation kernel relies on Euler's implicit joint damping (seatrig.simulation).
INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER}


def model_file(name: str = "scene.xml") -> str:
    """Path of a shipped MJCF file (`scene.xml` or `seat_rig.xml`)."""
    try:  # installed: the top-level models/ folder ships as the package seatrig.models
        path = resources.files("seatrig.models") / name
    except ModuleNotFoundError:  # running from a source checkout without installing
        path = Path(__file__).resolve().parents[1] / "models" / name
    if not path.is_file():
        raise SeatrigError(f"model file {name!r} is not in the installed package (seatrig.models)")
    return str(path)


def set_value(element, attribute: str, value: float) -> None:
    """Write `value` into a spec element's `attribute` (a joint's or tendon's stiffness or damping,
    a body's mass): the polynomial's first coefficient where MuJoCo keeps one."""
    current = getattr(element, attribute)
    if isinstance(current, np.ndarray):  # MuJoCo >= 3.3 keeps spring/damper polynomials
        new = np.zeros_like(current)
        new[0] = value
        setattr(element, attribute, new)
    else:
        setattr(element, attribute, value)


def build_spec(parameters: Parameters, timestep: float = 1e-3, integrator: str = "euler",
               eulerdamp: bool = True, scene: bool = True) -> mujoco.MjSpec:
    """The editable MjSpec with the parameters written in (not compiled): the scene (stage,
    lights, cameras, what videos draw) or, `scene=False`, the mechanism alone with nothing
    drawn (what simulations step)."""
    spec = mujoco.MjSpec.from_file(model_file("scene.xml" if scene else "seat_rig.xml"))
    find = {"body": spec.body, "joint": spec.joint, "tendon": spec.tendon}
    for kind, name, attribute, parameter in _WRITES:
        element = find[kind](name)
        if element is None:
            raise SeatrigError(f"the MJCF model has no {kind} named {name!r}")
        set_value(element, attribute, float(getattr(parameters, parameter)))
    # Slide-only bodies: rotational inertia never enters, but must be positive.
    for name in ("seat_frame", "backrest_body", "head_body"):
        spec.body(name).inertia = np.full(3, 1e-3)
    # Draw the buffer faces where the seat lug meets them: at u = +/- q_C.
    lug_half = spec.geom("seat_lug").size[0]
    for name, sign in (("buffer_front", 1.0), ("buffer_rear", -1.0)):
        geom = spec.geom(name)
        geom.pos = [sign * (parameters.q_C + lug_half + geom.size[0]), geom.pos[1], geom.pos[2]]
    if not scene:
        _keep_physics_only(spec)
    spec.option.timestep = timestep
    if integrator not in INTEGRATORS:
        raise SeatrigError(f"integrator {integrator!r} is not allowed: use one of {', '.join(INTEGRATORS)}")
    spec.option.integrator = INTEGRATORS[integrator]
    if not eulerdamp:
        spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    return spec


def _keep_physics_only(spec: mujoco.MjSpec) -> None:
    """The mechanism without what is only drawn: its geoms (massless, no contacts), sites,
    cameras and the drawn spring and damper tendons (no stiffness, no damping). MuJoCo
    computes them every step all the same (a quarter of a step's cost with MuJoCo 4.1); the
    dynamics, and so every number of a simulation, are those of the full model bit for bit."""
    for tendon in list(spec.tendons):
        if tendon.name in DRAWN_TENDONS:
            delete_element(spec, tendon)
    for element in (*spec.geoms, *spec.sites, *spec.cameras):
        delete_element(spec, element)


def delete_element(spec: mujoco.MjSpec, element) -> None:
    """Remove `element` (a body with what it holds, a geom, site, camera, tendon) from `spec`:
    `MjSpec.delete` where MuJoCo has it; before it (3.3.0, the floor), the element's own
    `delete`, and `MjSpec.detach_body` for a body."""
    if hasattr(spec, "delete"):
        spec.delete(element)
    elif isinstance(element, mujoco.MjsBody):
        spec.detach_body(element)
    else:
        element.delete()


@dataclasses.dataclass(frozen=True)
class Rig:
    """A compiled rig model and the addresses the simulation kernel needs."""

    model: mujoco.MjModel
    seat_qpos: int
    seat_dof: int
    backrest_qpos: int
    backrest_dof: int
    head_qpos: int
    head_dof: int
    platform_mocap: int


def _key(parameters: Parameters) -> tuple:
    return tuple(float(getattr(parameters, name)) for name in MODEL_PARAMETERS)


def build_rig(parameters: Parameters, timestep: float = 1e-3, integrator: str = "euler",
              eulerdamp: bool = True, scene: bool = True) -> Rig:
    """The compiled rig for these parameters; cached, so a worker compiles each body once."""
    if not (np.isfinite(timestep) and 0 < timestep <= 0.01):
        raise SeatrigError(f"timestep {timestep!r} s is not allowed: must be in (0, 0.01]")
    # cached by the values the model depends on (a Parameters object is not a cache key)
    return _build(_key(parameters), float(timestep), integrator, bool(eulerdamp), bool(scene))


@lru_cache(maxsize=32)
def _build(key: tuple, timestep: float, integrator: str, eulerdamp: bool, scene: bool) -> Rig:
    values = dict(zip(MODEL_PARAMETERS, key))
    parameters = Parameters.nominal().replace(**values)
    model = build_spec(parameters, timestep, integrator, eulerdamp, scene).compile()
    _check_written(model, parameters)
    joint = lambda name: model.joint(name)
    return Rig(model=model,
               seat_qpos=int(joint(SEAT_JOINT).qposadr[0]), seat_dof=int(joint(SEAT_JOINT).dofadr[0]),
               backrest_qpos=int(joint(BACKREST_JOINT).qposadr[0]), backrest_dof=int(joint(BACKREST_JOINT).dofadr[0]),
               head_qpos=int(joint(HEAD_JOINT).qposadr[0]), head_dof=int(joint(HEAD_JOINT).dofadr[0]),
               platform_mocap=int(model.body(PLATFORM_BODY).mocapid[0]))


def _check_written(model: mujoco.MjModel, parameters: Parameters) -> None:
    """The compiled model carries every body value of the parameters (no placeholder left)."""
    actual = {
        "m1": model.body("seat_frame").mass[0], "m2": model.body("backrest_body").mass[0],
        "m3": model.body("head_body").mass[0],
        "k2": model.jnt_stiffness[model.joint(BACKREST_JOINT).id],
        "c2": model.dof_damping[model.joint(BACKREST_JOINT).dofadr[0]],
        "k23": model.jnt_stiffness[model.joint(HEAD_JOINT).id],
        "c23": model.dof_damping[model.joint(HEAD_JOINT).dofadr[0]],
        "k12": model.tendon_stiffness[model.tendon(BODY_CONTACT_TENDON).id],
        "c12": model.tendon_damping[model.tendon(BODY_CONTACT_TENDON).id]}
    wrong = [name for name, value in actual.items() if not np.isclose(value, getattr(parameters, name), rtol=1e-12)]
    if wrong:
        raise RuntimeError(f"the compiled rig does not carry parameter(s) {', '.join(wrong)}: check _WRITES and the MJCF")

