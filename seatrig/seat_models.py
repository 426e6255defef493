"""The seat models a design command can run: `--model horizontal` (the paper's fore-aft seat,
the default) and `--model vertical` (docs/model.md §17), each a `SeatModel`.

A `SeatModel` is what the evaluation, the searches (`optimize`, `pareto`), `compare` and
`robustness` need to know of a seat, and nothing more:

- its parameters (`nominal()`, `parameters_from(path, settings)`: a parameters file and
  `--set` items), its design variables (`variables`) and their bounds (`bounds()`,
  `bounds_from(items)`: `--bounds`);
- `simulate(parameters, excitation, timestep)`: one run as a `ModelRun`, the criteria
  surface every model shares (criterion, VDV ratio, travel, max |u|, buffer contact,
  `summary()`);
- `evaluation`: the callable the batch evaluator runs for one design, with the signature of
  `evaluation.evaluate_design` (which is the horizontal model's own);
- the criterion: `criterion` names it and `weighting` its ISO 2631-1 curve. The search
  minimises a transmissibility of weighted RMS accelerations, seat over floor, held in the
  evaluation records' `tfe` field: W_d-weighted for the horizontal seat (the paper's TFE),
  W_k-weighted for the vertical one, which is SEAT / 100 (ISO 10326-1's SEAT value in %,
  as `seat-test` reports it). The VDV ratio (`--criterion vdv`) uses the same weighting.

`seat_model(name, occupant=...)` gives one by name; the vertical seat carries its occupant
(`seatrig.vertical.occupants`), which is not a seat parameter, and optionally its body mass
(`body_mass`, kg; None: the occupant's own 75 kg, as every command takes it; `seatrig
explore`'s body-mass slider sets it). `describe()` is what the result files and the
journals record as "model", so that a resume refuses a journal of the other model (or of
another occupant).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, Callable

from .errors import SeatrigError, SimulationDiverged

#: The models by name; the first is the default.
MODEL_NAMES = ("horizontal", "vertical")
DEFAULT_MODEL = "horizontal"


@dataclasses.dataclass(frozen=True)
class ModelRun:
    """One simulated run of any model, by the criteria the commands compare: `criterion`
    (the weighted RMS transmissibility seat/floor: the `tfe` of the records), `vdv_ratio`,
    `travel` (m), `max_deflection` (max |u|, m), `buffer_contact`, and `result`: the model's
    own result object (`SimulationResult`, `VerticalResult`)."""

    criterion: float
    vdv_ratio: float
    travel: float
    max_deflection: float
    buffer_contact: bool
    result: Any

    def summary(self) -> dict:
        """The model's own summary (`result.summary()`)."""
        return self.result.summary()


class SeatModel:
    """One seat model (see the module docstring). Subclasses fill in the attributes and the
    methods; nothing outside this module asks which model it has."""

    name: str = ""
    #: What the criterion is called in output, and its weighting (ISO 2631-1 curve)
    criterion: str = ""
    weighting: str = ""
    #: The design variables, in the order the search's unit box has them
    variables: tuple[str, ...] = ()
    #: The design variables' units (result files' `units`)
    units: dict[str, str] = {}
    occupant: str | None = None

    def nominal(self):
        raise NotImplementedError

    def bounds(self):
        raise NotImplementedError

    def bounds_from(self, items: list[str]):
        """The default bounds with the `--bounds NAME=LO:HI` items applied."""
        return self.bounds().with_text_bounds(items)

    def parameters_from(self, path, settings: list[str]) -> tuple[Any, dict[str, str]]:
        """The seat of parameters file `path` (None: the nominal seat) with the `--set`
        items applied, and where each stated parameter came from ({name: path or "--set"})."""
        raise NotImplementedError

    def simulate(self, parameters, excitation, timestep: float) -> ModelRun:
        raise NotImplementedError

    @property
    def evaluation(self) -> Callable:
        """The callable the batch evaluator runs (signature of `evaluation.evaluate_design`)."""
        raise NotImplementedError

    def engineering(self, parameters: dict | None) -> dict | None:
        """What a design stands for in engineering figures, where the model has them."""
        return None

    #: The keys of `engineering`'s figures, in the order they are shown (pareto.csv's columns)
    engineering_keys: tuple[str, ...] = ()
    #: What the moving base is called in output (the rig's floor, the vertical seat's platform)
    floor: str = "floor"

    def write_parameters(self, path, values: dict, header) -> None:
        """A parameters file of the whole seat (`values`: every parameter), checked first."""
        raise NotImplementedError

    def describe(self) -> dict:
        """What result files and journal headers record as "model"."""
        out = {"name": self.name, "criterion": self.criterion, "weighting": self.weighting,
               "design_variables": list(self.variables)}
        if self.occupant is not None:
            out["occupant"] = self.occupant
        return out

    def __eq__(self, other) -> bool:
        return isinstance(other, SeatModel) and self.describe() == other.describe()

    def __hash__(self) -> int:
        return hash((self.name, self.occupant, getattr(self, "body_mass", None)))

    def __repr__(self) -> str:
        mass = getattr(self, "body_mass", None)
        occupant = f"{self.occupant}{f', {mass:g} kg' if mass is not None else ''}" if self.occupant else ""
        return f"<SeatModel {self.name}{f' ({occupant})' if occupant else ''}>"


