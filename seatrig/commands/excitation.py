"""`seatrig excitation`: write a platform record (t, x, v, a) as the excitation CSV files are, a
standard seat-test input class (seatrig.excitation.classes) or another built-in signal."""

from __future__ import annotations

import argparse
import inspect

from .. import files
from ..errors import SeatrigError, shown
from ..excitation import GENERATORS
from ..excitation.classes import BAND_LOW_HZ, CLASSES, MAX_SAMPLES, input_class, record_figures, seat_test_input
from .common import finite_float, whole_number

#: --kind names besides the generators' own.
KIND_ALIASES = {"band_noise": "band_limited_noise"}
#: Generators --kind writes: every built-in one but the classes (--class writes those).
KINDS = tuple(k for k in GENERATORS if k != "seat_test_input")
DEFAULT_RATE_HZ = 1000.0


def register(sub) -> None:
    p = sub.add_parser("excitation", help="write a platform record (t, x, v, a CSV): a standard seat-test input "
                                          "class (EN ISO 7096 EM1-EM9, EN 13490 IT1-IT4, ISO 5007 AG1-AG3) or "
                                          "another built-in signal",
                       description="Write a vertical platform record, t (s), x (m), v (m/s), a (m/s^2), in the "
                                   "CSV format --excitation reads: a seat-test input class as reproduced by the "
                                   "HVLab toolbox from EN ISO 7096:2000, EN 13490:2001 and ISO 5007:2003 (later "
                                   "editions may differ), Gaussian noise shaped to the class's target PSD and "
                                   "scaled to its RMS in the band 0.89 Hz - f_up; or, with --kind, another "
                                   "built-in signal. Prints the band RMS, the unweighted RMS and the platform's "
                                   "peak-to-peak displacement of the record.")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--class", dest="class_name", metavar="NAME",
                      help=f"a seat-test input class: {', '.join(CLASSES)} (EM4 = IT3, EM8 = IT2)")
    what.add_argument("--kind", metavar="KIND",
                      help=f"another built-in signal: {', '.join(KINDS)} (band_noise = band_limited_noise); "
                           "its settings with --arg")
    what.add_argument("--list", action="store_true", help="list the classes with their standard and values")
    p.add_argument("--duration", type=finite_float, metavar="S", help="record length in s")
    p.add_argument("--seed", type=whole_number(0), metavar="N",
                   help="realisation of a noise (a whole number >= 0; default 1 for a class, the generator's own "
                        "for --kind); another seed gives an independent record")
    p.add_argument("--rate", type=finite_float, default=DEFAULT_RATE_HZ, metavar="HZ",
                   help=f"sample rate in Hz (default {DEFAULT_RATE_HZ:g}: the simulation's 1 ms step)")
    p.add_argument("--arg", metavar="NAME=VALUE", action="append", default=[], dest="arguments",
                   help="a setting of --kind's generator by its argument name, SI units, e.g. --arg f_low=0.5 "
                        "--arg rms_acceleration=1.2 (repeatable)")
    p.add_argument("--out", metavar="FILE.csv", help="the record to write (t, x, v, a)")
    p.add_argument("--json", metavar="FILE", help="also write what was written as JSON: the excitation's "
                                                  "description, the class and the record's figures (SI)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.list:
        return list_classes()
    if args.out is None:
        raise SeatrigError("--out FILE.csv is needed: the record to write")
    if args.duration is None:
        raise SeatrigError("--duration S is needed: the record length in s")
    samples = args.duration * args.rate
    if samples > MAX_SAMPLES:
        raise SeatrigError(f"--duration {args.duration:g} s at --rate {args.rate:g} Hz is {samples:.3g} samples: "
                           f"at most {MAX_SAMPLES} are allowed")
    for target in (args.out, args.json):
        if target:
            files.check_output_file(target)  # before anything is generated or written
    cls = None
    if args.class_name is not None:
        if args.arguments:
            raise SeatrigError("--arg sets a --kind generator's arguments: a class takes none")
        cls = input_class(args.class_name)
        seed = 1 if args.seed is None else args.seed
        excitation = seat_test_input(cls.name, duration=args.duration, seed=seed, sample_rate=args.rate)
    else:
        excitation = generated(args)
    figures = record_figures(excitation, cls)
    excitation.to_csv(args.out)
    print(f"written       {args.out}: {excitation.n} rows, {excitation.duration:g} s at {excitation.sample_rate:g} Hz")
    if cls is not None:
        print(f"class         {cls.label}")
        print(f"target        PSD {cls.gs:g} (m/s^2)^2/Hz x Butterworth high-pass {cls.hp_hz:g} Hz "
              f"({cls.hp_poles} poles) x low-pass {cls.lp_hz:g} Hz ({cls.lp_poles} poles); RMS {cls.rms:g} m/s^2 in "
              f"{BAND_LOW_HZ:g}-{cls.f_up_hz:g} Hz (8-pole Butterworth each side); seed {excitation.source['seed']}")
    else:
        settings = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                             for k, v in excitation.source.items() if k != "kind")
        print(f"signal        {excitation.source['kind']}: {settings}")
    print(summary_line(figures))
    if args.json:
        files.write_json(args.json, {"file": str(args.out), "excitation": excitation.describe(),
                                     "class": None if cls is None else {**cls.row(), "label": cls.label},
                                     "figures": figures})
        print(f"written       {args.json}")
    return 0


