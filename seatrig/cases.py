"""Load cases: operators and floors a seat must work for (beyond the paper's one subject).

A `LoadCase` pairs a body (the docs/model.md §2 values in a `Parameters`) with an excitation.
Built in: the paper's subject and a light and a heavy operator derived from it by
**mass scaling at constant natural frequencies and damping ratios**: every body mass is
multiplied by s = M_operator / M_reference, every body stiffness and damping by the same s,
so sqrt(k/m) and c / (2 sqrt(k m)) of each body element are unchanged. This is the usual
reading of measured apparent masses normalised by the subject's static mass, which collapse
to one curve for fore-and-aft vibration (Fairley and Griffin, "The apparent mass of the
seated human body in the fore-and-aft and lateral directions", J. Sound Vib. 139(2), 1990,
299-306; and for vertical, J. Biomech. 22(2), 1989, 81-94).

Limits of the rule: real heavier subjects tend to have slightly lower resonance frequencies
and different posture and backrest contact; the seat frame m1 is not scaled (it is part of
the seat), so the coupled system's modes do move with s; the paper does not give its
subject's mass, so `REFERENCE_OPERATOR_MASS_KG` is an assumption (override it per case with
`mass_ratio`). ISO 7096 tests a light (52-55 kg) and a heavy (98-103 kg) operator.

Cases are described in TOML (schema in `load_cases`).
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

from .errors import SeatrigError, finite, shown
from .files import read_input_text
from .excitation import GENERATORS, Excitation, default_excitation, load_csv
from .parameters import Parameters

#: The paper's subject, assumed (the paper gives no subject mass) (kg).
REFERENCE_OPERATOR_MASS_KG = 75.0
#: ISO 7096's test operators (kg): the middle of the light and heavy mass windows.
OPERATOR_MASSES_KG = {"paper": REFERENCE_OPERATOR_MASS_KG, "light": 53.5, "heavy": 100.5}
BODY_MASSES = ("m2", "m3")
BODY_COEFFICIENTS = ("k12", "k23", "k2", "c12", "c23", "c2")
SCHEMA_VERSION = 1


@dataclasses.dataclass(frozen=True)
class LoadCase:
    name: str
    parameters: Parameters
    excitation: Excitation
    weight: float = 1.0
    description: str = ""


def scale_operator(parameters: Parameters, mass_ratio: float) -> Parameters:
    """The body scaled by `mass_ratio` at constant natural frequencies and damping ratios."""
    if not (isinstance(mass_ratio, (int, float)) and finite(mass_ratio) and 0.2 <= mass_ratio <= 5.0):
        raise SeatrigError(f"mass_ratio = {shown(mass_ratio)} is not allowed: must be in [0.2, 5]")
    return parameters.replace(**{name: getattr(parameters, name) * mass_ratio for name in BODY_MASSES + BODY_COEFFICIENTS})


def builtin_cases(parameters: Parameters, excitation: Excitation) -> list[LoadCase]:
    """The paper's subject and ISO 7096's light and heavy operators on one excitation."""
    return [LoadCase(name, scale_operator(parameters, mass / REFERENCE_OPERATOR_MASS_KG), excitation,
                     description=f"{name} operator, {mass:g} kg (body scaled x{mass / REFERENCE_OPERATOR_MASS_KG:.3f})")
            for name, mass in OPERATOR_MASSES_KG.items()]


_CASE_KEYS = {"name", "operator", "mass_ratio", "body", "excitation", "weight"}
_EXCITATION_KEYS = {"file", "kind"}


def load_cases(path: str | Path, parameters: Parameters | None = None) -> list[LoadCase]:
    """Read load cases from TOML.

    Schema (version 1)::

        version = 1
        [[case]]
        name = "light"                 # required, unique
        operator = "light"             # optional: paper | light | heavy (built-in scaling)
        mass_ratio = 0.7               # optional instead of operator: any scaling s
        weight = 1.0                   # optional, for the weighted-mean objective (> 0)
        [case.body]                    # optional: explicit docs/model.md §2 values (after scaling)
        m2 = 40.0
        [case.excitation]              # optional (default: the default excitation)
        file = "floor.csv"             # a CSV (relative to the TOML file), or
        kind = "band_limited_noise"    # a generator with its arguments:
        rms_acceleration = 1.5         #   band_limited_noise, sine, triangle, swept_sine
        seed = 3

    Every error names the file, the case and the key.
    """
    path = Path(path)
    base = parameters or Parameters.nominal()
    text = read_input_text(path, "cases file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SeatrigError(f"cases file {path} is not valid TOML: {exc}") from None
    where = f"cases file {path}"
    unknown = set(data) - {"version", "case"}
    if unknown:
        raise SeatrigError(f"{where}: unknown top-level key {sorted(unknown)[0]!r} (allowed: version, case)")
    if data.get("version", SCHEMA_VERSION) != SCHEMA_VERSION:
        raise SeatrigError(f"{where}: version {data.get('version')!r} is not supported (this seatrig reads version {SCHEMA_VERSION})")
    entries = data.get("case")
    if not isinstance(entries, list) or not entries:
        raise SeatrigError(f"{where} has no [[case]] tables: at least one case is needed")
    cases, names = [], set()
    for i, entry in enumerate(entries, start=1):
        if not isinstance(entry, dict):
            raise SeatrigError(f"{where}: case {i} is not a table")
        name = entry.get("name")
        if not isinstance(name, str) or not name.strip():
            raise SeatrigError(f"{where}: case {i} needs a name (a non-empty string)")
        here = f"{where}, case {name!r}"
        if name in names:
            raise SeatrigError(f"{here}: the name is used twice")
        names.add(name)
        unknown = set(entry) - _CASE_KEYS
        if unknown:
            raise SeatrigError(f"{here}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(sorted(_CASE_KEYS))})")
        if "operator" in entry and "mass_ratio" in entry:
            raise SeatrigError(f"{here}: give operator or mass_ratio, not both")
        p = base
        if "operator" in entry:
            op = entry["operator"]
            if op not in OPERATOR_MASSES_KG:
                raise SeatrigError(f"{here}: operator {op!r} is not one of {', '.join(OPERATOR_MASSES_KG)}")
            p = scale_operator(p, OPERATOR_MASSES_KG[op] / REFERENCE_OPERATOR_MASS_KG)
        elif "mass_ratio" in entry:
            try:
                p = scale_operator(p, entry["mass_ratio"])
            except SeatrigError as exc:
                raise SeatrigError(f"{here}: {exc}") from None
        body = entry.get("body", {})
        if not isinstance(body, dict):
            raise SeatrigError(f"{here}: body must be a table of docs/model.md §2 values")
        allowed = set(BODY_MASSES + BODY_COEFFICIENTS + ("m1",))
        bad = set(body) - allowed
        if bad:
            raise SeatrigError(f"{here}: body key {sorted(bad)[0]!r} is not a body parameter (allowed: {', '.join(sorted(allowed))})")
        try:
            # (an integer beyond a float stays an integer: Parameters refuses it in one line)
            p = p.replace(**{k: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and finite(v) else v
                             for k, v in body.items()})
        except SeatrigError as exc:
            raise SeatrigError(f"{here}: {exc}") from None
        weight = entry.get("weight", 1.0)
        if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not (finite(weight) and weight > 0):
            raise SeatrigError(f"{here}: weight = {shown(weight)} must be a finite number > 0")
        excitation = _case_excitation(entry.get("excitation"), path.parent, here)
        cases.append(LoadCase(name, p, excitation, float(weight), entry.get("operator", "")))
    return cases


def _case_excitation(spec, folder: Path, here: str) -> Excitation:
    if spec is None:
        return default_excitation()
    if not isinstance(spec, dict):
        raise SeatrigError(f"{here}: excitation must be a table (file = ... or kind = ...)")
    if ("file" in spec) == ("kind" in spec):
        raise SeatrigError(f"{here}: excitation needs exactly one of file or kind")
    if "file" in spec:
        if set(spec) != {"file"}:
            raise SeatrigError(f"{here}: an excitation file takes no other keys")
        return load_csv(folder / spec["file"], sample_rate=1000.0)
    kind = spec["kind"]
    if kind not in GENERATORS:
        raise SeatrigError(f"{here}: excitation kind {kind!r} is not one of {', '.join(GENERATORS)}")
    args = {k: v for k, v in spec.items() if k != "kind"}
    try:
        return GENERATORS[kind](**args)
    except (SeatrigError, TypeError, OverflowError) as exc:  # (a bad value, a wrong key or type)
        raise SeatrigError(f"{here}: excitation {kind}: {exc}") from None