class HorizontalModel(SeatModel):
    """The paper's fore-aft seat (`seatrig.parameters`, `seatrig.simulation`)."""

    name = "horizontal"
    criterion = "TFE"
    weighting = "Wd"
    units = {"d_s": "m", "d_o": "m", "l_o": "m", "delta_f": "-"}

    @property
    def variables(self):
        from .parameters import DESIGN_VARIABLES
        return DESIGN_VARIABLES

    def nominal(self):
        from .parameters import Parameters
        return Parameters.nominal()

    def bounds(self):
        from .parameters import DesignBounds
        return DesignBounds()

    def parameters_from(self, path, settings):
        from .parameters import Parameters
        base, sources = Parameters.nominal(), {}
        if path:
            from .parameter_files import read_any
            loaded = read_any(path)
            base = loaded.parameters
            sources.update((name, str(path)) for name in loaded.stated)
        p = base.with_text_settings(settings)
        sources.update((item.partition("=")[0].strip(), "--set") for item in settings)
        return p, sources

    def simulate(self, parameters, excitation, timestep):
        from .simulation import simulate
        r = simulate(parameters, excitation, timestep)
        return ModelRun(float(r.tfe), float(r.vdv_ratio), float(r.travel), float(abs(r.u).max()),
                        bool(r.buffer_contact), r)

    @property
    def evaluation(self):
        from .evaluation import evaluate_design
        return evaluate_design

    def write_parameters(self, path, values, header):
        from . import parameter_files
        parameter_files.write(path, values, header)

    def engineering(self, parameters):
        if parameters is None:
            return None
        from .engineering import engineering_figures
        from .parameters import Parameters
        return engineering_figures(Parameters.from_dict(parameters))

    @property
    def engineering_keys(self):
        from .engineering import KEYS
        return KEYS


class VerticalModel(SeatModel):
    """The vertical seat of docs/model.md §17 with its occupant (`seatrig.vertical`)."""

    name = "vertical"
    criterion = "SEAT/100"
    weighting = "Wk"
    units = {"spring_rate": "N/m", "d_o": "m", "delta_f": "-"}

    def __init__(self, occupant: str = "giacomin", body_mass: float | None = None):
        from .vertical.occupants import OCCUPANTS, occupant as occupant_named
        if not isinstance(occupant, str) or occupant not in OCCUPANTS:
            raise SeatrigError(f"unknown occupant {occupant!r}: allowed are {', '.join(OCCUPANTS)}")
        self.occupant = occupant
        #: The occupant's body mass (kg), None for its own (`occupants.DEFAULT_BODY_MASS_KG`)
        self.body_mass = None if body_mass is None else float(body_mass)
        occupant_named(occupant, self.body_mass)  # a mass the occupant cannot take is refused here

    @property
    def person(self):
        """The `Occupant` on the seat (`occupants.occupant(occupant, body_mass)`)."""
        from .vertical.occupants import occupant
        return occupant(self.occupant, self.body_mass)

    def with_body_mass(self, body_mass: float | None) -> "VerticalModel":
        """This model with the occupant at `body_mass` (kg; its own mass gives body_mass None)."""
        from .vertical.occupants import DEFAULT_BODY_MASS_KG
        return VerticalModel(self.occupant, None if body_mass in (None, DEFAULT_BODY_MASS_KG) else body_mass)

    def describe(self) -> dict:
        out = super().describe()
        if self.body_mass is not None:
            out["body_mass"] = self.body_mass
        return out

    @property
    def variables(self):
        from .vertical.parameters import VERTICAL_DESIGN_VARIABLES
        return VERTICAL_DESIGN_VARIABLES

    def nominal(self):
        from .vertical.parameters import VerticalParameters
        return VerticalParameters.nominal()

    def bounds(self):
        from .vertical.parameters import VerticalDesignBounds
        return VerticalDesignBounds()

    def parameters_from(self, path, settings):
        from .vertical.parameters import VerticalParameters
        base, sources = VerticalParameters.nominal(), {}
        if path:
            base = read_vertical_parameters(path)
            sources.update((name, str(path)) for name in base.differences())
        p = base.with_text_settings(settings)
        sources.update((item.partition("=")[0].strip(), "--set") for item in settings)
        return p, sources

    def simulate(self, parameters, excitation, timestep):
        from .vertical.simulation import simulate_vertical
        r = simulate_vertical(parameters, self.occupant if self.body_mass is None else self.person, excitation,
                              timestep)
        return ModelRun(r.seat_percent / 100.0, vertical_vdv_ratio(r), float(r.travel), float(abs(r.u).max()),
                        bool(r.buffer_contact), r)

    @property
    def evaluation(self):
        return ModelEvaluation(self)

    floor = "platform"

    def engineering(self, parameters):
        """`vertical.engineering.engineering_figures` of the seat (a dict of its parameters)
        with this model's occupant on it (its body mass sets the preload)."""
        if parameters is None:
            return None
        from .vertical.engineering import engineering_figures
        from .vertical.parameters import VerticalParameters
        return engineering_figures(VerticalParameters.from_dict(parameters), self.person)

    @property
    def engineering_keys(self):
        from .vertical.engineering import KEYS
        return KEYS

    def write_parameters(self, path, values, header):
        from . import files, parameter_files
        from .vertical.parameters import VerticalParameters
        VerticalParameters.from_dict(dict(values))
        files.write_text(path, parameter_files.to_toml(values, header, parameters_class=VerticalParameters))


