"""The model's parameters: the paper's nominal values, their units and sources, the design
variables and their bounds, and validation.

Every number of docs/model.md §2-§7 lives here once. The MJCF model, the force laws, the
plots and the reports all read it from a `Parameters` object; nothing else keeps a copy.
Each modelling choice (docs/model.md §15) is a named field (a value or an option string).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Callable

from . import forces
from .errors import SeatrigError, finite, shown

#: Where each value comes from: the paper's table and the section of docs/model.md that
#: states the law it enters, its value and (for the restored ones) how it was restored.
BODY = "paper Table 1; docs/model.md §2"
SPRING = "paper Table 2; docs/model.md §3"
BUFFER = "paper Table 2; docs/model.md §4"
DAMPER = "paper Table 2; docs/model.md §5"
FRICTION = "paper Table 2; docs/model.md §6"
RESTORED = "paper Table 2 (exponent lost); docs/model.md §6, §7"


def _p(value, unit: str, description: str, source: str, check: tuple[str, Callable[[float], bool]]):
    """A documented parameter field: `check` is (human-readable rule, predicate)."""
    return field(default=value, metadata={"unit": unit, "description": description,
                                          "source": source, "rule": check[0], "ok": check[1]})


POSITIVE = ("> 0", lambda v: v > 0)
NON_NEGATIVE = (">= 0", lambda v: v >= 0)
UNIT_INTERVAL = ("in (0, 1]", lambda v: 0 < v <= 1)
#: The lightest mass allowed (kg): one gram, three orders of magnitude below any seat frame or
#: body segment (so a smaller value is a typo or a unit slip), and far above MuJoCo's floor for
#: the mass of a moving body (mjMINVAL, 1e-15 kg), below which the rig does not compile.
MIN_MASS_KG = 1e-3
MASS = (f">= {MIN_MASS_KG:g} kg", lambda v: v >= MIN_MASS_KG)

#: The allowed strings of the option fields.
OPTION_CHOICES: dict[str, tuple[str, ...]] = {
    "breakaway_sign": ("active_force", "velocity"),
    "hands_reference": ("inertial", "floor"),
}


@dataclass(frozen=True)
class Parameters:
    """All model parameters in SI units (m, kg, s, N).

    Build the paper's values with `Parameters.nominal()`, change design variables with
    `.with_design(d_s=..., d_o=..., l_o=..., delta_f=...)` and anything else with
    `.replace(name=value)`. Construction validates every field.
    """

    #: What its fields are called in messages, and the allowed strings of its option fields
    #: (class attributes, not fields; `check_fields`, `text_settings` and the parameters files use them).
    KIND = "parameter"
    option_choices = OPTION_CHOICES

    # Seated body and cushioned seat (docs/model.md §2)
    m1: float = _p(15.1, "kg", "seat upper frame mass", BODY, MASS)
    m2: float = _p(53.4, "kg", "body part in contact with the backrest", BODY, MASS)
    m3: float = _p(13.2, "kg", "body part not in contact with the backrest (head, upper trunk)", BODY, MASS)
    c12: float = _p(583.9, "N s/m", "damping seat frame - backrest body part", BODY, NON_NEGATIVE)
    c23: float = _p(208.4, "N s/m", "damping between the two body parts", BODY, NON_NEGATIVE)
    c2: float = _p(8.2, "N s/m", "damping of the hands on the steering wheel", BODY, NON_NEGATIVE)
    k12: float = _p(50735.0, "N/m", "stiffness seat frame - backrest body part", BODY, NON_NEGATIVE)
    k23: float = _p(1549.0, "N/m", "stiffness between the two body parts", BODY, NON_NEGATIVE)
    k2: float = _p(92.0, "N/m", "stiffness of the hands on the steering wheel", BODY, NON_NEGATIVE)
    # Helical spring (§3)
    D_s: float = _p(11.9e-3, "m", "mean coil diameter", SPRING, POSITIVE)
    G: float = _p(121e9, "N/m^2", "shear modulus of the spring wire", SPRING, POSITIVE)
    d_s: float = _p(1.8e-3, "m", "spring wire diameter (design variable)", SPRING, POSITIVE)
    n: float = _p(19.0, "-", "number of active coils", SPRING, POSITIVE)
    # End-stop buffer (§4)
    k_b1: float = _p(28e3, "N/m", "buffer linear stiffness", BUFFER, NON_NEGATIVE)
    k_b3: float = _p(4e8, "N/m^3", "buffer cubic stiffness", BUFFER, NON_NEGATIVE)
    q_C: float = _p(8e-3, "m", "free travel (buffer engagement)", BUFFER, POSITIVE)
    q_T: float = _p(10e-3, "m", "transition travel (cubic buffer term starts)", BUFFER, POSITIVE)
    # Hydraulic throttle damper (§5)
    A_A: float = _p(1.77e-4, "m^2", "piston area, side A (flow A->B, w < 0)", DAMPER, POSITIVE)
    A_B: float = _p(1.64e-4, "m^2", "piston area, side B (flow B->A, w > 0)", DAMPER, POSITIVE)
    d_o: float = _p(1.0e-3, "m", "orifice diameter (design variable)", DAMPER, POSITIVE)
    l_o: float = _p(13e-3, "m", "orifice length (design variable)", DAMPER, POSITIVE)
    alpha_o: float = _p(0.667, "-", "orifice flow coefficient", DAMPER, UNIT_INTERVAL)
    nu: float = _p(4.6e-5, "m^2/s", "kinematic viscosity of the oil", DAMPER, POSITIVE)
    rho: float = _p(890.0, "kg/m^3", "oil density", DAMPER, POSITIVE)
    zeta_turbulent: float = _p(1.8, "-", "constant turbulent loss coefficient (floor of zeta)",
                                  "paper eqs. 8-9; docs/model.md §5", POSITIVE)
    zeta_extra: float = _p(0.0, "-", "[choice] the extra '+' loss term lost in extraction; 0 leaves it out",
                           "docs/model.md §5", NON_NEGATIVE)
    # Friction (§6)
    delta_f: float = _p(1.0, "-", "friction reduction ratio (design variable)", FRICTION, UNIT_INTERVAL)
    F_fs: float = _p(150.0, "N", "static friction force", FRICTION, NON_NEGATIVE)
    v_s: float = _p(1e-3, "m/s", "[choice] stick/slip velocity (exponent restored)", RESTORED, POSITIVE)
    a_f: float = _p(2.45e3, "N/(m kg)", "[choice] k_f per suspended mass (exponent restored)",
                    RESTORED, NON_NEGATIVE)
    b_f: float = _p(161e3, "N/m", "[choice] k_f offset (exponent restored)", RESTORED, NON_NEGATIVE)
    beta_f: float = _p(2e3, "1/m", "Bouc-Wen shape parameter beta", FRICTION, POSITIVE)
    gamma_f: float = _p(2e3, "1/m", "Bouc-Wen shape parameter gamma (-beta < gamma <= beta)", FRICTION,
                        ("finite", lambda v: True))
    # Options ([choice]s that are not numbers)
    breakaway_sign: str = field(default="active_force", metadata={
        "unit": "", "source": "docs/model.md §6", "rule": "one of active_force, velocity",
        "description": "[choice] sign of the breakaway force: sgn(F_fa) (Karnopp) or sgn(w) (as extracted)"})
    delta_f_scales_static: bool = field(default=True, metadata={
        "unit": "", "source": "docs/model.md §6", "rule": "true or false",
        "description": "[choice] delta_f scales the static threshold as well as the kinetic force"})
    hands_reference: str = field(default="inertial", metadata={
        "unit": "", "source": "docs/model.md §2", "rule": "one of inertial, floor",
        "description": "[choice] k2, c2 (hands) act between m2 and the inertial frame or the floor"})

    def __post_init__(self):
        check_fields(self)
        # Relations between fields.
        if self.d_s >= self.D_s:
            raise SeatrigError(f"parameter d_s = {shown(self.d_s)} m is not allowed: the wire diameter must be "
                               f"smaller than the mean coil diameter D_s = {shown(self.D_s)} m")
        if self.q_T <= self.q_C:
            raise SeatrigError(f"parameter q_T = {shown(self.q_T)} m is not allowed: the transition travel must "
                               f"exceed the free travel q_C = {shown(self.q_C)} m")
        if not -self.beta_f < self.gamma_f <= self.beta_f:
            # the kinetic force is bounded by k_f / (beta_f + gamma_f): gamma_f = -beta_f lets it grow without end
            raise SeatrigError(f"parameter gamma_f = {shown(self.gamma_f)} 1/m is not allowed: Bouc-Wen needs "
                               f"|gamma_f| <= beta_f = {shown(self.beta_f)} 1/m and gamma_f > -beta_f for a bounded hysteresis")
        # The checks evaluate the laws' own code as plain Python (`_plain`): the first call of a
        # compiled law starts numba's machinery (about 1.3 s), which a seat that is only checked
        # (`seatrig --help`, a refused argument, a parameters file read) need not pay.
        try:
            rate = _plain(forces.spring_rate)(self.G, self.d_s, self.D_s, self.n)
        except (OverflowError, ZeroDivisionError):
            rate = math.nan
        if not (math.isfinite(rate) and rate > 0):
            raise SeatrigError(f"parameters d_s = {shown(self.d_s)} m, D_s, G, n give a spring rate of {shown(rate)} N/m: "
                               "it must be finite and > 0")
        try:  # the law's own coefficients, on the side of the larger piston area
            c_lam, k_extra, k_turb = _plain(forces.damper_coefficients)(1.0 if self.A_B >= self.A_A else -1.0,
                                                                        *self.damper_arguments())
        except (OverflowError, ZeroDivisionError):
            c_lam = k_extra = k_turb = math.nan
        if not (math.isfinite(k_extra) and math.isfinite(k_turb)):
            c_lam = math.nan
        if not (math.isfinite(c_lam) and c_lam > 0):
            raise SeatrigError(f"parameters d_o = {shown(self.d_o)} m, l_o, A_A, A_B give a damper coefficient of "
                               f"{shown(c_lam)} N s/m: it must be finite and > 0")
        if not (math.isfinite(self.friction_stiffness) and self.friction_stiffness > 0):
            raise SeatrigError("parameters a_f, b_f are not allowed: k_f = a_f (m1+m2+m3) + b_f must be finite and > 0")

    # --- construction -------------------------------------------------------------------
    @classmethod
    def nominal(cls) -> "Parameters":
        """The paper's nominal ("conventional") seat and seated subject."""
        return cls()

    def replace(self, **changes: Any) -> "Parameters":
        """A validated copy with the named fields changed (unknown names are refused)."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            raise SeatrigError(f"unknown parameter {unknown[0]!r}: allowed names are {', '.join(self.names())}")
        return dataclasses.replace(self, **changes)

    def with_design(self, **design: float) -> "Parameters":
        """A copy with design variables (d_s, d_o, l_o, delta_f) changed."""
        unknown = sorted(set(design) - set(DESIGN_VARIABLES))
        if unknown:
            raise SeatrigError(f"unknown design variable {unknown[0]!r}: allowed are {', '.join(DESIGN_VARIABLES)}")
        return self.replace(**design)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def describe(cls, name: str) -> dict[str, str]:
        """Unit, description, source and allowed range of one parameter."""
        for f in dataclasses.fields(cls):
            if f.name == name:
                return {"unit": f.metadata["unit"], "description": f.metadata["description"],
                        "source": f.metadata["source"], "rule": f.metadata["rule"]}
        raise SeatrigError(f"unknown parameter {name!r}")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "Parameters":
        return cls.nominal().replace(**values)

    def with_text_settings(self, settings: list[str]) -> "Parameters":
        """Apply `NAME=VALUE` strings (the CLI's `--set`), converting each value by its field type."""
        return text_settings(self, settings, "d_s=1.6e-3")

    def differences(self, other: "Parameters | None" = None) -> dict[str, Any]:
        """The fields whose value differs from `other`'s (default: the paper's seat), with this seat's values."""
        other = other or Parameters.nominal()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != getattr(other, f.name)}

    @property
    def seat_name(self) -> str:
        """How output names this seat: "the paper's seat" when every parameter is the paper's,
        else "your seat" (never "nominal" for both)."""
        return "the paper's seat" if not self.differences() else "your seat"

    def describe_differences(self, other: "Parameters | None" = None) -> str:
        """'m2=70 kg, F_fs=120 N': the differing fields on one line with their units."""
        parts = []
        for name, value in self.differences(other).items():
            unit = self.describe(name)["unit"]
            text = f"{value:.6g}" if isinstance(value, float) else str(value).lower() if isinstance(value, bool) else value
            parts.append(f"{name}={text}" + (f" {unit}" if unit and unit != "-" else ""))
        return ", ".join(parts)

    # --- derived quantities -------------------------------------------------------------
    @property
    def design(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in DESIGN_VARIABLES}

    @property
    def spring_rate(self) -> float:
        """Helical spring rate G d_s^4 / (8 D_s^3 n) in N/m (docs/model.md §3)."""
        return forces.spring_rate(self.G, self.d_s, self.D_s, self.n)

    def damper_arguments(self, **changes: float) -> tuple[float, ...]:
        """The damper's parameters in the order its laws take them (`forces.DAMPER_PARAMETERS`),
        with `changes` (by name) in place of this seat's values: `forces.damper_force(w, *args)`."""
        unknown = sorted(set(changes) - set(forces.DAMPER_PARAMETERS))
        if unknown:
            raise SeatrigError(f"{unknown[0]!r} is not a damper parameter: use one of {', '.join(forces.DAMPER_PARAMETERS)}")
        return tuple(float(changes[name]) if name in changes else getattr(self, name) for name in forces.DAMPER_PARAMETERS)

    @property
    def sliding_friction_force(self) -> float:
        """Steady sliding friction delta_f k_f / (beta_f + gamma_f) in N (docs/model.md §6)."""
        return self.delta_f * self.friction_stiffness / (self.beta_f + self.gamma_f)

    @property
    def suspended_mass(self) -> float:
        return self.m1 + self.m2 + self.m3

    @property
    def friction_stiffness(self) -> float:
        """Bouc-Wen stiffness k_f = a_f (m1 + m2 + m3) + b_f in N/m (docs/model.md §6)."""
        return self.a_f * self.suspended_mass + self.b_f


