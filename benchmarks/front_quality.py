"""How good a Pareto front each search method finds for its evaluations and its wall time.

    python benchmarks/front_quality.py [--out DIR] [--workers N] [--quick]

Runs are kept in DIR (one folder each); running it again resumes where it stopped.

For each excitation (the default one and a second, different one: the report's shock floor,
30 s), each method at several budgets and seeds runs a whole `pareto_study` (resumable: one
folder per run under `out/`), beside large-budget runs of both methods (`REFERENCES`:
today's 10 points x 240 evaluations and COMO-CMA-ES with 2400, no HV rule, no gap filling).
The *best-known front* of an excitation is the non-dominated union of every evaluation of
those large-budget runs (the best front seen by any method at a large budget); its reference point
is (the travel of its lowest-TFE design, the nominal design's TFE), the study's own default
rule applied to the best front. Every run's HV is then rebuilt after each of its
evaluations from its evaluations.csv, as a fraction of the best-known HV: the curves
HV-versus-evaluations and HV-versus-wall-time (the wall time of evaluation n from the run's
progress record, interpolated within a generation). Also kept: each run's per-limit optima
against today's (the first reference run's) at today's own limits (the archive's best within each),
its own named points against the best-known front's best design within each point's travel
(the worst, in % TFE), its staircase gap against the best-known front (`front_measures.staircase_gap`: the worst relative
TFE gap over the best-known front's travel range, and over the first reference run's range of
travel limits) and the HV of its best 10-, 20- and 50-design
subsets as fractions of the best-known HV.

Written: `out/front_quality.json` (every curve and the medians over seeds) and
`out/front_quality.png`. The figures depend on the machine and its load: the JSON records
both (`machine.machine`).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import statistics
import time
from pathlib import Path

from machine import machine
from seatrig import files
from seatrig.excitation import Excitation, band_limited_noise, shock_noise
from seatrig.optimisation import pareto_study
from seatrig.optimisation.front import FrontArchive, hypervolume, reference_point
from seatrig.optimisation.front_measures import SUBSET_SIZES, best_subset_hypervolume, staircase_gap
from seatrig.optimisation.records import Evaluation
from seatrig.optimisation.gap_filling import DEFAULT_FILL_BUDGET
from seatrig.optimisation.polish import DEFAULT_POLISH_PER_LIMIT
from seatrig.optimisation.stopping import HypervolumeStopping
from seatrig.parameters import Parameters
from seatrig.plots.canvas import _figure, _styled, save
from seatrig.report.criterion_comparison import SHOCK_PULSES


@dataclasses.dataclass(frozen=True)
class Config:
    """One way of running the study: `method`, `budget` (its meaning is the method's), `points`
    and the HV rule (`hv_fraction` 0: off)."""

    method: str
    budget: int
    points: int = 10
    hv_fraction: float = HypervolumeStopping().fraction
    hv_window: int = HypervolumeStopping().window
    fill: int = DEFAULT_FILL_BUDGET
    polish: int = DEFAULT_POLISH_PER_LIMIT

    @property
    def name(self) -> str:
        hv = f"hv{self.hv_fraction:g}x{self.hv_window}" if self.hv_fraction else "nohv"
        return f"{self.method}-{self.points}p-b{self.budget}-{hv}-fill{self.fill}" + \
            (f"-polish{self.polish}" if self.polish else "")


#: What is compared (each with the default HV rule and gap filling): the ε-constraint method
#: at three per-limit budgets, COMO-CMA-ES at two budgets in all and the surrogate search at its default.
CONFIGS = (Config("epsilon", 32), Config("epsilon", 48), Config("epsilon", 80), Config("comocma", 400),
           Config("comocma", 800), Config("surrogate", 600))
#: The large-budget runs whose union is the best-known front: today's method (10 x 240) and
#: COMO-CMA-ES with 2400 evaluations, both without the HV rule and without gap filling.
REFERENCES = (Config("epsilon", 240, hv_fraction=0.0, fill=0, polish=0),
              Config("comocma", 2400, hv_fraction=0.0, fill=0, polish=0))
SEEDS = (0, 1, 2)


def excitations(quick: bool = False) -> dict[str, Excitation]:
    """The default excitation and a second, different one: the report's shock floor (band
    noise with half-sine pulses), 30 s. `quick`: 6 s and 8 s versions (for the tests)."""
    if quick:
        return {"default": band_limited_noise(duration=6.0), "shock": shock_noise(duration=8.0, **SHOCK_PULSES)}
    return {"default": band_limited_noise(), "shock": shock_noise(duration=30.0, **SHOCK_PULSES)}


def run_one(parameters: Parameters, excitation: Excitation, config: Config, seed: int, folder: Path,
            executor) -> dict:
    """One study (resumed when its folder holds an interrupted one); its evaluation sequence
    and the wall time of each generation's end."""
    times: list[tuple[float, int]] = []
    per_point: dict = {}
    start = time.perf_counter()

    def progress(info):  # the study's evaluation count: 17 before the searches, then each search's own
        per_point[info.get("point")] = info["evaluations"]
        times.append((time.perf_counter() - start, 17 + sum(per_point.values())))

    done = folder / "pareto_study.json"
    if done.is_file():
        study = json.loads(done.read_text("utf-8"))
        timing = json.loads((folder / "timing.json").read_text("utf-8"))
    else:
        from seatrig.optimisation import resumable
        resume = (folder / "study.json").is_file() or resumable(folder)
        result = pareto_study(parameters, excitation, config.points, None, budget=config.budget, seed=seed,
                              executor=executor, out_dir=folder, resume=resume, progress=progress,
                              method=config.method, stopping=HypervolumeStopping(config.hv_fraction, config.hv_window),
                              fill=config.fill, polish=config.polish)
        study = result.to_dict()
        timing = {"wall_s": time.perf_counter() - start, "generations": times, "resumed": resume}
        files.write_json(folder / "timing.json", timing)
    sequence = []
    with open(folder / "evaluations.csv", newline="") as f:
        for row in csv.DictReader(f):
            sequence.append((float(row["travel"]), float(row["tfe"])) if row["tfe"] and row["travel"] else None)
    return {"config": dataclasses.asdict(config), "name": config.name, "seed": seed, "folder": str(folder),
            "study": study, "sequence": sequence, "timing": timing}