def vertical_vdv_ratio(result) -> float:
    """W_k-weighted VDV on the seat / on the platform of a `VerticalResult`."""
    from . import iso2631
    rate = result.sample_rate
    return float(iso2631.vdv(result.seat_a, rate, "Wk") / iso2631.vdv(result.floor_a, rate, "Wk"))


def read_vertical_parameters(path):
    """The vertical seat of a TOML parameters file (top-level NAME = VALUE lines), or of a
    result JSON of a vertical run that records its `parameters` (result.json, a Pareto
    point's result.json, `simulate --model vertical --json`)."""
    import json
    from pathlib import Path
    from .vertical.parameters import VerticalParameters
    path = Path(path)
    if path.suffix.lower() == ".json":
        from . import files
        try:
            data = json.loads(files.read_input_text(path, "result JSON"))
        except ValueError as exc:
            raise SeatrigError(f"{path} is not valid JSON: {exc}") from None
        model = (data.get("model") or {}) if isinstance(data, dict) else {}
        if not isinstance(model, dict) or model.get("name") != "vertical" or not isinstance(data.get("parameters"), dict):
            raise SeatrigError(f"{path} is not the result of a vertical seat run (needs \"model\": vertical and "
                               "its \"parameters\"): give a vertical parameters file (.toml)")
        try:
            return VerticalParameters.from_dict(data["parameters"])
        except (TypeError, SeatrigError) as exc:
            raise SeatrigError(f"{path}: {exc}") from None
    from .parameter_files import load_file
    return load_file(path, VerticalParameters)


class ModelEvaluation:
    """`evaluation.evaluate_design` for a model through its `SeatModel.simulate`: simulates
    one design and never raises for a bad one. Picklable (it carries the model by name and
    occupant); `seat_model` is the model, for the journal header."""

    def __init__(self, model: SeatModel):
        self.seat_model = model

    def __getstate__(self):
        return self.seat_model.name, self.seat_model.occupant, getattr(self.seat_model, "body_mass", None)

    def __setstate__(self, state):
        self.seat_model = seat_model(*state)

    def __call__(self, parameters, excitation, design: dict, timestep: float, full: bool = False) -> dict:
        from .evaluation import resolve_excitation
        start = time.perf_counter()
        record = {"design": {k: float(v) for k, v in design.items()}, "tfe": None, "vdv_ratio": None, "travel": None,
                  "diverged": False, "error": None}
        try:
            run = self.seat_model.simulate(parameters.with_design(**design), resolve_excitation(excitation), timestep)
            values = (run.criterion, run.vdv_ratio, run.travel)
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"non-finite criteria ({self.seat_model.criterion} {values[0]}, VDV ratio "
                                 f"{values[1]}, travel {values[2]})")
            record.update(tfe=run.criterion, vdv_ratio=run.vdv_ratio, travel=run.travel)
            if full:  # the operator's exposure on the model's own axis, 8 h (as simulate --json writes it)
                from .exposure import exposure_of
                record.update(exposure=exposure_of(run.result), max_deflection=run.max_deflection,
                              buffer_contact=run.buffer_contact)
        except SimulationDiverged as exc:
            record["diverged"], record["error"] = True, str(exc)
        except Exception as exc:  # noqa: BLE001 - a failed design is a result, not a crash
            record["error"] = f"{type(exc).__name__}: {exc}"
        record["wall_time_s"] = time.perf_counter() - start
        return record

    def __repr__(self) -> str:
        return f"<ModelEvaluation {self.seat_model!r}>"