def check_fields(p) -> None:
    """Each field of parameters dataclass `p` against its metadata (an option against
    `p.option_choices`, a switch a bool, a number finite and within its rule): SeatrigError."""
    for f in dataclasses.fields(p):
        value = getattr(p, f.name)
        if f.name in p.option_choices:
            if value not in p.option_choices[f.name]:
                raise SeatrigError(f"parameter {f.name} = {shown(value)} is not allowed: "
                                   f"must be one of {', '.join(p.option_choices[f.name])}")
            continue
        if f.type in ("bool", bool):
            if not isinstance(value, bool):
                raise SeatrigError(f"parameter {f.name} = {shown(value)} is not allowed: must be true or false")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SeatrigError(f"parameter {f.name} = {shown(value)} is not allowed: must be a number "
                               f"({f.metadata['rule']}, {f.metadata['unit']})")
        unit, rule = f.metadata["unit"], f.metadata["rule"]
        if not finite(value) or not f.metadata["ok"](value):
            allowed = "finite" if rule == "finite" else f"finite and {rule}"
            raise SeatrigError(f"parameter {f.name} = {shown(value)} {unit} is not allowed: must be {allowed} "
                               f"({f.metadata['description']})".replace("  ", " "))


def text_settings(p, settings: list[str], example: str):
    """`p` (a parameters dataclass) with `NAME=VALUE` strings (the CLI's `--set`) applied, each
    value converted by its field's type; `example`: a valid item, for the message."""
    changes: dict[str, Any] = {}
    for item in settings:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name:
            raise SeatrigError(f"--set {item!r} is not NAME=VALUE (for example --set {example})")
        if name not in p.names():
            raise SeatrigError(f"unknown {p.KIND} {name!r} in --set: allowed names are {', '.join(p.names())}")
        changes[name] = _convert(name, text, getattr(p, name))
    return p.replace(**changes)