def _curve(sequence, reference, best_hv, step: int) -> list[list[float]]:
    archive = FrontArchive()
    archive.sequence = list(sequence)
    return [[n, hv / best_hv] for n, hv in archive.attainment(reference, step)]


def _time_of(n: int, generations: list, wall_s: float) -> float:
    """Wall time (s) at which evaluation n had finished: the first generation end with at least n."""
    for t, count in generations:
        if count >= n:
            return t
    return wall_s


def _say(message: str) -> None:
    print(message, flush=True)


def measure(out_dir, quick: bool = False, seeds=SEEDS, configs=CONFIGS, references=REFERENCES, executor=None,
            say=_say, floors=None) -> dict:
    """Run everything (resuming what `out_dir` holds) and write front_quality.json and .png;
    `floors`: only these of `excitations` (default: both)."""
    out = files.ensure_writable_folder(out_dir)
    parameters = Parameters.nominal()
    report = {"machine": machine(), "quick": quick, "excitations": {}}
    for name, excitation in excitations(quick).items():
        if floors is not None and name not in floors:
            continue
        runs = []
        for config in [*references, *configs]:
            for seed in ([0] if config in references else seeds):
                say(f"{name}: {config.name}, seed {seed}")
                runs.append(run_one(parameters, excitation, config, seed, out / name / config.name / f"seed{seed}",
                                    executor))
        nominal_tfe = runs[0]["study"]["nominal"]["tfe"]
        # the best-known front: every evaluation of the large-budget runs, of every method
        every = [p for r in runs[:len(references)] for p in r["sequence"] if p is not None]
        soft_end = min(every, key=lambda p: p[1])
        ref = reference_point(soft_end[0], nominal_tfe)
        best_hv = hypervolume(every, ref)
        union_hv = hypervolume([p for r in runs for p in r["sequence"] if p is not None], ref)
        limits = runs[0]["study"]["travel_limits"]
        best_known = FrontArchive()
        best_known.extend(Evaluation({}, travel=p[0], tfe=p[1]) for p in every)
        ref_points = {p["point"]: p for p in runs[0]["study"]["points"]}
        rows = []
        for r in runs:
            step = 8
            curve = _curve(r["sequence"], ref, best_hv, step)
            timing = r["timing"]
            curve_time = [[_time_of(n, timing["generations"], timing["wall_s"]), f] for n, f in curve]
            archive = FrontArchive()
            archive.extend(Evaluation({}, travel=p[0], tfe=p[1]) for p in r["sequence"] if p is not None)
            excess, excess_known = [], []
            for i, limit in enumerate(limits, start=1):
                best = archive.best_within(limit)
                if i in ref_points and best is not None:
                    excess.append(100 * (best.tfe - ref_points[i]["tfe"]) / ref_points[i]["tfe"])
                known = best_known.best_within(limit)
                if best is not None and known is not None:
                    excess_known.append(100 * (best.tfe - known.tfe) / known.tfe)
            # the run's own named points against the best-known front at their travel
            at_travel = [100 * (p["tfe"] - known.tfe) / known.tfe for p in r["study"]["points"]
                         if (known := best_known.best_within(p["travel"])) is not None]
            pairs = [p for p in r["sequence"] if p is not None]
            gap = staircase_gap(pairs, every)
            # over the reference run's travel range only (its named points' limits): the stiff end
            # below it holds designs stiffer than any corner, which a run may not have tried
            gap_limits = staircase_gap(pairs, every, (limits[0], limits[-1]))
            subsets = {k: best_subset_hypervolume(pairs, ref, k)[0] / best_hv for k in SUBSET_SIZES}
            rows.append({"name": r["name"], "config": r["config"], "seed": r["seed"], "folder": r["folder"],
                         "staircase_gap": gap.to_dict(), "staircase_gap_over_limits": gap_limits.to_dict(),
                         "best_subset_hv_fraction": {str(k): v for k, v in subsets.items()},
                         "evaluations": len(r["sequence"]), "wall_s": timing["wall_s"],
                         "resumed": timing.get("resumed", False),
                         "hv_fraction": curve[-1][1], "curve_evaluations": curve, "curve_wall_s": curve_time,
                         "worst_limit_excess_percent": max(excess) if excess else None,
                         # against the best-known front's best design within each of those limits
                         "worst_limit_excess_vs_best_known_percent": max(excess_known) if excess_known else None,
                         "worst_named_point_excess_at_its_travel_percent": max(at_travel) if at_travel else None,
                         "search": r["study"].get("search")})
        summary = {}
        for config in [*references, *configs]:
            mine = [row for row in rows if row["name"] == config.name]
            summary[config.name] = {
                "runs": len(mine),
                "median_evaluations": statistics.median(row["evaluations"] for row in mine),
                "median_wall_s": statistics.median(row["wall_s"] for row in mine),
                "median_hv_fraction": statistics.median(row["hv_fraction"] for row in mine),
                "median_hv_fraction_at_800": statistics.median(_at(row["curve_evaluations"], 800) for row in mine),
                # the staircase gap against the best-known front (None: infinite, the run's front
                # does not reach down to the best-known front's smallest travel)
                "median_staircase_gap_percent": _median_or_none(row["staircase_gap"]["percent"] for row in mine),
                "median_staircase_gap_over_limits_percent": _median_or_none(
                    row["staircase_gap_over_limits"]["percent"] for row in mine),
                "median_best_subset_hv_fraction": {str(k): statistics.median(
                    row["best_subset_hv_fraction"][str(k)] for row in mine) for k in SUBSET_SIZES},
                "median_worst_limit_excess_vs_best_known_percent": statistics.median(
                    row["worst_limit_excess_vs_best_known_percent"] for row in mine)
                if all(row["worst_limit_excess_vs_best_known_percent"] is not None for row in mine) else None,
                "median_worst_named_point_excess_at_its_travel_percent": statistics.median(
                    row["worst_named_point_excess_at_its_travel_percent"] for row in mine)
                if all(row["worst_named_point_excess_at_its_travel_percent"] is not None for row in mine) else None,
                "median_worst_limit_excess_percent": statistics.median(
                    row["worst_limit_excess_percent"] for row in mine if row["worst_limit_excess_percent"] is not None)
                if any(row["worst_limit_excess_percent"] is not None for row in mine) else None}
        report["excitations"][name] = {"excitation": excitation.describe(), "reference_point": list(ref),
                                       "best_known_hypervolume": best_hv,
                                       "best_known_from": [c.name for c in references],
                                       "union_of_every_run_hypervolume": union_hv,
                                       "best_known_front_size": _front_size(every),
                                       "runs": rows, "summary": summary}
        say(f"{name}: best-known HV {best_hv:.6g} (reference travel {ref[0] * 1e3:.3f} mm, TFE {ref[1]:.4f}); "
            f"the union of every run's evaluations: {100 * union_hv / best_hv:.2f} % of it")
        for k, v in summary.items():
            say(f"  {k:34s} evaluations {v['median_evaluations']:6.0f}  wall {v['median_wall_s']:6.1f} s  "
                f"HV {100 * v['median_hv_fraction']:6.2f} %  "
                f"(at 800 evaluations {100 * v['median_hv_fraction_at_800']:6.2f} %)"
                f"  worst limit +{v['median_worst_limit_excess_percent'] or 0:.2f} % TFE"
                f" (vs best-known {v['median_worst_limit_excess_vs_best_known_percent'] or 0:+.2f} %;"
                f" named points at their travel {v['median_worst_named_point_excess_at_its_travel_percent'] or 0:+.2f} %)"
                f"  staircase gap {_percent(v['median_staircase_gap_percent'])}"
                f" (over the limits {_percent(v['median_staircase_gap_over_limits_percent'])})"
                "  best " + "/".join(str(k) for k in SUBSET_SIZES) + " designs "
                + "/".join(f"{100 * f:.2f}" for f in v["median_best_subset_hv_fraction"].values()) + " %")
    files.write_json(out / "front_quality.json", report)
    front_quality_figure(report, out / "front_quality.png")
    return report


