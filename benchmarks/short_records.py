"""Would short records pay as a cheap stand-in for screening designs near the front?

    python benchmarks/short_records.py [--study DIR] [--designs N] [--json FILE]

A shorter record of the same excitation (one input realisation for every design) costs less
to simulate but gives a biased, noisy TFE and travel. Near the front, what is left to find is
about 0.1 % TFE (docs/optimisation.md, "The surrogate method, by measurement"), so a stand-in
only helps a search if, after its bias is taken out, its error is well under that, or at least
if it orders the designs as the full record does.

Takes the N designs (default 150) of a finished default `seatrig pareto` study (`--study DIR`;
without it, the default study is run first, seed 0, in a temporary folder) nearest its front
(the smallest TFE excess over the study's best design at a travel no larger), simulates each
on the default excitation's record and on records of 10 s and 20 s (`band_limited_noise` with
only the duration changed), and reports for each duration: the wall time of the batch on the
local pool, the TFE's mean relative error (the bias), the standard deviation of the relative
error (the spread left after the bias), Spearman's rank correlation with the full record's
TFE (`scipy.stats.spearmanr`), the same for the travel, and the share of design pairs whose
full-record TFEs differ by 0.1 to 1 % (the pairs a screen must tell apart) that the short record
puts in the wrong order.
Written: the table on stdout, every figure with `--json FILE` (atomically).
"""

from __future__ import annotations

import csv
import itertools
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

from machine import load_average, machine, parser as script_parser
from seatrig import executors, files
from seatrig.evaluation import evaluate_design
from seatrig.excitation import band_limited_noise
from seatrig.optimisation.batch import BatchEvaluator
from seatrig.parameters import DESIGN_VARIABLES, Parameters
from seatrig.simulation import DEFAULT_TIMESTEP_S

#: The short records compared with the default excitation's 60 s.
SHORT_DURATIONS_S = (10.0, 20.0)
DEFAULT_DESIGNS = 150
#: The pairs a screen must order: full-record TFEs this far apart (relative), the size of what is
#: left to find near the front, up to ten times it (pairs farther apart any stand-in orders).
ORDER_RESOLUTION = (1e-3, 1e-2)


def near_front_designs(study: Path, count: int) -> list[dict]:
    """The `count` distinct feasible designs of `study`'s evaluations.csv with the smallest TFE
    excess over the study's best TFE at a travel no larger than theirs."""
    rows = [r for r in csv.DictReader((study / "evaluations.csv").open(encoding="utf-8"))
            if r["tfe"] and r["travel"] and r["diverged"] in ("0", "", "False")]
    names = DESIGN_VARIABLES
    seen, designs = set(), []
    for r in rows:
        design = {k: float(r[k]) for k in names}
        key = tuple(design.values())
        if key not in seen:
            seen.add(key)
            designs.append((design, float(r["travel"]), float(r["tfe"])))
    by_travel = sorted(designs, key=lambda d: d[1])
    best, staircase = np.inf, []
    for _, travel, tfe in by_travel:  # the best TFE at a travel no larger
        best = min(best, tfe)
        staircase.append(best)
    excess = [tfe / best - 1 for (_, _, tfe), best in zip(by_travel, staircase)]
    order = np.argsort(excess, kind="stable")[:count]
    return [by_travel[i][0] for i in order]


def _misordered(full: np.ndarray, short: np.ndarray) -> tuple[float, int]:
    """Of the pairs whose full TFEs differ by ORDER_RESOLUTION (relative), the share the short
    record orders the other way, and how many pairs that is."""
    pairs = wrong = 0
    low, high = ORDER_RESOLUTION
    for i, j in itertools.combinations(range(len(full)), 2):
        if low <= abs(full[i] / full[j] - 1) < high:
            pairs += 1
            wrong += (full[i] < full[j]) != (short[i] < short[j])
    return (wrong / pairs if pairs else float("nan")), pairs


