"""How far another machine's last bits can move TFE and travel.

    python benchmarks/input_sensitivity.py [--perturbations N] [--json FILE]

Seeded runs are identical bit for bit on one machine, but another CPU (another SIMD path of
numpy's FFT, another rounding in the compiled kernel) changes the last bits of the excitation
and of the arithmetic. The friction's stick-slip turns such differences into finite changes of
the trajectory: the travel (a peak over the record) moves most, TFE (an RMS ratio) little. This
measures it: the paper's seat and the default study's named points (docs/default_study.json),
each on the default excitation and on N copies of it (default 8) whose samples are scaled by
1 + k 2^-52 with k drawn from {-1, 0, +1} (a change of the last bit, as another machine's
excitation has), simulated with the default step. For each design: the TFE and travel of the
unchanged record and their spread over all the records ((max - min) / unchanged, in %), and for
a named point on how many records its travel is over its limit, and by how much at most.
Written: the table on stdout, every figure with `--json FILE` (atomically).
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

import numpy as np

from machine import machine, parser as script_parser
from seatrig import executors, files
from seatrig.evaluation import evaluate_design
from seatrig.excitation import Excitation, band_limited_noise
from seatrig.optimisation.batch import BatchEvaluator
from seatrig.parameters import Parameters
from seatrig.simulation import DEFAULT_TIMESTEP_S

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PERTURBATIONS = 8


def last_bit_copies(excitation: Excitation, count: int) -> list[Excitation]:
    """`count` copies of `excitation` with each sample scaled by 1 + k 2^-52, k in {-1, 0, 1}."""
    copies = []
    for seed in range(count):
        k = np.random.default_rng(seed).integers(-1, 2, excitation.a.size)
        scale = 1.0 + k * np.finfo(float).eps
        copies.append(Excitation(excitation.x * scale, excitation.v * scale, excitation.a * scale,
                                 excitation.sample_rate, excitation.source))
    return copies


def measure(perturbations: int = DEFAULT_PERTURBATIONS, workers: int | None = None) -> dict:
    study = json.loads((ROOT / "docs" / "default_study.json").read_text(encoding="utf-8"))["pareto"]
    designs = [("the paper's seat", Parameters.nominal().design, None)] + \
        [(f"point {p['point']}", p["design"], p["travel_limit"]) for p in study["points"]]
    base = band_limited_noise()
    records = [base, *last_bit_copies(base, perturbations)]
    parameters = Parameters.nominal()
    engine = executors.local(workers)
    try:
        # one batch of every design per record, through the evaluation every search uses
        batches = [BatchEvaluator.on(engine, evaluate_design, parameters, excitation, DEFAULT_TIMESTEP_S)(
            [design for _, design, _ in designs]) for excitation in records]
    finally:
        engine.shutdown()
    rows = []
    for j, (name, design, limit) in enumerate(designs):
        runs = [batch[j] for batch in batches]
        if any(r["tfe"] is None for r in runs):
            raise RuntimeError(f"{name}: a simulation failed")
        tfe, travel = np.array([r["tfe"] for r in runs]), np.array([r["travel"] for r in runs])
        rows.append({"design_name": name, "design": design, "tfe": float(tfe[0]), "travel": float(travel[0]),
                     "tfe_spread_percent": 100 * float(np.ptp(tfe) / tfe[0]),
                     "travel_spread_percent": 100 * float(np.ptp(travel) / travel[0]),
                     "travel_range": [float(travel.min()), float(travel.max())],
                     # a named point meets its limit on the record it was found on; on the changed ones?
                     "travel_limit": limit,
                     "over_the_limit_percent": None if limit is None else 100 * max(0.0, float(travel.max()) / limit - 1),
                     "records_over_the_limit": None if limit is None else int((travel > limit).sum())})
    # the breakaway spikes of the paper's seat (a peak of the seat frame's acceleration, m/s^2)
    from seatrig.simulation import simulate
    peaks = [float(np.abs(simulate(parameters, excitation).a1).max()) for excitation in records]
    rows[0]["seat_acceleration_peak"] = peaks[0]
    rows[0]["seat_acceleration_peak_range"] = [min(peaks), max(peaks)]
    return {"perturbations": perturbations, "excitation": base.describe(), "designs": rows,
            "max_tfe_spread_percent": max(r["tfe_spread_percent"] for r in rows),
            "median_tfe_spread_percent": statistics.median(r["tfe_spread_percent"] for r in rows),
            "max_travel_spread_percent": max(r["travel_spread_percent"] for r in rows),
            "median_travel_spread_percent": statistics.median(r["travel_spread_percent"] for r in rows),
            "named_points_over_their_limit": sum(1 for r in rows if r["records_over_the_limit"]),
            "max_over_the_limit_percent": max(r["over_the_limit_percent"] for r in rows if r["travel_limit"])}


def main(argv=None) -> int:
    parser = script_parser("benchmarks/input_sensitivity.py", __doc__)
    parser.add_argument("--perturbations", type=int, default=DEFAULT_PERTURBATIONS, metavar="N",
                        help=f"changed copies of the record (default {DEFAULT_PERTURBATIONS})")
    args = parser.parse_args(argv)
    if args.json:
        files.check_output_file(args.json)
    report = {"command": "python benchmarks/input_sensitivity.py"
                         + (f" --perturbations {args.perturbations}" if args.perturbations != DEFAULT_PERTURBATIONS else ""),
              "machine": machine(), **measure(args.perturbations, args.workers)}
    for row in report["designs"]:
        print(f"{row['design_name']:>16}: TFE {row['tfe']:.4f} (spread {row['tfe_spread_percent']:.3f} %), travel "
              f"{row['travel'] * 1e3:6.2f} mm (spread {row['travel_spread_percent']:.2f} %: "
              f"{row['travel_range'][0] * 1e3:.2f} to {row['travel_range'][1] * 1e3:.2f} mm)")
        if row["travel_limit"] is not None and row["records_over_the_limit"]:
            print(f"{'':>16}  over its limit {row['travel_limit'] * 1e3:.2f} mm on {row['records_over_the_limit']} of "
                  f"{report['perturbations'] + 1} records, by up to {row['over_the_limit_percent']:.2f} %")
    peak = report["designs"][0]
    print(f"the paper's seat's breakaway spikes: {peak['seat_acceleration_peak']:.2f} m/s^2 "
          f"({peak['seat_acceleration_peak_range'][0]:.2f} to {peak['seat_acceleration_peak_range'][1]:.2f})")
    print(f"largest spread: TFE {report['max_tfe_spread_percent']:.3f} %, travel {report['max_travel_spread_percent']:.2f} %"
          f" (medians {report['median_tfe_spread_percent']:.3f} %, {report['median_travel_spread_percent']:.2f} %)")
    if args.json:
        files.write_json(args.json, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
