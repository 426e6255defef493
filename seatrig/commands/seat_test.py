"""`seatrig seat-test`: the vertical seat's virtual laboratory test after ISO 10326-1 (SEAT values
over independent runs of a machine class's input, the damping test with the rigid 75 kg mass,
a verdict against the user's limits), written as seat_test.json, run_K.csv and figures."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from .. import files
from ..errors import SeatrigError
from ..excitation.classes import CLASSES, input_class
from ..vertical.occupants import OCCUPANTS, occupant
from ..vertical.parameters import VerticalParameters
from ..vertical.seat_test import (DEFAULT_DURATION_S, DEFAULT_RUNS, NO_LIMITS, RUN_AGREEMENT,
                                  parse_limits, seat_test)
from .common import finite_float, positive_int

#: The per-run record's columns.
RUN_COLUMNS = ("t", "floor_a", "seat_a")


def register(sub) -> None:
    p = sub.add_parser("seat-test", help="the vertical seat's virtual laboratory test after ISO 10326-1: SEAT over "
                                         "independent runs of a class's input, the damping test, a verdict",
                       description="Simulate the vertical seat on a vibration table driven by a seat-test input "
                                   "class (EN ISO 7096 EM1-EM9, EN 13490 IT1-IT4, ISO 5007 AG1-AG3, as reproduced "
                                   "by HVLab): SEAT = 100 x W_k-weighted RMS on the seat / on the platform for each "
                                   "run (independent realisations: seeds 1, 2, ...), their mean and whether they "
                                   f"agree within ±{RUN_AGREEMENT:.0%}; the damping test with a rigid 75 kg mass "
                                   "(stepped sines, docs/model.md §18); a pass/fail verdict per criterion when "
                                   "--limit gives its limit (none is built in).")
    p.add_argument("--class", dest="class_name", required=True, metavar="NAME",
                   help=f"the input class: {', '.join(CLASSES)}")
    p.add_argument("--parameters", metavar="SEAT.toml",
                   help="the vertical seat's parameters as top-level NAME = VALUE lines (SI units; names of "
                        "seatrig.vertical.VerticalParameters); default: docs/model.md §17's")
    p.add_argument("--occupant", default="giacomin", metavar="NAME",
                   help=f"who sits on the seat in the SEAT runs: {', '.join(OCCUPANTS)} (default giacomin)")
    p.add_argument("--body-mass", type=finite_float, metavar="KG", help="the occupant's body mass (default 75)")
    p.add_argument("--runs", type=positive_int, default=DEFAULT_RUNS, metavar="N",
                   help=f"independent runs (default {DEFAULT_RUNS})")
    p.add_argument("--duration", type=finite_float, default=DEFAULT_DURATION_S, metavar="S",
                   help=f"length of each run's record in s (default {DEFAULT_DURATION_S:g})")
    p.add_argument("--limit", action="append", default=[], metavar="NAME=VALUE",
                   help="an acceptance limit: seat=PERCENT (mean SEAT at most) or damping=RATIO (the damping "
                        "test's peak transmissibility at most); repeatable; none is built in")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for seat_test.json, run_K.csv and figures")
    p.add_argument("--format", default="png", metavar="FMT", help="figure format: png, svg or pdf (default png)")
    p.set_defaults(func=run)


def read_parameters(path) -> VerticalParameters:
    """The vertical seat of a parameters file (TOML, the names of `VerticalParameters`) or of
    a vertical run's result JSON (`seat_models.read_vertical_parameters`)."""
    from ..seat_models import read_vertical_parameters
    return read_vertical_parameters(path)


def run_csv(result) -> str:
    """A run's record as CSV text: t (s), floor_a and seat_a (m/s^2)."""
    buf = io.StringIO()
    buf.write(",".join(RUN_COLUMNS) + "\n")
    np.savetxt(buf, np.column_stack([result.t, result.floor_a, result.seat_a]), delimiter=",", fmt="%.10g")
    return buf.getvalue()


def run(args) -> int:
    cls = input_class(args.class_name)
    occ = occupant(args.occupant, args.body_mass)
    limits = parse_limits(args.limit)
    parameters = read_parameters(args.parameters) if args.parameters else VerticalParameters()
    if not args.duration > 0:
        raise SeatrigError(f"--duration {args.duration:g} s must be > 0")
    from ..plots import check_format, check_output
    fmt = check_format(args.format)
    folder = check_output(args.out, fmt)
    outputs = files.NewOutputs(folder)
    try:
        test = seat_test(parameters, cls.name, occ, runs=args.runs, duration=args.duration, limits=limits)
        files.ensure_writable_folder(folder)
        for k, result in enumerate(test.runs, start=1):
            files.write_text(Path(folder) / f"run_{k}.csv", run_csv(result))
        from ..plots.seat_test import seat_test_figures
        figures = seat_test_figures(test, folder, fmt)
        summary = test.to_dict()
        summary["figures"] = [p.name for p in figures]
        files.write_json(Path(folder) / "seat_test.json", summary)
        page = None
        if fmt == "png":  # the page embeds the PNG figures
            from ..report.seat_test import write_seat_test_page
            page = write_seat_test_page(folder)
    except BaseException:
        outputs.discard()
        raise
    print(f"class         {cls.label}; occupant {occ.name} ({occ.total_mass:g} kg)")
    for row in summary["runs"]:
        print(f"run {row['run']}         SEAT {row['seat_percent']:.2f} % (seed {row['seed']}, "
              f"{row['duration_s']:g} s, travel {row['travel_m'] * 1e3:.1f} mm)")
    print(f"SEAT          {test.seat_percent:.2f} % (mean); runs {'agree' if test.runs_agree else 'DO NOT agree'} "
          f"within ±{RUN_AGREEMENT:.0%}")
    d = test.damping
    print(f"damping test  resonance {d.resonance_hz:.3f} Hz, peak transmissibility {d.peak_transmissibility:.3f} "
          f"(rigid 75 kg, ±{d.amplitude * 1e3:.0f} mm stepped sines)")
    v = test.verdict
    if v is None:
        print(f"verdict       {NO_LIMITS}")
    else:
        for name, c in v["criteria"].items():
            print(f"verdict       {name}: {c['value']:.3f} against {c['limit']:g}: {'pass' if c['passed'] else 'FAIL'}")
        print(f"verdict       {'pass' if v['passed'] else 'FAIL'}")
    page_text = ", seat_test.html" if page is not None else " (no seat_test.html: the page embeds PNG figures)"
    print(f"written       {folder}/seat_test.json, run_1..{len(test.runs)}.csv, {len(figures)} figures{page_text}")
    return 0
