"""The vertical seat's parameters: values, units, sources and validation (docs/model.md §17).

In the style of `seatrig.parameters.Parameters`: every field is documented with its unit, a
description, its source and the rule it must meet. The horizontal paper's suspension (its
Table 2) gives the damper's and the friction's law values; where no open source gives a
value for a vertical seat the source says "assumption". The occupant is not a parameter of
the seat: it is chosen by name (`seatrig.vertical.occupants`) and passed alongside.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from .. import forces
from ..errors import SeatrigError, finite, shown
from ..parameters import (MASS, NON_NEGATIVE, POSITIVE, UNIT_INTERVAL, _p, _plain, check_fields, text_bounds,
                          text_settings)

ASSUMED = "assumption (no open source for a vertical seat); docs/model.md §17"
PAPER_DAMPER = "horizontal paper Table 2, used for the vertical damper; docs/model.md §5, §17"
PAPER_FRICTION = "horizontal paper Table 2, used for the vertical guide; docs/model.md §6, §17"
PAPER_RESTORED = "horizontal paper Table 2 (exponent restored); docs/model.md §7, §17"
FRICTION_RATIO = ("in [0, 1] (0: no friction)", lambda v: 0 <= v <= 1)
#: The allowed strings of the option fields.
OPTION_CHOICES: dict[str, tuple[str, ...]] = {"spring_type": ("coil", "air")}
#: Standard acceleration of gravity (m/s^2), the 3rd CGPM (1901) value.
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class VerticalParameters:
    """The vertical seat suspension in SI units (m, kg, s, N).

    u is the deflection from mid-stroke (seat up positive); the weight adjustment sets the
    spring's preload to the supported weight, so that the occupant rests at u = 0
    (`preload`). Build the defaults with `VerticalParameters()` and change fields with
    `.replace(name=value)`; construction validates every field.
    """

    KIND = "vertical seat parameter"  # (as Parameters: for messages, and its option strings)
    option_choices = OPTION_CHOICES

    m_frame: float = _p(15.1, "kg", "suspended seat mass (frame, cushion) moving with the seat",
                        "horizontal paper Table 1's upper frame, assumed for the vertical seat; docs/model.md §17", MASS)
    spring_rate: float = _p(10e3, "N/m", "coil spring rate at the seat (design variable)", ASSUMED, POSITIVE)
    spring_type: str = field(default="coil", metadata={
        "unit": "", "source": "docs/model.md §17", "rule": "one of coil, air",
        "description": "the suspension spring: a preloaded coil (spring_rate) or a levelled polytropic air spring"})
    air_area: float = _p(6e-3, "m^2", "air spring effective area", ASSUMED, POSITIVE)
    air_volume: float = _p(2e-3, "m^3", "air spring volume at mid-stroke (bellows and reservoir)", ASSUMED, POSITIVE)
    polytropic_index: float = _p(1.4, "-", "polytropic index of the air spring (1.4: adiabatic, 1: isothermal)",
                                 ASSUMED, ("in [1, 1.4]", lambda v: 1.0 <= v <= 1.4))
    atmosphere: float = _p(101325.0, "Pa", "ambient pressure", "standard atmosphere (ISO 2533); docs/model.md §17",
                           POSITIVE)
    q_C: float = _p(40e-3, "m", "free travel each side of mid-stroke (buffer engagement)", ASSUMED, POSITIVE)
    q_T: float = _p(50e-3, "m", "travel where the buffer's cubic term starts", ASSUMED, POSITIVE)
    k_b1: float = _p(28e3, "N/m", "buffer linear stiffness (both ends)", "horizontal paper Table 2's buffer; "
                     "docs/model.md §4, §17", NON_NEGATIVE)
    k_b3: float = _p(4e8, "N/m^3", "buffer cubic stiffness (both ends)", "horizontal paper Table 2's buffer; "
                     "docs/model.md §4, §17", NON_NEGATIVE)
    mounting_ratio: float = _p(0.7, "-", "damper rod velocity per seat velocity (lever ratio)", ASSUMED, POSITIVE)
    d_o: float = _p(1.0e-3, "m", "orifice diameter (design variable)", PAPER_DAMPER, POSITIVE)
    l_o: float = _p(13e-3, "m", "orifice length", PAPER_DAMPER, POSITIVE)
    A_A: float = _p(1.77e-4, "m^2", "piston area, side A (flow A->B, rod compressing)", PAPER_DAMPER, POSITIVE)
    A_B: float = _p(1.64e-4, "m^2", "piston area, side B (flow B->A, rod extending)", PAPER_DAMPER, POSITIVE)
    alpha_o: float = _p(0.667, "-", "orifice flow coefficient", PAPER_DAMPER, UNIT_INTERVAL)
    nu: float = _p(4.6e-5, "m^2/s", "kinematic viscosity of the oil", PAPER_DAMPER, POSITIVE)
    rho: float = _p(890.0, "kg/m^3", "oil density", PAPER_DAMPER, POSITIVE)
    zeta_turbulent: float = _p(1.8, "-", "constant turbulent loss coefficient (floor of zeta)", PAPER_DAMPER, POSITIVE)
    zeta_extra: float = _p(0.0, "-", "extra loss term (0 leaves it out, as §5)", PAPER_DAMPER, NON_NEGATIVE)
    delta_f: float = _p(0.3, "-", "friction reduction ratio (design variable; 0: no friction)", ASSUMED, FRICTION_RATIO)
    F_fs: float = _p(150.0, "N", "static friction force of the guide", PAPER_FRICTION, NON_NEGATIVE)
    v_s: float = _p(1e-3, "m/s", "stick/slip velocity", PAPER_RESTORED, POSITIVE)
    a_f: float = _p(2.45e3, "N/(m kg)", "Bouc-Wen k_f per suspended mass", PAPER_RESTORED, NON_NEGATIVE)
    b_f: float = _p(161e3, "N/m", "Bouc-Wen k_f offset", PAPER_RESTORED, NON_NEGATIVE)
    beta_f: float = _p(2e3, "1/m", "Bouc-Wen shape parameter beta", PAPER_FRICTION, POSITIVE)
    gamma_f: float = _p(2e3, "1/m", "Bouc-Wen shape parameter gamma (-beta < gamma <= beta)", PAPER_FRICTION,
                        ("finite", lambda v: True))
    gravity: float = _p(STANDARD_GRAVITY, "m/s^2", "acceleration of gravity", "standard gravity (3rd CGPM, 1901)",
                        POSITIVE)

    def __post_init__(self):
        check_fields(self)
        if self.q_T <= self.q_C:
            raise SeatrigError(f"parameter q_T = {shown(self.q_T)} m is not allowed: the transition travel must "
                               f"exceed the free travel q_C = {shown(self.q_C)} m")
        if not -self.beta_f < self.gamma_f <= self.beta_f:
            raise SeatrigError(f"parameter gamma_f = {shown(self.gamma_f)} 1/m is not allowed: Bouc-Wen needs "
                               f"-beta_f < gamma_f <= beta_f = {shown(self.beta_f)} 1/m")
        try:
            # the law's plain Python: a check need not start numba (as Parameters' checks)
            c = _plain(forces.mounted_damper_tangent)(0.0, self.mounting_ratio, *self.damper_arguments())
        except (OverflowError, ZeroDivisionError):
            c = math.nan
        if not (math.isfinite(c) and c > 0):
            raise SeatrigError(f"parameters d_o = {shown(self.d_o)} m, l_o, A_A, A_B, mounting_ratio give a damper "
                               f"coefficient of {shown(c)} N s/m: it must be finite and > 0")

    # --- construction -------------------------------------------------------------------
    def replace(self, **changes: Any) -> "VerticalParameters":
        """A validated copy with the named fields changed (unknown names are refused)."""
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            raise SeatrigError(f"unknown vertical seat parameter {unknown[0]!r}: allowed names are "
                               f"{', '.join(self.names())}")
        return dataclasses.replace(self, **{k: float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                                            for k, v in changes.items()})

    def with_design(self, **design: float) -> "VerticalParameters":
        """A copy with design variables (VERTICAL_DESIGN_VARIABLES) changed."""
        unknown = sorted(set(design) - set(VERTICAL_DESIGN_VARIABLES))
        if unknown:
            raise SeatrigError(f"unknown design variable {unknown[0]!r}: allowed are "
                               f"{', '.join(VERTICAL_DESIGN_VARIABLES)}")
        return self.replace(**design)

    def with_text_settings(self, settings: list[str]) -> "VerticalParameters":
        """Apply `NAME=VALUE` strings (the CLI's `--set`) by the vertical seat's names."""
        return text_settings(self, settings, "spring_rate=12e3")

    @classmethod
    def nominal(cls) -> "VerticalParameters":
        """The vertical seat of docs/model.md §17 (the defaults)."""
        return cls()

    def differences(self, other: "VerticalParameters | None" = None) -> dict[str, Any]:
        """The fields whose value differs from `other`'s (default: docs/model.md §17's seat)."""
        other = other or VerticalParameters()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != getattr(other, f.name)}

    @property
    def seat_name(self) -> str:
        """How output names this seat: "the §17 vertical seat" or "your seat"."""
        return "the §17 vertical seat" if not self.differences() else "your seat"

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def describe(cls, name: str) -> dict[str, str]:
        """Unit, description, source and allowed range of one parameter."""
        for f in dataclasses.fields(cls):
            if f.name == name:
                return {k: f.metadata[k] for k in ("unit", "description", "source", "rule")}
        raise SeatrigError(f"unknown vertical seat parameter {name!r}")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> "VerticalParameters":
        return cls().replace(**values)

    # --- derived quantities -------------------------------------------------------------
    @property
    def design(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in VERTICAL_DESIGN_VARIABLES}

    def damper_arguments(self) -> tuple[float, ...]:
        """The damper's parameters in the order its laws take them (`forces.DAMPER_PARAMETERS`)."""
        return tuple(float(getattr(self, name)) for name in forces.DAMPER_PARAMETERS)

    def preload(self, supported_mass: float) -> float:
        """The weight adjustment: the spring's push at mid-stroke (N) that carries
        `supported_mass` (kg: seat frame plus occupant), so that it rests at u = 0."""
        return supported_mass * self.gravity

    def air_gauge_pressure(self, supported_mass: float) -> float:
        """The air spring's levelling: its gauge pressure at mid-stroke (Pa) that carries
        `supported_mass` (kg) on the effective area."""
        return self.preload(supported_mass) / self.air_area

    def mid_stroke_rate(self, supported_mass: float) -> float:
        """The spring's rate at mid-stroke (N/m) with `supported_mass` (kg) on it: spring_rate for
        the coil, n p0 A^2 / V0 for the levelled air spring (p0 absolute)."""
        if self.spring_type == "coil":
            return self.spring_rate
        return forces.air_spring_tangent(0.0, self.air_gauge_pressure(supported_mass), self.air_area,
                                         self.air_volume, self.polytropic_index, self.atmosphere)

    def friction_stiffness(self, supported_mass: float) -> float:
        """Bouc-Wen stiffness k_f = a_f M + b_f (N/m) for the supported mass M (docs/model.md §6)."""
        return self.a_f * supported_mass + self.b_f


