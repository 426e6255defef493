"""Two or more seats side by side on one floor (`seatrig compare`).

Each design is a parameters file or a seatrig result JSON (`parameter_files.read_any`). All
are read before anything runs; each is simulated on the same excitation and assessed exactly
as `simulate --json` does (`SimulationResult.summary`, `exposure.exposure_of`,
`engineering.engineering_figures`), so a design's numbers here are those `simulate
--parameters FILE --json` writes for it, for the same excitation and step (and 8 h).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from . import engineering, exposure
from .engineering import engineering_figures
from .errors import SeatrigError, SimulationDiverged
from .excitation import Excitation
from .parameter_files import LoadedParameters, read_any
from .simulation import SimulationResult, simulate

#: A comparison needs at least this many designs.
MIN_DESIGNS = 2


@dataclasses.dataclass(frozen=True, eq=False)
class ComparedDesign:
    """One design of a comparison: the file it came from, its short `label` (legend and
    column heading), how it was read, its simulation and its summary (`to_dict`)."""

    source: str
    label: str
    loaded: LoadedParameters
    result: SimulationResult
    summary: dict


def labels_for(paths: Sequence[str | Path]) -> list[str]:
    """Short distinct names for `paths`: each file's name, with as many of its folders as it
    takes to tell equal names apart (points/03/result.json and points/07/result.json give
    03/result.json and 07/result.json); a file given twice gets ' (2)' on its second label."""
    parts = [Path(p).parts or (str(p),) for p in paths]
    labels = []
    for i, own in enumerate(parts):
        depth = 1
        while depth < len(own) and any(other[-depth:] == own[-depth:] for j, other in enumerate(parts)
                                       if j != i and other != own):
            depth += 1
        labels.append("/".join(own[-depth:]))
    seen: dict[str, int] = {}
    for i, label in enumerate(labels):
        seen[label] = seen.get(label, 0) + 1
        if seen[label] > 1:
            labels[i] = f"{label} ({seen[label]})"
    return labels


def read_designs(paths: Sequence[str | Path]) -> list[LoadedParameters]:
    """Every design file read and checked, before any simulation (one-line SeatrigError)."""
    if len(paths) < MIN_DESIGNS:
        raise SeatrigError(f"compare needs at least {MIN_DESIGNS} designs (parameters files or result JSONs), "
                           f"got {len(paths)}")
    return [read_any(p) for p in paths]


def design_summary(source: str | Path, label: str, loaded: LoadedParameters, result: SimulationResult,
                   hours: float = exposure.REFERENCE_HOURS) -> dict:
    """What `compare --json` writes for one design: `simulate --json`'s summary (the same
    keys and numbers: `summary()`, `exposure`, `engineering`) with `source`, `label`,
    `parameters_from` (how the file was read) and `buffer_contact_fraction` (the share of
    samples with |u| > q_C) added."""
    from .seat_models import HorizontalModel
    s = {"model": HorizontalModel().describe(), **result.summary()}  # (as simulate --json names it)
    s["engineering"] = engineering_figures(loaded.parameters)
    s["exposure"] = exposure.exposure_of(result, hours)
    return {"source": str(source), "label": label, "parameters_from": loaded.origin,
            "differs_from_paper": loaded.parameters.differences(),
            **s, "buffer_contact_fraction": buffer_contact_fraction(result.u, loaded.parameters.q_C)}


def buffer_contact_fraction(u, q_C: float) -> float:
    """The share of the samples of deflection `u` (m) beyond the free travel `q_C` (m): in buffer contact."""
    return float(np.mean(np.abs(u) > q_C))


def compare(paths: Sequence[str | Path], excitation: Excitation, timestep: float,
            hours: float = exposure.REFERENCE_HOURS) -> list[ComparedDesign]:
    """Read every design, then simulate each on `excitation` at `timestep` (s) and assess it
    for `hours` of exposure (`run_designs`)."""
    return run_designs(paths, read_designs(paths), excitation, timestep, hours)


def run_designs(paths: Sequence[str | Path], loaded: Sequence[LoadedParameters], excitation: Excitation,
                timestep: float, hours: float = exposure.REFERENCE_HOURS) -> list[ComparedDesign]:
    """Simulate the designs `loaded` from `paths` (`read_designs`) on `excitation` at
    `timestep` (s) and assess each for `hours` of exposure. A design that diverges raises
    SimulationDiverged naming its file."""
    labels = labels_for(paths)
    designs = []
    for path, label, item in zip(paths, labels, loaded):
        try:
            result = simulate(item.parameters, excitation, timestep=timestep)
        except SimulationDiverged as exc:
            raise SimulationDiverged(f"design {path}: {exc}", time_s=exc.time_s) from None
        designs.append(ComparedDesign(str(path), label, item, result,
                                      design_summary(path, label, item, result, hours)))
    return designs


def to_dict(designs: Sequence[ComparedDesign], excitation: Excitation, timestep: float, hours: float) -> dict:
    """`compare --json`: the designs in the order given, and the floor they share."""
    from . import __version__
    return {"designs": [d.summary for d in designs], "excitation": excitation.describe(), "timestep": timestep,
            "hours": hours, "versions": {"seatrig": __version__}}


# --- text output ------------------------------------------------------------------------

def hours_text(h) -> str:
    """Hours as compare shows them: 3 significant digits, "never" for none or infinite, "> 10^4" beyond."""
    if h is None or not math.isfinite(h):
        return "never"
    return f"{h:.3g}" if h < 1e4 else "> 10^4"


def _seat(key):
    return lambda s: s["exposure"]["seat"][key]


def _figure(key):
    return lambda s: s["engineering"][key]


#: The engineering figures' rows by key (`SeatModel.engineering_keys`): label and format.
ENGINEERING_ROWS = {
    engineering.SPRING_RATE: ("spring rate (N/m)", "{:.0f}"),
    engineering.PRELOAD: ("preload (N)", "{:.1f}"),  # the vertical seat's
    engineering.DAMPER_FORCE_NEGATIVE: (f"damper at -{engineering.DAMPER_TEST_VELOCITY_M_S:g} m/s (N)", "{:+.1f}"),
    engineering.DAMPER_FORCE_POSITIVE: (f"damper at +{engineering.DAMPER_TEST_VELOCITY_M_S:g} m/s (N)", "{:+.1f}"),
    engineering.BREAKAWAY_FRICTION: ("breakaway friction (N)", "{:.1f}"),
    engineering.SLIDING_FRICTION: ("sliding friction (N)", "{:.1f}"),
}


def engineering_rows(keys) -> list[tuple]:
    """The table rows (as ROWS) of the engineering figures `keys` of a design summary's "engineering"."""
    return [(ENGINEERING_ROWS[k][0], _figure(k), ENGINEERING_ROWS[k][1]) for k in keys]


