"""`seatrig assess`: the ISO 2631-1 evaluation of measured floor and seat records."""

from __future__ import annotations

import argparse
import math

import numpy as np

from .. import exposure, files
from ..errors import SeatrigError
from ..excitation import parse_column_choice, parse_unit_choice, read_record
from ..iso2631 import weighting
from .common import add_csv_options, csv_choices_from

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
                                   "t (s) and a (m/s^2, or units from the header / --units), uniform rate > 400 Hz.")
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
    add_csv_options(p)
    for which in ("floor", "seat"):
        p.add_argument(f"--{which}-columns", metavar="t=NAME,a=NAME",
                       help=f"like --columns, for the {which} file only")
        p.add_argument(f"--{which}-units", metavar="a=g", help=f"like --units, for the {which} file only")
    p.set_defaults(func=run)


def _choices(args, which: str, shared: tuple[dict, dict]) -> tuple[dict, dict]:
    """(columns, units) for the `which` file: --columns/--units, then --WHICH-columns/--WHICH-units
    (each option named in its own message)."""
    columns = {**shared[0], **parse_column_choice(getattr(args, f"{which}_columns"), option=f"--{which}-columns")}
    units = {**shared[1], **parse_unit_choice(getattr(args, f"{which}_units"), option=f"--{which}-units")}
    return columns, units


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
    shared = csv_choices_from(args)
    choices = {which: _choices(args, which, shared) for which in ("seat", "floor")}  # every option before any file
    if args.trim and not args.floor:
        raise SeatrigError("--trim cuts the floor and seat records to their shared span: give --floor too")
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
    ("A(8) k=1.4 (m/s^2)", "a8", "{:.4f}"),
    ("VDV exposure k=1.4", "vdv_exposure", "{:.3f}"),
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
    """Floor and seat side by side, then SEAT."""
    lines = [f"{'ISO 2631-1, W_d, ' + format(result['hours'], 'g') + ' h':24s} {'floor':>12s} {'seat':>12s}"]
    for label, key, fmt in ROWS:
        lines.append(f"{label:24s} {_cell(result['floor'], key, fmt):>12s} {_cell(result['seat'], key, fmt):>12s}")
    if result["seat_percent"] is not None:
        lines.append(f"{'SEAT (ISO 10326-1)':24s} {result['seat_percent']:11.1f} %   "
                     f"(VDV SEAT {result['seat_percent_vdv']:.1f} %)")
    return lines


def verdict_lines(result: dict) -> list[str]:
    """What the numbers mean, one line each: method, health (A(8), VDV, caution zone), comfort."""
    hours = result["hours"]
    lines = []
    for which in ("floor", "seat"):
        s = result[which]
        if s is None:
            continue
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