#: The vertical seat's design variables for optimisation.
VERTICAL_DESIGN_VARIABLES: tuple[str, ...] = ("spring_rate", "d_o", "delta_f")


@dataclass(frozen=True)
class VerticalDesignBounds:
    """Bounds of the vertical design variables in SI units ([choice], docs/model.md §17)."""

    lower: dict[str, float] = field(default_factory=lambda: {"spring_rate": 4e3, "d_o": 0.7e-3, "delta_f": 0.2})
    upper: dict[str, float] = field(default_factory=lambda: {"spring_rate": 30e3, "d_o": 1.5e-3, "delta_f": 1.0})

    def __post_init__(self):
        for name in VERTICAL_DESIGN_VARIABLES:
            lo, hi = self.lower.get(name), self.upper.get(name)
            if lo is None or hi is None:
                raise SeatrigError(f"bounds for design variable {name!r} are missing")
            if not (finite(lo) and finite(hi)) or lo >= hi:
                raise SeatrigError(f"bounds {name}={shown(lo)}:{shown(hi)} are not allowed: need finite LO < HI")
            for value in (lo, hi):
                VerticalParameters().with_design(**{name: value})

    @property
    def variables(self) -> tuple[str, ...]:
        """The design variables these bounds are of, in their order (VERTICAL_DESIGN_VARIABLES)."""
        return VERTICAL_DESIGN_VARIABLES

    def with_text_bounds(self, items: list[str]) -> "VerticalDesignBounds":
        """Apply `NAME=LO:HI` strings (the CLI's `--bounds`), as `DesignBounds.with_text_bounds`."""
        return VerticalDesignBounds(*text_bounds(items, self.lower, self.upper, VERTICAL_DESIGN_VARIABLES,
                                                 "spring_rate=5e3:20e3", " of the vertical seat"))

    def to_dict(self) -> dict[str, list[float]]:
        return {name: [self.lower[name], self.upper[name]] for name in VERTICAL_DESIGN_VARIABLES}
