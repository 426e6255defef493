"""Occupants of the vertical seat, chosen by name, and ISO 5982's seat-to-head curve
(docs/model.md §17).

An occupant is a rigid mass that moves with the cushion plus up to two sprung masses, each on
its own spring and damper to the cushion (in parallel). `rigid75` is the damping test's inert
75 kg mass; `giacomin` the one-mass model whose mass, stiffness and damping scale with body mass
(Giacomin 2007 as reproduced in the literature); `wei_griffin` a two-mass model in the form of
Wei and Griffin (1998). `transmissibility` is the linear cushion-to-"head" response on a rigid
seat, to compare with ISO 5982:2001's mean seat-to-head curve (`iso5982_transmissibility`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import SeatrigError, finite, shown

#: ISO 5982:2001 Annex C mean seat-to-head transmissibility (49-93 kg, no backrest), as
#: reproduced: H(s) = GAIN prod(s^2 + a s + b) / prod(s^2 + c s + d) with s = j f (f in Hz).
ISO5982_GAIN = 275.0
ISO5982_NUMERATOR = ((13.16, 149.65), (4.24, 38.0), (3.62, 9.83))
ISO5982_DENOMINATOR = ((28.21, 324.0), (10.69, 121.0), (3.67, 30.25), (3.78, 12.96))
#: The band the occupants are compared with ISO 5982 over (Hz), and its points (log spaced).
COMPARISON_BAND_HZ = (0.5, 20.0)
COMPARISON_POINTS = 200
#: Reference body mass (kg) of the scaled models, and the damping test's inert mass.
DEFAULT_BODY_MASS_KG = 75.0
INERT_MASS_KG = 75.0


def iso5982_transmissibility(f) -> np.ndarray:
    """ISO 5982:2001 Annex C mean seat-to-head transmissibility (complex) at f (Hz)."""
    s = 1j * np.asarray(f, float)
    num = ISO5982_GAIN * np.prod([s ** 2 + a * s + b for a, b in ISO5982_NUMERATOR], axis=0)
    den = np.prod([s ** 2 + c * s + d for c, d in ISO5982_DENOMINATOR], axis=0)
    return num / den


@dataclasses.dataclass(frozen=True)
class Occupant:
    """A rigid mass on the cushion plus sprung masses (each k, c to the cushion, in parallel).

    `head` is the index of the sprung mass whose response stands for the head in the seat-to-head
    comparison (None: no sprung mass, the whole occupant moves with the cushion).
    """

    name: str
    rigid_mass: float                     #: kg, moves with the cushion
    masses: tuple[float, ...] = ()        #: kg, sprung masses
    stiffnesses: tuple[float, ...] = ()   #: N/m, each to the cushion
    dampings: tuple[float, ...] = ()      #: N s/m, each to the cushion
    head: int | None = None
    source: str = ""

    def __post_init__(self):
        if not (len(self.masses) == len(self.stiffnesses) == len(self.dampings) <= 2):
            raise SeatrigError(f"occupant {self.name!r}: masses, stiffnesses and dampings must pair up (at most 2)")
        for m in (self.rigid_mass, *self.masses):
            if not (finite(m) and m >= 0):
                raise SeatrigError(f"occupant {self.name!r}: mass {shown(m)} kg must be finite and >= 0")
        for value in (*self.stiffnesses, *self.masses):
            if not (finite(value) and value > 0):
                raise SeatrigError(f"occupant {self.name!r}: sprung masses and stiffnesses must be finite and > 0")
        for value in self.dampings:
            if not (finite(value) and value >= 0):
                raise SeatrigError(f"occupant {self.name!r}: dampings must be finite and >= 0")

    @property
    def total_mass(self) -> float:
        """All the mass the seat carries (kg)."""
        return self.rigid_mass + sum(self.masses)

    def transmissibility(self, f) -> np.ndarray:
        """Cushion-to-head transmissibility (complex) on a rigid seat at f (Hz): the head mass's
        (k + j w c) / (k - m w^2 + j w c); 1 for a rigid occupant."""
        w = 2 * np.pi * np.asarray(f, float)
        if self.head is None:
            return np.ones_like(w, dtype=complex)
        m, k, c = self.masses[self.head], self.stiffnesses[self.head], self.dampings[self.head]
        return (k + 1j * w * c) / (k - m * w ** 2 + 1j * w * c)

    def apparent_mass(self, f) -> np.ndarray:
        """Apparent mass (complex, kg) on a rigid seat at f (Hz): force on the seat / its acceleration."""
        w = 2 * np.pi * np.asarray(f, float)
        total = np.full(w.shape, self.rigid_mass, dtype=complex)
        for m, k, c in zip(self.masses, self.stiffnesses, self.dampings):
            total += m * (k + 1j * w * c) / (k - m * w ** 2 + 1j * w * c)
        return total

    def iso5982_deviation(self) -> dict:
        """How far the transmissibility's magnitude is from ISO 5982's mean curve's over
        COMPARISON_BAND_HZ (COMPARISON_POINTS log-spaced frequencies): the RMS and the largest
        absolute difference of the magnitudes, and the model's and ISO's peaks."""
        f = np.geomspace(*COMPARISON_BAND_HZ, COMPARISON_POINTS)
        model, iso = np.abs(self.transmissibility(f)), np.abs(iso5982_transmissibility(f))
        d = model - iso
        return {"rms": float(np.sqrt(np.mean(d ** 2))), "max": float(np.max(np.abs(d))),
                "peak_hz": float(f[np.argmax(model)]), "peak": float(np.max(model)),
                "iso_peak_hz": float(f[np.argmax(iso)]), "iso_peak": float(np.max(iso))}

    def describe(self) -> dict:
        return {"name": self.name, "total_mass": self.total_mass, "rigid_mass": self.rigid_mass,
                "masses": list(self.masses), "stiffnesses": list(self.stiffnesses), "dampings": list(self.dampings),
                "source": self.source}


def rigid75() -> Occupant:
    """The damping test's rigid inert 75 kg mass (ISO 10326-1 style test mass)."""
    return Occupant("rigid75", INERT_MASS_KG, source="a rigid inert mass: the damping test's 75 kg")