#: The operator exposure's rows (of a summary's "exposure", `exposure.exposure_of`): the seat's
#: a_w, A(8), VDV and exposure VDV, the hours to the Directive's values, and SEAT.
EXPOSURE_ROWS = (
    ("seat a_w (m/s^2)", _seat("a_w"), "{:.4f}"),
    ("seat A(8) (m/s^2)", _seat("a8"), "{:.4f}"),
    ("seat VDV (m/s^1.75)", _seat("vdv"), "{:.4f}"),
    ("seat VDV exposure", _seat("vdv_exposure"), "{:.3f}"),
    (f"h to EAV A(8) {exposure.A8_ACTION_M_S2:g}", _seat("hours_to_eav"), None),
    (f"h to ELV A(8) {exposure.A8_LIMIT_M_S2:g}", _seat("hours_to_elv"), None),
    (f"h to EAV VDV {exposure.VDV_ACTION_M_S175:g}", _seat("hours_to_eav_vdv"), None),
    (f"h to ELV VDV {exposure.VDV_LIMIT_M_S175:g}", _seat("hours_to_elv_vdv"), None),
    ("SEAT (%)", lambda s: s["exposure"]["seat_percent"], "{:.1f}"),
    ("VDV SEAT (%)", lambda s: s["exposure"]["seat_percent_vdv"], "{:.1f}"),
)
#: The table's rows: (label, value of a design summary, format; None: hours).
ROWS = (
    ("d_s (mm)", lambda s: s["parameters"]["d_s"] * 1e3, "{:.3f}"),
    ("d_o (mm)", lambda s: s["parameters"]["d_o"] * 1e3, "{:.3f}"),
    ("l_o (mm)", lambda s: s["parameters"]["l_o"] * 1e3, "{:.2f}"),
    ("delta_f (-)", lambda s: s["parameters"]["delta_f"], "{:.3f}"),
    *engineering_rows(engineering.KEYS),
    ("TFE (-)", lambda s: s["tfe"], "{:.4f}"),
    ("travel s_tx (mm)", lambda s: s["travel"] * 1e3, "{:.2f}"),
    ("max |u| (mm)", lambda s: s["max_deflection"] * 1e3, "{:.2f}"),
    ("buffer contact", lambda s: (f"yes, {100 * s['buffer_contact_fraction']:.1f} %" if s["buffer_contact"] else "no"),
     "{}"),
    ("VDV ratio (-)", lambda s: s["vdv_ratio"], "{:.4f}"),
    *EXPOSURE_ROWS,
)
LABEL_WIDTH = 24
#: Column width: the longest label up to this, no less than the widest number.
MAX_COLUMN = 26
MIN_COLUMN = 12