@_styled
def front_quality_figure(report: dict, path) -> Path:
    """The curves of `measure`: for each excitation, HV (as a fraction of the
    best-known front's) against evaluations and against wall time, one line per run, one
    colour per configuration; the 99.5 % target line and 800 evaluations / 60 s marked. A run
    that was resumed has no wall-time curve (its clock covers only its last part)."""
    names = list(report["excitations"])
    fig, axes = _figure((13.0, 4.6 * len(names)), len(names), 2, squeeze=False)
    for row, name in zip(axes, names):
        data = report["excitations"][name]
        configs = list(data["summary"])
        for run in data["runs"]:
            colour = f"C{configs.index(run['name']) % 10}"
            first = run["seed"] == min(r["seed"] for r in data["runs"] if r["name"] == run["name"])
            # a resumed run's clock covers only its last part: no wall-time curve for it
            panels = [(row[0], run["curve_evaluations"])] + ([] if run.get("resumed") else [(row[1], run["curve_wall_s"])])
            for ax, curve in panels:
                x = [c[0] for c in curve]
                y = [100 * c[1] for c in curve]
                ax.plot(x, y, color=colour, lw=1.2, alpha=0.85, label=run["name"] if first else None)
                ax.plot(x[-1:], y[-1:], "o", color=colour, ms=4)
        # room above for runs that beat the best-known front; the wall-time axis for the runs
        # compared (the large-budget reference runs, minutes long, leave it to the right)
        top = max([100.2] + [100 * run["hv_fraction"] + 0.3 for run in data["runs"]])
        compared = [run["wall_s"] for run in data["runs"] if run["name"] not in data["best_known_from"]]
        for ax, xlabel, mark in ((row[0], "evaluations", 800), (row[1], "wall time (s)", 60)):
            ax.axhline(99.5, color="k", lw=0.8, ls="--")
            ax.axvline(mark, color="k", lw=0.8, ls=":")
            ax.set(xlabel=xlabel, ylabel="HV / best-known HV (%)", ylim=(90, top),
                   title=f"{name} excitation: HV against {xlabel}")
        if compared:
            row[1].set_xlim(0, max(90.0, 1.3 * max(compared)))
        row[0].legend(fontsize=8, loc="lower right")
    return save(fig, path)