def measure(designs: list[dict], durations=SHORT_DURATIONS_S, workers: int | None = None) -> dict:
    parameters = Parameters.nominal()
    full_excitation = band_limited_noise()
    records, walls = {}, {}
    engine = executors.local(workers)
    try:
        # the pool is started (and the kernel compiled) before anything is timed
        BatchEvaluator.on(engine, evaluate_design, parameters, band_limited_noise(duration=4.0),
                          DEFAULT_TIMESTEP_S)(designs[:engine.workers])
        for duration in (full_excitation.duration, *durations):
            excitation = full_excitation if duration == full_excitation.duration else \
                band_limited_noise(duration=duration)
            batch = BatchEvaluator.on(engine, evaluate_design, parameters, excitation, DEFAULT_TIMESTEP_S)
            start = time.perf_counter()
            out = batch(designs)
            walls[duration] = time.perf_counter() - start
            if any(r["tfe"] is None for r in out):
                raise RuntimeError(f"a design failed on the {duration:g} s record")
            records[duration] = out
    finally:
        engine.shutdown()
    full = records[full_excitation.duration]
    tfe_full = np.array([r["tfe"] for r in full])
    travel_full = np.array([r["travel"] for r in full])
    rows = [{"duration_s": full_excitation.duration, "wall_s": walls[full_excitation.duration]}]
    for duration in durations:
        tfe = np.array([r["tfe"] for r in records[duration]])
        travel = np.array([r["travel"] for r in records[duration]])
        error, travel_error = tfe / tfe_full - 1, travel / travel_full - 1
        misordered, pairs = _misordered(tfe_full, tfe)
        rows.append({"duration_s": duration, "wall_s": walls[duration],
                     "cost_vs_full": walls[duration] / walls[full_excitation.duration],
                     "tfe_bias_percent": 100 * float(error.mean()),
                     "tfe_spread_percent": 100 * float(error.std(ddof=1)),
                     "tfe_spearman": float(stats.spearmanr(tfe, tfe_full).statistic),
                     "tfe_misordered_pairs": misordered, "tfe_pairs_compared": pairs,
                     "travel_bias_percent": 100 * float(travel_error.mean()),
                     "travel_spread_percent": 100 * float(travel_error.std(ddof=1)),
                     "travel_spearman": float(stats.spearmanr(travel, travel_full).statistic)})
    return {"designs": len(designs), "order_resolution": ORDER_RESOLUTION,
            "tfe_range_of_the_designs": [float(tfe_full.min()), float(tfe_full.max())],
            "workers": engine.workers, "records": rows}


def main(argv=None) -> int:
    parser = script_parser("benchmarks/short_records.py", __doc__)
    parser.add_argument("--study", metavar="DIR", help="a finished default `seatrig pareto` folder "
                                                       "(default: run it, seed 0)")
    parser.add_argument("--designs", type=int, default=DEFAULT_DESIGNS, metavar="N",
                        help=f"designs nearest the front (default {DEFAULT_DESIGNS})")
    args = parser.parse_args(argv)
    if args.json:
        files.check_output_file(args.json)
    start_load = list(load_average())
    with tempfile.TemporaryDirectory() as tmp:
        study = Path(args.study) if args.study else Path(tmp)
        if not args.study:
            print("... the default study, seed 0", file=sys.stderr, flush=True)
            subprocess.run([sys.executable, "-m", "seatrig.cli", "-q", "pareto", "--out", tmp], check=True,
                           stdout=subprocess.DEVNULL)
        designs = near_front_designs(study, args.designs)
    print(f"... {len(designs)} designs on records of 60, "
          + ", ".join(f"{d:g}" for d in SHORT_DURATIONS_S) + " s", file=sys.stderr, flush=True)
    report = {"command": "python benchmarks/short_records.py" + (f" --designs {args.designs}"
                                                                 if args.designs != DEFAULT_DESIGNS else ""),
              "machine": machine(), "load_average_at_start_1_5_15min": start_load, **measure(designs, workers=args.workers)}
    report["load_average_at_end_1_5_15min"] = list(load_average())
    for row in report["records"]:
        line = f"{row['duration_s']:5.0f} s record: {row['wall_s']:6.2f} s for {report['designs']} designs"
        if "tfe_bias_percent" in row:
            line += (f" ({row['cost_vs_full']:.2f} of the full record's)  TFE bias {row['tfe_bias_percent']:+.2f} %,"
                     f" spread {row['tfe_spread_percent']:.2f} %, Spearman {row['tfe_spearman']:.4f},"
                     f" misordered {100 * row['tfe_misordered_pairs']:.1f} % of the {row['tfe_pairs_compared']} pairs 0.1-1 % apart;"
                     f"  travel bias {row['travel_bias_percent']:+.2f} %, spread {row['travel_spread_percent']:.2f} %")
        print(line)
    if args.json:
        files.write_json(args.json, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