def summary_line(figures: dict) -> str:
    """The record's numbers on one line: band RMS (with a class), unweighted RMS, peak-to-peak x."""
    band = f"band RMS {figures['band_rms']:.4f} m/s^2, " if "band_rms" in figures else ""
    return (f"record        {band}unweighted RMS {figures['rms_acceleration']:.4f} m/s^2, peak-to-peak "
            f"displacement {figures['peak_to_peak_displacement'] * 1e3:.2f} mm (max |v| "
            f"{figures['max_abs_velocity']:.4f} m/s, max |a| {figures['max_abs_acceleration']:.3f} m/s^2)")


def generated(args):
    """The --kind generator's signal, with --duration, --seed, --rate and each --arg."""
    kind = KIND_ALIASES.get(args.kind, args.kind)
    if kind not in KINDS:
        raise SeatrigError(f"unknown excitation kind {shown(args.kind)}: allowed are {', '.join(KINDS)}, band_noise "
                           "(or --class NAME for a seat-test input)")
    make = GENERATORS[kind]
    accepted = [name for name in inspect.signature(make).parameters if name not in ("duration", "sample_rate")]
    settings = {"duration": args.duration, "sample_rate": args.rate}
    if args.seed is not None:
        if "seed" not in accepted:
            raise SeatrigError(f"--seed does not apply to {kind}: it is not random")
        settings["seed"] = args.seed
    for item in args.arguments:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or name not in accepted or name == "seed":
            allowed = ", ".join(n for n in accepted if n != "seed")
            raise SeatrigError(f"--arg {shown(item)} is not a setting of {kind}: give NAME=VALUE with NAME one of "
                               f"{allowed} (--seed sets the seed)")
        try:
            settings[name] = finite_float(text)
        except argparse.ArgumentTypeError as exc:
            raise SeatrigError(f"--arg {name}: {exc}") from None
    missing = [n for n, prm in inspect.signature(make).parameters.items()
               if prm.default is inspect.Parameter.empty and n not in settings]
    if missing:
        raise SeatrigError(f"{kind} needs {', '.join(f'--arg {n}=VALUE' for n in missing)}")
    return make(**settings)


def list_classes() -> int:
    print(f"{'class':6s} {'standard':18s} {'HP Hz (poles)':>14s} {'LP Hz (poles)':>14s} {'Gs':>6s} "
          f"{'f_up Hz':>8s} {'RMS m/s^2':>9s}")
    for cls in CLASSES.values():
        same = f"  = {cls.same_as}" if cls.same_as else ""
        print(f"{cls.name:6s} {cls.standard:18s} {f'{cls.hp_hz:g} ({cls.hp_poles})':>14s} "
              f"{f'{cls.lp_hz:g} ({cls.lp_poles})':>14s} {cls.gs:6.2f} {cls.f_up_hz:8.2f} {cls.rms:9.2f}{same}")
    print("as reproduced by the HVLab toolbox; the standards' later editions may differ")
    return 0