def seat_model(name: str = DEFAULT_MODEL, occupant: str | None = None, body_mass: float | None = None) -> SeatModel:
    """The model `name` (MODEL_NAMES); `occupant` and its `body_mass` (kg) only for the
    vertical seat (default giacomin at its own 75 kg)."""
    if name == "horizontal":
        if occupant is not None:
            raise SeatrigError("--occupant applies to the vertical seat: give --model vertical too")
        if body_mass is not None:
            raise SeatrigError("a body mass applies to the vertical seat's occupant: not to the horizontal seat")
        return HorizontalModel()
    if name == "vertical":
        return VerticalModel("giacomin" if occupant is None else occupant, body_mass)
    raise SeatrigError(f"unknown model {name!r}: allowed are {', '.join(MODEL_NAMES)}")


def model_from(described: dict | None) -> SeatModel:
    """The model a result file or journal header records (`SeatModel.describe()`; None, as
    in the files of seatrig before the model choice: the horizontal seat)."""
    described = described or {}
    return seat_model(described.get("name", DEFAULT_MODEL), described.get("occupant"), described.get("body_mass"))


def model_of(evaluate: Callable) -> SeatModel:
    """The model an evaluation callable simulates: its `seat_model`, else the horizontal
    seat (`evaluate_design`, `CasesObjective`, a test's stand-in)."""
    found = getattr(evaluate, "seat_model", None)
    return found if isinstance(found, SeatModel) else HorizontalModel()


def bounds_variables(bounds) -> tuple[str, ...]:
    """The design variables of a bounds object (`DesignBounds`, `VerticalDesignBounds`)."""
    return tuple(bounds.variables)


def refuse(command: str, args, allowed: str = "horizontal") -> None:
    """A command that cannot run the vertical seat yet refuses it in one line."""
    if getattr(args, "model", DEFAULT_MODEL) != DEFAULT_MODEL:
        raise SeatrigError(f"seatrig {command} does not take --model {args.model} (yet): allowed is --model {allowed}")


def design_variables_of(design: dict) -> tuple[str, ...]:
    """The design variables, in their model's order, of a design (a dict by name): those of
    the model whose design variables it names (SeatrigError when none)."""
    keys = set(design)
    for model in (HorizontalModel(), VerticalModel()):
        if keys == set(model.variables):
            return tuple(model.variables)
    raise SeatrigError(f"design {', '.join(sorted(keys)) or '(empty)'} is not a design of any seat model: "
                       + "; ".join(f"{m} needs {', '.join(seat_model(m).variables)}" for m in MODEL_NAMES))


def check_recorded_model(data, path, expected: str = DEFAULT_MODEL, where: str = "",
                         occupant: str | None = None) -> None:
    """A one-line SeatrigError when a result file (`data`, read from `path`) records a
    "model" other than `expected`: a file of the other seat is never read as this one's
    (`where`: what reads it, e.g. "--from", when that cannot read the other model at all).
    With `occupant` (the vertical seat's), a file of another occupant is refused too (a
    vertical file that names none is the default occupant's, giacomin). A file without
    "model" is the horizontal seat's."""
    model = data.get("model") if isinstance(data, dict) else None
    name = model.get("name", DEFAULT_MODEL) if isinstance(model, dict) else DEFAULT_MODEL
    if name != expected:
        hint = f"{where} reads only the {expected} seat's results (yet)" if where else f"give --model {name} to read it"
        raise SeatrigError(f"{path} is the result of a --model {name} run, not of the {expected} seat: {hint}")
    if occupant is not None:
        theirs = model.get("occupant") if isinstance(model, dict) else None
        theirs = "giacomin" if theirs is None else theirs
        if theirs != occupant:
            raise SeatrigError(f"{path} is the result of a --model {name} run with --occupant {theirs}, not with "
                               f"--occupant {occupant}: give --occupant {theirs} to read it")