def giacomin(body_mass: float = DEFAULT_BODY_MASS_KG) -> Occupant:
    """Giacomin (2007)'s one-mass model scaled with body mass M (kg), as reproduced in the
    literature: m = 0.6949 M^1.0485 kg, k = 6701.58 M^0.47 N/m, c = 63.45 M^0.74 N s/m; the rest
    of M (M - m) sits rigidly on the cushion. The original was not available to check."""
    if not (finite(body_mass) and 30.0 <= body_mass <= 200.0):
        raise SeatrigError(f"body mass {shown(body_mass)} kg is not allowed for occupant giacomin: must be in [30, 200]")
    m = 0.6949 * body_mass ** 1.0485
    return Occupant("giacomin", body_mass - m, (m,), (6701.58 * body_mass ** 0.47,), (63.45 * body_mass ** 0.74,),
                    head=0, source="Giacomin 2007 as reproduced in the literature (original not checked)")


#: Wei and Griffin (1998)'s two-mass model: values as recalled from secondary literature for
#: their mean subject, NOT verified against the paper (unavailable here): an assumption.
WEI_GRIFFIN = {"m1": 33.4, "k1": 35776.0, "c1": 761.0, "m2": 10.7, "k2": 38374.0, "c2": 458.0}


def wei_griffin(body_mass: float = DEFAULT_BODY_MASS_KG) -> Occupant:
    """A two-mass model in the form of Wei and Griffin (1998, J. Sound Vib. 212(5)): two sprung
    masses in parallel on the cushion (WEI_GRIFFIN, an assumption: not verified against the
    paper) plus the rest of the body mass rigid on the cushion; m1 stands for the head."""
    sprung = WEI_GRIFFIN["m1"] + WEI_GRIFFIN["m2"]
    if not (finite(body_mass) and sprung < body_mass <= 200.0):
        raise SeatrigError(f"body mass {shown(body_mass)} kg is not allowed for occupant wei_griffin: "
                           f"must exceed its sprung {sprung:g} kg and be at most 200")
    g = WEI_GRIFFIN
    return Occupant("wei_griffin", body_mass - sprung, (g["m1"], g["m2"]), (g["k1"], g["k2"]), (g["c1"], g["c2"]),
                    head=0, source="form of Wei & Griffin 1998; values an assumption (recalled, not verified)")


#: The occupants by name: each a function of the body mass (kg; rigid75 takes none).
OCCUPANTS = {"rigid75": rigid75, "giacomin": giacomin, "wei_griffin": wei_griffin}


#: The occupants whose model is one fixed mass (their body mass cannot be chosen).
FIXED_MASS = ("rigid75",)


def scales_with_body_mass(name: str) -> bool:
    """Whether the occupant `name` (OCCUPANTS) takes a body mass (rigid75 is 75 kg)."""
    return name in OCCUPANTS and name not in FIXED_MASS


def occupant(name: str, body_mass: float | None = None) -> Occupant:
    """The occupant called `name` (OCCUPANTS), scaled to `body_mass` (kg) where it scales."""
    make = OCCUPANTS.get(name) if isinstance(name, str) else None
    if make is None:
        raise SeatrigError(f"unknown occupant {shown(name)}: allowed are {', '.join(OCCUPANTS)}")
    if not scales_with_body_mass(name):
        if body_mass is not None and body_mass != INERT_MASS_KG:
            raise SeatrigError(f"occupant rigid75 is {INERT_MASS_KG:g} kg: a body mass of {shown(body_mass)} kg does not apply")
        return make()
    return make(DEFAULT_BODY_MASS_KG if body_mass is None else body_mass)