def cell_text(summary: dict, value, fmt) -> str:
    """One design's cell of a ROWS row (`value`, `fmt`) as the table shows it."""
    v = value(summary)
    return "-" if v is None else (hours_text(v) if fmt is None else fmt.format(v))


def _heading(label: str, width: int) -> str:
    return label if len(label) <= width else "..." + label[-(width - 3):]


def table_lines(designs: Sequence[ComparedDesign], hours: float) -> list[str]:
    """Where each design comes from, then the designs as columns, then the floor they share."""
    lines = []
    for i, d in enumerate(designs, 1):
        differs = d.summary["differs_from_paper"]
        text = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in differs.items())
        lines.append(f"design {i}      {d.source}: {d.loaded.origin}; "
                     + (f"differs from the paper's seat in {text}" if differs else "the paper's seat"))
    width = max(MIN_COLUMN, min(MAX_COLUMN, max(len(d.label) for d in designs)))
    lines.append(f"{'(' + format(hours, 'g') + ' h of exposure)':{LABEL_WIDTH}s}"
                 + "".join(f" {_heading(d.label, width):>{width}s}" for d in designs))
    for label, value, fmt in ROWS:
        cells = [cell_text(d.summary, value, fmt) for d in designs]
        lines.append(f"{label:{LABEL_WIDTH}s}" + "".join(f" {c:>{width}s}" for c in cells))
    lines.append(floor_line(designs[0].summary, hours))
    return lines


def floor_line(summary: dict, hours: float, floor: str = "floor") -> str:
    """The exposure of the floor (`floor`: what it is called) the designs share, of one design's summary."""
    f = summary["exposure"]["floor"]
    return (f"{floor} (the same for every design): a_w {f['a_w']:.4f} m/s^2, A(8) {f['a8']:.4f} m/s^2, "
            f"VDV {f['vdv']:.4f} m/s^1.75, exposure VDV {f['vdv_exposure']:.3f} m/s^1.75 for {hours:g} h")


# --- any seat model, by the criteria every model has (`seatrig.seat_models`) ---------------