def _median_or_none(values):
    """The median, an infinite value (None) counting as the largest; None when it is one."""
    ranked = sorted(values, key=lambda v: (v is None, v if v is not None else 0.0))
    if not ranked:
        return None
    if len(ranked) % 2 == 1:
        return ranked[len(ranked) // 2]
    a, b = ranked[len(ranked) // 2 - 1], ranked[len(ranked) // 2]
    return None if a is None or b is None else (a + b) / 2


def _percent(value) -> str:
    return "infinite" if value is None else f"{value:+.3f} %"


def _front_size(pairs) -> int:
    archive = FrontArchive()
    archive.extend(Evaluation({}, travel=p[0], tfe=p[1]) for p in pairs)
    return len(archive.front)


def _at(curve: list, n: int) -> float:
    """The curve's HV fraction at n evaluations (its last value when it stopped before)."""
    value = curve[0][1] if curve else 0.0
    for m, f in curve:
        if m > n:
            break
        value = f
    return value


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(prog="front_quality.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="front_quality", help="output folder (runs are resumed from it)")
    parser.add_argument("--quick", action="store_true", help="short excitations, small budgets, one seed (tests)")
    parser.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    parser.add_argument("--seeds", type=int, default=len(SEEDS), metavar="N",
                        help=f"seeds of each configuration (default {len(SEEDS)}: {', '.join(map(str, SEEDS))})")
    parser.add_argument("--floors", nargs="+", default=None, choices=("default", "shock"),
                        help="only these excitations (default: both)")
    parser.add_argument("--configs", nargs="+", default=None, metavar="METHOD[:BUDGET]",
                        help="only these of the configurations, e.g. epsilon:80 surrogate (default: all; the "
                             "references always run)")
    args = parser.parse_args(argv)
    from seatrig import executors
    engine = executors.local(args.workers)
    try:
        if args.quick:
            measure(args.out, quick=True, seeds=(0,), configs=(Config("epsilon", 16, points=3, fill=16),
                                                               Config("comocma", 48, points=3, fill=16),
                                                               Config("surrogate", 48, points=3, fill=16)),
                    references=(Config("epsilon", 24, points=3, hv_fraction=0.0, fill=0),
                                Config("comocma", 64, points=3, hv_fraction=0.0, fill=0)), executor=engine)
        else:
            configs = tuple(c for c in CONFIGS if args.configs is None
                            or c.method in args.configs or f"{c.method}:{c.budget}" in args.configs)
            measure(args.out, seeds=tuple(range(args.seeds)), configs=configs, executor=engine, floors=args.floors)
    finally:
        engine.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
