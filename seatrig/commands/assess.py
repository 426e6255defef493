"""`seatrig assess`: the ISO 2631-1 evaluation of measured floor and seat records."""

from __future__ import annotations

import argparse
import math

import numpy as np

from .. import exposure, files
from ..errors import SeatrigError
from ..excitation import ASSESS_RECORD, parse_column_choice, parse_unit_choice, read_record
from ..iso2631 import weighting

#: W_d's bilinear filter needs the 100 Hz band limit well below Nyquist (iso2631.digital_filter).
MIN_RATE_HZ = 4 * weighting("Wd").f2


def positive_hours(text: str) -> float:
    """An argparse type: a daily exposure time in hours, > 0 and at most a day (24 h)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of hours") from None
    if not (math.isfinite(value) and 0 < value <= exposure.MAX_DAILY_HOURS):
        raise argparse.ArgumentTypeError(f"{text!r} h is not allowed: the daily exposure time must be > 0 h and at "
                                         f"most {exposure.MAX_DAILY_HOURS:g} h (a working day)")
    return value


def register(sub) -> None:
    p = sub.add_parser("assess", help="judge measured floor and seat records by ISO 2631-1 (A(8), VDV, SEAT)",
                       description="The ISO 2631-1 evaluation of measured records (W_d, fore-aft on the seat): "
                                   "a_w, MTVV, VDV, crest factor and the standard's checks; the daily exposure "
                                   "A(8) and VDV against Directive 2002/44/EC, the Annex B caution zone, the "
                                   "Annex C comfort scale, and SEAT (seat / floor). CSV files as for --excitation: "
                                   "t (s) and a (m/s^2, or units from the header / --units), uniform rate > 400 Hz. "
                                   "Three axes of the seat: --columns t=NAME,ax=NAME,ay=NAME,az=NAME (any of "
                                   "them): W_d for x and y, W_k for z; health on the highest axis (k = 1.4, "
                                   "1.4, 1), comfort by the vector sum a_v (k = 1).")
    p.add_argument("--seat", required=True, metavar="SEAT.csv", help="acceleration measured on the seat")
    p.add_argument("--floor", metavar="FLOOR.csv",
                   help="acceleration measured on the floor under the seat (same time span); adds SEAT and "
                        "the transmissibility")
    p.add_argument("--hours", type=positive_hours, default=exposure.REFERENCE_HOURS, metavar="H",
                   help="daily exposure time in hours for A(8), the exposure VDV and the caution zone (default 8)")
    p.add_argument("--trim", action="store_true",
                   help="with --floor: cut both records to the time span they share (what is cut is said) instead "
                        "of refusing records that do not cover the same span")
    p.add_argument("--json", metavar="FILE", help="write the assessment as JSON (SI units, hours)")
    p.add_argument("--plots", metavar="DIR", help="write figures: weighted time histories, PSDs, transmissibility")
    p.add_argument("--format", default="png", help="figure format for --plots: png, svg or pdf (default png)")
    p.add_argument("--columns", metavar="t=NAME,a=NAME",
                   help="pick CSV columns by their header name, e.g. --columns 't=Time [s],a=Acc X [g]' (quantities "
                        "t, a; default: the columns named t and a); the seat's three axes with ax=NAME, ay=NAME, "
                        "az=NAME (any subset; not with a), e.g. --columns 't=Time,ax=AccX,ay=AccY,az=AccZ'")
    p.add_argument("--units", metavar="a=g",
                   help="units of CSV columns when the header does not give them, e.g. --units a=g (g = 9.80665 "
                        "m/s^2; t: s, ms; a, ax, ay, az: m/s^2, mm/s^2, g); with axes, a=UNIT is the unit of every "
                        "axis that has none of its own")
    for which in ("floor", "seat"):
        p.add_argument(f"--{which}-columns", metavar="t=NAME,a=NAME",
                       help=f"like --columns, for the {which} file only")
        p.add_argument(f"--{which}-units", metavar="a=g", help=f"like --units, for the {which} file only")
    p.set_defaults(func=run)


def _choices(args, which: str, shared: tuple[dict, dict]) -> tuple[dict, dict]:
    """(columns, units) for the `which` file: --columns/--units, then --WHICH-columns/--WHICH-units
    (each option named in its own message)."""
    columns = {**shared[0], **parse_column_choice(getattr(args, f"{which}_columns"), ASSESS_RECORD,
                                                  option=f"--{which}-columns")}
    units = {**shared[1], **parse_unit_choice(getattr(args, f"{which}_units"), ASSESS_RECORD, option=f"--{which}-units")}
    return columns, units


#: The seat's axes by their column key (--columns ax=NAME), in the order x, y, z.
AXIS_KEYS = {"ax": "x", "ay": "y", "az": "z"}


def _axes_asked(args, choices: dict) -> list[str]:
    """The column keys of the seat's axes that --columns / --seat-columns name (none: the
    one-axis assessment), after refusing what cannot be read in one line."""
    seat_columns, seat_units = choices["seat"]
    keys = [k for k in AXIS_KEYS if k in seat_columns]
    if not keys:
        stray = [k for k in AXIS_KEYS if k in seat_units]
        if stray:
            raise SeatrigError(f"--units {stray[0]}={seat_units[stray[0]]}: no axis column is read; name the seat's "
                               f"axes with --columns {stray[0]}=NAME (or give the unit of the one record as a=UNIT)")
        return []
    stray = [k for k in AXIS_KEYS if k in seat_units and k not in keys]
    if stray:
        raise SeatrigError(f"--units {stray[0]}={seat_units[stray[0]]}: the axis {stray[0]} is not read (--columns "
                           f"names {', '.join(f'{k}={seat_columns[k]}' for k in keys)}): name its column too, or "
                           "leave its unit out")
    if "a" in seat_columns:
        raise SeatrigError(f"--columns names both a={seat_columns['a']} (the one-axis record, x) and "
                           f"{keys[0]}={seat_columns[keys[0]]}: give a for one fore-aft record, or the axes "
                           "ax, ay, az (any of them) for the seat's axes")
    if args.floor:
        raise SeatrigError("--floor with the seat's axes (--columns ax/ay/az): SEAT compares one floor record with "
                           "one seat record; assess the axes without --floor, or one axis with a=NAME")
    if args.plots:
        raise SeatrigError("--plots draws one seat record (W_d) and its floor: it does not draw the seat's axes; "
                           "leave out --plots, or assess one axis with a=NAME")
    return keys


def _read_axes(path, keys: list[str], choices: tuple[dict, dict]):
    """The seat file's axes `keys` ("ax", "ay", "az"); --units a=UNIT is the unit of each axis
    without one of its own (--units ax=UNIT)."""
    columns, units = choices
    units = {**units, **{k: units["a"] for k in keys if k not in units and "a" in units}}
    units.pop("a", None)
    record = read_record(path, columns, units, wanted=tuple(keys), what="seat file", quantities=ASSESS_RECORD)
    if record.sample_rate <= MIN_RATE_HZ:
        raise SeatrigError(f"seat file {path} is sampled at {record.sample_rate:g} Hz: W_d and W_k need more than "
                           f"{MIN_RATE_HZ:g} Hz (their 100 Hz band limit must sit well below Nyquist)")
    for k in keys:
        if not np.any(record.values[k]):
            raise SeatrigError(f"seat file {path}: the {AXIS_KEYS[k]} acceleration ({k} = {columns[k]!r}) is zero "
                               "throughout: the axis holds no vibration to assess (is it the right column?)")
    return record


def _read(path, which: str, choices: tuple[dict, dict]):
    columns, units = choices
    record = read_record(path, columns, units, wanted=("a",), what=f"{which} file")
    if record.sample_rate <= MIN_RATE_HZ:
        raise SeatrigError(f"{which} file {path} is sampled at {record.sample_rate:g} Hz: W_d needs more than "
                           f"{MIN_RATE_HZ:g} Hz (its 100 Hz band limit must sit well below Nyquist)")
    if not np.any(record.values["a"]):  # its a_w is 0: every ratio and exposure time undefined
        raise SeatrigError(f"{which} file {path}: the acceleration is zero throughout: the record holds no vibration "
                           "to assess (is it the right column and file?)")
    return record


def check_same_span(floor, seat) -> None:
    """Both records must cover the same time: start and end within one sampling interval."""
    tol = max(1.0 / floor.sample_rate, 1.0 / seat.sample_rate) * (1 + 1e-6)
    if abs(floor.t_start - seat.t_start) > tol or abs(floor.t_end - seat.t_end) > tol:
        raise SeatrigError(f"the floor record covers {floor.t_start:g} to {floor.t_end:g} s and the seat record "
                           f"{seat.t_start:g} to {seat.t_end:g} s: they must cover the same time span "
                           f"(within one sample, {tol:g} s)")


#: The shortest overlap --trim leaves (s): ISO 2631-1's evaluation wants minutes; below a few
#: seconds the W_d filter's start-up and the crest factor dominate.
MIN_TRIMMED_S = 2.0


def trimmed(record, start: float, end: float):
    """`record` cut to the samples at times within [start, end] (s), and what was cut, in words."""
    import dataclasses
    t = record.t_start + np.arange(record.n) / record.sample_rate
    tol = 1e-9 / record.sample_rate
    keep = (t >= start - tol) & (t <= end + tol)
    first, last = int(np.argmax(keep)), int(record.n - 1 - np.argmax(keep[::-1]))
    cut = []
    if first:
        cut.append(f"{first / record.sample_rate:g} s at the start")
    if last < record.n - 1:
        cut.append(f"{(record.n - 1 - last) / record.sample_rate:g} s at the end")
    out = dataclasses.replace(record, values={k: v[first:last + 1] for k, v in record.values.items()},
                              t_start=float(t[first]), n=last - first + 1,
                              t=None if record.t is None else record.t[first:last + 1])
    return out, " and ".join(cut)


def trim_to_overlap(floor, seat):
    """Both records cut to their shared span; one line per record that lost samples."""
    start, end = max(floor.t_start, seat.t_start), min(floor.t_end, seat.t_end)
    if end - start < MIN_TRIMMED_S:
        raise SeatrigError(f"--trim: the floor record covers {floor.t_start:g} to {floor.t_end:g} s and the seat "
                           f"record {seat.t_start:g} to {seat.t_end:g} s: they share {max(end - start, 0.0):g} s, "
                           f"at least {MIN_TRIMMED_S:g} s are needed")
    (floor, floor_cut), (seat, seat_cut) = trimmed(floor, start, end), trimmed(seat, start, end)
    notes = [f"--trim: cut the {which} record by {cut}: both now cover {start:g} to {end:g} s"
             for which, cut in (("floor", floor_cut), ("seat", seat_cut)) if cut]
    return floor, seat, notes


def run(args) -> int:
    shared = (parse_column_choice(args.columns, ASSESS_RECORD), parse_unit_choice(args.units, ASSESS_RECORD))
    choices = {which: _choices(args, which, shared) for which in ("seat", "floor")}  # every option before any file
    if args.trim and not args.floor:
        raise SeatrigError("--trim cuts the floor and seat records to their shared span: give --floor too")
    axes = _axes_asked(args, choices)
    floor_axes = [k for k in AXIS_KEYS if k in choices["floor"][0]]
    if args.floor and floor_axes:
        raise SeatrigError(f"--floor-columns {floor_axes[0]}=...: the floor is one record: name its column with a=NAME")
    if axes:
        return run_axes(args, axes, choices["seat"])
    seat = _read(args.seat, "seat", choices["seat"])
    floor = _read(args.floor, "floor", choices["floor"]) if args.floor else None
    trim_notes = []
    if floor is not None and args.trim:
        floor, seat, trim_notes = trim_to_overlap(floor, seat)
    if floor is not None:
        check_same_span(floor, seat)
    if args.json:
        files.check_output_file(args.json)
    if args.plots:  # nothing is made before the figures are written: a refused input leaves no folder
        from .. import plots
        plots.check_output(args.plots, args.format)
    seat_ev = exposure.evaluate(seat.values["a"], seat.sample_rate)
    floor_ev = exposure.evaluate(floor.values["a"], floor.sample_rate) if floor is not None else None
    result = exposure.assessment(floor_ev, seat_ev, args.hours)
    for record in (floor, seat):
        if record is not None:
            print(record.taken)
            for note in record.notes:
                print(f"note: {note}")
    for note in trim_notes:
        print(f"note: {note}")
    for line in table_lines(result) + verdict_lines(result):
        print(line)
    result["files"] = {"floor": str(args.floor) if args.floor else None, "seat": str(args.seat)}
    if trim_notes:
        result["trimmed"] = trim_notes
    if args.json:
        files.write_json(args.json, result)
    if args.plots:
        from .. import plots
        written, notes = plots.assessment_figures(floor_ev, seat_ev, args.plots, fmt=args.format)
        for note in notes:
            print(f"note: {note}")
        print(f"figures       {len(written)} written to {args.plots}")
    return 0


def run_axes(args, keys: list[str], choices: tuple[dict, dict]) -> int:
    """`assess` of the seat's axes (`keys` of AXIS_KEYS): each weighted by its curve, health on
    the highest axis, comfort by the vector sum."""
    seat = _read_axes(args.seat, keys, choices)
    if args.json:
        files.check_output_file(args.json)
    evaluations = exposure.evaluate_axes({AXIS_KEYS[k]: seat.values[k] for k in keys}, seat.sample_rate)
    result = exposure.axes_assessment(evaluations, args.hours)
    print(seat.taken)
    for note in seat.notes:
        print(f"note: {note}")
    for line in axes_table_lines(result) + axes_verdict_lines(result):
        print(line)
    result["files"] = {"floor": None, "seat": str(args.seat)}
    if args.json:
        files.write_json(args.json, result)
    return 0


# --- text output (also used by `simulate`) -------------------------------------------------

def _hours(h) -> str:
    if h is None or not math.isfinite(h):
        return "never"
    return f"{h:.3g} h" if h < 1e4 else "> 10^4 h"


def _reached(h) -> str:
    """'reached after 3.2 h', or 'never reached' (no vibration reaches a value)."""
    return "never reached" if h is None or not math.isfinite(h) else f"reached after {_hours(h)}"


ROWS = (
    ("a_w (m/s^2)", "a_w", "{:.4f}"),
    ("MTVV (m/s^2)", "mtvv", "{:.4f}"),
    ("VDV (m/s^1.75)", "vdv", "{:.4f}"),
    ("crest factor", "crest_factor", "{:.2f}"),
    ("MTVV / a_w", ("checks", "mtvv_ratio"), "{:.2f}"),
    ("VDV / (a_w T^1/4)", ("checks", "vdv_to_rms_ratio"), "{:.2f}"),
    ("A(8) k={k:g} (m/s^2)", "a8", "{:.4f}"),
    ("VDV exposure k={k:g}", "vdv_exposure", "{:.3f}"),
    (f"h to EAV A(8) {exposure.A8_ACTION_M_S2:g}", "hours_to_eav", None),
    (f"h to ELV A(8) {exposure.A8_LIMIT_M_S2:g}", "hours_to_elv", None),
    (f"h to EAV VDV {exposure.VDV_ACTION_M_S175:g}", "hours_to_eav_vdv", None),
    (f"h to ELV VDV {exposure.VDV_LIMIT_M_S175:g}", "hours_to_elv_vdv", None),
)


def _cell(summary: dict | None, key, fmt) -> str:
    if summary is None:
        return "-"
    value = summary[key[0]][key[1]]["value"] if isinstance(key, tuple) else summary[key]
    return _hours(value) if fmt is None else fmt.format(value)


def table_lines(result: dict) -> list[str]:
    """Floor and seat side by side, then SEAT (the weighting and k of `result`'s axis: W_d and
    1.4 fore-aft, W_k and 1 for z; the floor under `result`'s "base" name where it has one)."""
    weighting = result.get("weighting", "Wd")
    weighting = weighting[0] + "_" + weighting[1:]
    axis = f" {result['axis']}" if result.get("axis") else ""
    lines = [f"{f'ISO 2631-1, {weighting}{axis}, ' + format(result['hours'], 'g') + ' h':24s} "
             f"{result.get('base', 'floor'):>12s} {'seat':>12s}"]
    for label, key, fmt in ROWS:
        label = label.format(k=result.get("k_health", exposure.K_HEALTH_X))
        lines.append(f"{label:24s} {_cell(result['floor'], key, fmt):>12s} {_cell(result['seat'], key, fmt):>12s}")
    if result["seat_percent"] is not None:
        lines.append(f"{'SEAT (ISO 10326-1)':24s} {result['seat_percent']:11.1f} %   "
                     f"(VDV SEAT {result['seat_percent_vdv']:.1f} %)")
    return lines


def verdict_lines(result: dict) -> list[str]:
    """What the numbers mean, one line each: method, health (A(8), VDV, caution zone), comfort."""
    hours = result["hours"]
    lines = []
    for key in ("floor", "seat"):
        s = result[key]
        if s is None:
            continue
        which = result.get("base", "floor") if key == "floor" else key
        exceeded = [f"{name.replace('_', ' ')} {c['value']:.2f} > {c['limit']:g}"
                    for name, c in s["checks"].items() if c["exceeded"]]
        lines.append(f"{which}: " + ("basic method (a_w) sufficient: crest factor, MTVV and VDV ratios within limits"
                                     if not exceeded else
                                     "basic method NOT sufficient (use MTVV and VDV): " + ", ".join(exceeded)))
        lines.append(f"{which}: A(8) {s['a8']:.3f} m/s^2 for {hours:g} h: "
                     + _against(s["a8"], exposure.A8_ACTION_M_S2, exposure.A8_LIMIT_M_S2, "m/s^2")
                     + f"; action value {_reached(s['hours_to_eav'])}, limit {_reached(s['hours_to_elv'])}")
        lines.append(f"{which}: VDV {s['vdv_exposure']:.2f} m/s^1.75 for {hours:g} h: "
                     + _against(s["vdv_exposure"], exposure.VDV_ACTION_M_S175, exposure.VDV_LIMIT_M_S175, "m/s^1.75")
                     + f"; action value {_reached(s['hours_to_eav_vdv'])}, limit {_reached(s['hours_to_elv_vdv'])}")
        z = s["caution_zone"]
        lines.append(f"{which}: ISO 2631-1 Annex B caution zone for {hours:g} h: k a_w {z['k_a_w']:.3f} {z['a_w_form']} "
                     f"{z['a_w_bounds'][0]:.3g}-{z['a_w_bounds'][1]:.3g} m/s^2 (eq. B.1); VDV {s['vdv_exposure']:.2f} "
                     f"{z['vdv_form']} {z['vdv_bounds'][0]:g}-{z['vdv_bounds'][1]:g} m/s^1.75 (eq. B.2)")
        lines.append(f"{which}: comfort (Annex C, k = 1): a_w {s['a_w']:.3f} m/s^2: {' / '.join(s['comfort'])}")
    if result["seat_percent"] is not None:
        sp, spv = result["seat_percent"], result["seat_percent_vdv"]
        lines.append(f"seat: SEAT {sp:.1f} % ({'isolates' if sp < 100 else 'amplifies'}); VDV SEAT {spv:.1f} % "
                     f"({'isolates' if spv < 100 else 'amplifies'} the shocks)")
    return lines


def _against(value: float, action: float, limit: float, unit: str) -> str:
    if value > limit:
        return f"ABOVE the exposure limit value {limit:g} {unit} (Directive 2002/44/EC)"
    if value > action:
        return f"above the action value {action:g} {unit}, below the limit {limit:g} (Directive 2002/44/EC)"
    return f"below the action value {action:g} {unit} (Directive 2002/44/EC)"


# --- text output of the seat's axes ---------------------------------------------------------

AXES_ROWS = (
    ("weighting", "weighting", "{}"),
    ("a_w (m/s^2)", "a_w", "{:.4f}"),
    ("k (health)", "k", "{:g}"),
    ("k a_w (m/s^2)", "k_a_w", "{:.4f}"),
    ("MTVV (m/s^2)", "mtvv", "{:.4f}"),
    ("VDV (m/s^1.75)", "vdv", "{:.4f}"),
    ("k VDV (m/s^1.75)", "k_vdv", "{:.4f}"),
    ("crest factor", "crest_factor", "{:.2f}"),
    ("MTVV / a_w", ("checks", "mtvv_ratio"), "{:.2f}"),
    ("VDV / (a_w T^1/4)", ("checks", "vdv_to_rms_ratio"), "{:.2f}"),
    ("A(8) (m/s^2)", "a8", "{:.4f}"),
    ("VDV exposure", "vdv_exposure", "{:.3f}"),
) + ROWS[-4:]


def axes_table_lines(result: dict) -> list[str]:
    """The assessed axes side by side (W_d x, y; W_k z)."""
    axes = result["axes"]
    lines = [f"{'ISO 2631-1 seat, ' + format(result['hours'], 'g') + ' h':24s}"
             + "".join(f" {axis:>12s}" for axis in axes)]
    for label, key, fmt in AXES_ROWS:
        lines.append(f"{label:24s}" + "".join(f" {_cell(s, key, fmt):>12s}" for s in axes.values()))
    return lines


def _axes_words(axes) -> str:
    axes = list(axes)
    return f"axis {axes[0]}" if len(axes) == 1 else "axes " + ", ".join(axes)


def axes_verdict_lines(result: dict) -> list[str]:
    """What was assessed, then per axis the method's checks and the caution zone, then health on
    the highest axis (Directive 2002/44/EC) and comfort by the vector sum (ISO 2631-1 §6.5, §8.2)."""
    hours, axes, o = result["hours"], result["axes"], result["overall"]
    given, missing = o["axes_assessed"], o["axes_not_given"]
    lines = [f"assessed: {_axes_words(given)} of the seat surface ("
             + ", ".join(f"{a} {axes[a]['weighting'].replace('W', 'W_')}, k = {axes[a]['k']:g}" for a in given) + ")"
             + (f"; {_axes_words(missing)} not given: the health values are the highest of "
                f"{_axes_words(given)} and a_v the vector sum of {_axes_words(given)} alone" if missing else "")]
    for axis, s in axes.items():
        exceeded = [f"{name.replace('_', ' ')} {c['value']:.2f} > {c['limit']:g}"
                    for name, c in s["checks"].items() if c["exceeded"]]
        lines.append(f"{axis}: " + ("basic method (a_w) sufficient: crest factor, MTVV and VDV ratios within limits"
                                    if not exceeded else
                                    "basic method NOT sufficient (use MTVV and VDV): " + ", ".join(exceeded)))
    for axis, s in axes.items():
        z = s["caution_zone"]
        lines.append(f"{axis}: ISO 2631-1 Annex B caution zone for {hours:g} h: k a_w {z['k_a_w']:.3f} {z['a_w_form']} "
                     f"{z['a_w_bounds'][0]:.3g}-{z['a_w_bounds'][1]:.3g} m/s^2 (eq. B.1); VDV {s['vdv_exposure']:.2f} "
                     f"{z['vdv_form']} {z['vdv_bounds'][0]:g}-{z['vdv_bounds'][1]:g} m/s^1.75 (eq. B.2)")
    lines.append(f"health: A(8) {o['a8']:.3f} m/s^2 for {hours:g} h, the highest axis: {o['a8_axis']} "
                 f"(k a_w: " + ", ".join(f"{a} {axes[a]['k_a_w']:.3f}" for a in given) + "): "
                 + _against(o["a8"], exposure.A8_ACTION_M_S2, exposure.A8_LIMIT_M_S2, "m/s^2")
                 + f"; action value {_reached(o['hours_to_eav'])}, limit {_reached(o['hours_to_elv'])}")
    lines.append(f"health: VDV {o['vdv_exposure']:.2f} m/s^1.75 for {hours:g} h, the highest axis: {o['vdv_axis']} "
                 f"(k VDV: " + ", ".join(f"{a} {axes[a]['k_vdv']:.3f}" for a in given) + "): "
                 + _against(o["vdv_exposure"], exposure.VDV_ACTION_M_S175, exposure.VDV_LIMIT_M_S175, "m/s^1.75")
                 + f"; action value {_reached(o['hours_to_eav_vdv'])}, limit {_reached(o['hours_to_elv_vdv'])}")
    lines.append(f"comfort (ISO 2631-1 §6.5, §8.2, k = 1): vector sum a_v {o['a_v']:.3f} m/s^2 of {_axes_words(given)}: "
                 f"{' / '.join(o['comfort'])} (Annex C)")
    return lines