def model_designs(paths: Sequence[str | Path], model, excitation: Excitation, timestep: float,
                  hours: float = exposure.REFERENCE_HOURS, runs: list | None = None) -> list[dict]:
    """Every design file read as a seat of `model` (`SeatModel.parameters_from`; all read
    before anything runs), then each simulated on `excitation` at `timestep` (s): its
    summary `model_design` (exposure for `hours`). A design that diverges raises
    SimulationDiverged naming its file. `runs`, a list, receives each design's `ModelRun`."""
    if len(paths) < MIN_DESIGNS:
        raise SeatrigError(f"compare needs at least {MIN_DESIGNS} designs (parameters files or result JSONs), "
                           f"got {len(paths)}")
    seats = [model.parameters_from(p, [])[0] for p in paths]
    out = []
    for path, label, seat in zip(paths, labels_for(paths), seats):
        try:
            run = model.simulate(seat, excitation, timestep)
        except SimulationDiverged as exc:
            raise SimulationDiverged(f"design {path}: {exc}", time_s=exc.time_s) from None
        if runs is not None:
            runs.append(run)
        out.append(model_design(path, label, model, seat, run, hours))
    return out


def model_design(source: str | Path, label: str, model, seat, run, hours: float = exposure.REFERENCE_HOURS) -> dict:
    """What `compare --model NAME --json` writes for one design: `seat` (of `model`) and its
    `run` (`model.simulate`'s `ModelRun`) by the criteria every model has, with `source`,
    `label`, its design and how it differs from the model's defaults, the engineering figures
    (`SeatModel.engineering`) and the operator exposure on the model's axis for `hours`
    (`exposure.exposure_of`, as `simulate --json` writes them)."""
    return {"source": str(source), "label": label, "model": model.describe(), "design": dict(seat.design),
            "differs": seat.differences(), "criterion": run.criterion, "vdv_ratio": run.vdv_ratio,
            "travel": run.travel, "max_deflection": run.max_deflection, "buffer_contact": run.buffer_contact,
            "summary": run.summary(), "engineering": model.engineering(seat.to_dict()),
            "exposure": exposure.exposure_of(run.result, hours)}


def model_rows(model) -> list[tuple]:
    """The rows of the design and its criteria in `model_table_lines` (as ROWS: label, value of
    a `model_design`, format): the design variables, the criterion, travel, max |u|, end-stop
    contact and the VDV ratio."""
    rows = [(f"{n} ({model.units.get(n, '-')})", (lambda n: lambda d: d["design"][n])(n), "{:.4g}")
            for n in model.variables]
    rows += [(f"{model.criterion} (-)", lambda d: d["criterion"], "{:.4f}"),
             ("travel s_tx (mm)", lambda d: d["travel"] * 1e3, "{:.2f}"),
             ("max |u| (mm)", lambda d: d["max_deflection"] * 1e3, "{:.2f}"),
             ("buffer contact", lambda d: "yes" if d["buffer_contact"] else "no", "{}"),
             (f"VDV ratio {model.weighting} (-)", lambda d: d["vdv_ratio"], "{:.4f}")]
    return rows


def model_table_rows(model) -> list[tuple]:
    """The rows of `model_table_lines`: `model_rows`, the model's engineering figures and the
    exposure's rows (EXPOSURE_ROWS, as the horizontal seat's table has them)."""
    return [*model_rows(model), *engineering_rows(model.engineering_keys), *EXPOSURE_ROWS]


def model_table_lines(designs: Sequence[dict], model, hours: float = exposure.REFERENCE_HOURS) -> list[str]:
    """`model_designs`' designs as columns (`model_table_rows`), then the floor they share."""
    lines = []
    for i, d in enumerate(designs, 1):
        text = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in d["differs"].items())
        lines.append(f"design {i}      {d['source']}: " + (f"differs from the {model.name} seat's defaults in {text}"
                                                          if text else f"the {model.name} seat's defaults"))
    width = max(MIN_COLUMN, min(MAX_COLUMN, max(len(d["label"]) for d in designs)))
    lines.append(f"{'model ' + model.name + ', ' + format(hours, 'g') + ' h':{LABEL_WIDTH}s}"
                 + "".join(f" {_heading(d['label'], width):>{width}s}" for d in designs))
    for label, value, fmt in model_table_rows(model):
        lines.append(f"{label:{LABEL_WIDTH}s}" + "".join(f" {cell_text(d, value, fmt):>{width}s}" for d in designs))
    lines.append(floor_line(designs[0], hours, model.floor))
    return lines