def _plain(law):
    """A compiled force law's Python function (itself where numba's JIT is disabled)."""
    return getattr(law, "py_func", law)


def _convert(name: str, text: str, current: Any) -> Any:
    if isinstance(current, bool):
        lowered = text.lower()
        if lowered in ("1", "true", "yes", "on"):
            return True
        if lowered in ("0", "false", "no", "off"):
            return False
        raise SeatrigError(f"parameter {name} = {text!r} is not allowed: must be true or false")
    if isinstance(current, str):
        return text
    try:
        return float(text)
    except ValueError:
        raise SeatrigError(f"parameter {name} = {text!r} is not a number") from None


#: The paper's decision variables x_d (docs/model.md §11), in this order.
DESIGN_VARIABLES: tuple[str, ...] = ("d_s", "d_o", "l_o", "delta_f")


@dataclass(frozen=True)
class DesignBounds:
    """Lower and upper bounds of the design variables in SI units (docs/model.md §11 defaults)."""

    lower: dict[str, float] = field(default_factory=lambda: {"d_s": 1.4e-3, "d_o": 0.7e-3, "l_o": 5e-3, "delta_f": 0.2})
    upper: dict[str, float] = field(default_factory=lambda: {"d_s": 2.2e-3, "d_o": 1.5e-3, "l_o": 30e-3, "delta_f": 1.0})

    def __post_init__(self):
        for name in DESIGN_VARIABLES:
            lo, hi = self.lower.get(name), self.upper.get(name)
            if lo is None or hi is None:
                raise SeatrigError(f"bounds for design variable {name!r} are missing")
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
                raise SeatrigError(f"bounds {name}={shown(lo)}:{shown(hi)} are not allowed: need finite LO < HI")
            for value in (lo, hi):  # each bound must itself be a valid parameter value
                try:
                    Parameters.nominal().with_design(**{name: value})
                except SeatrigError as exc:
                    raise SeatrigError(f"bounds {name}={shown(lo)}:{shown(hi)} are not allowed: {exc}") from None

    def with_text_bounds(self, items: list[str]) -> "DesignBounds":
        """Apply `NAME=LO:HI` strings (the CLI's `--bounds`)."""
        return DesignBounds(*text_bounds(items, self.lower, self.upper, DESIGN_VARIABLES, "d_s=1.4e-3:2.2e-3"))

    @property
    def variables(self) -> tuple[str, ...]:
        """The design variables these bounds are of, in their order (DESIGN_VARIABLES)."""
        return DESIGN_VARIABLES

    def to_dict(self) -> dict[str, list[float]]:
        return {name: [self.lower[name], self.upper[name]] for name in DESIGN_VARIABLES}


def text_bounds(items: list[str], lower: dict, upper: dict, variables: tuple[str, ...], example: str,
                where: str = "") -> tuple[dict, dict]:
    """(lower, upper) with `NAME=LO:HI` strings (the CLI's `--bounds`) applied over `variables`
    (`where`: whose variables, for the message; `example`: a valid item)."""
    lower, upper = dict(lower), dict(upper)
    for item in items:
        name, sep, rng = item.partition("=")
        lo_text, sep2, hi_text = rng.partition(":")
        if not sep or not sep2:
            raise SeatrigError(f"--bounds {item!r} is not NAME=LO:HI (for example --bounds {example})")
        name = name.strip()
        if name not in variables:
            raise SeatrigError(f"unknown design variable {name!r} in --bounds{where}: allowed are {', '.join(variables)}")
        try:
            lower[name], upper[name] = float(lo_text), float(hi_text)
        except ValueError:
            raise SeatrigError(f"--bounds {item!r}: LO and HI must be numbers") from None
    return lower, upper
