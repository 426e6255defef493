"""The runs whose numbers the README quotes: the default Pareto study (`seatrig pareto`, seed 0)
and `seatrig optimize` at the paper's seat's own travel (budget 240). Writes their numbers
(evaluations, front, hypervolume, named points, the point `seatrig report` picks, the optimum)
to docs/default_study.json, which tests/test_doc_numbers.py holds the docs to. They are the
same at every run on one machine; another CPU's last bits move them (docs/model.md §14). Wall
times are not recorded here: they depend on the machine (`python benchmarks/bench.py` measures
them).

    python scripts/doc_numbers.py [--pareto DIR] [--optimize DIR] [--out docs/default_study.json]

With --pareto/--optimize the finished run in DIR is summarised instead of run again.
"""

import argparse
import json
import sys
import tempfile
from pathlib import Path

import seatrig
from seatrig.cli import main as seatrig_main
from seatrig.engineering import engineering_figures

OPTIMIZE_BUDGET = 240


def run_pareto(folder: Path) -> None:
    if seatrig_main(["pareto", "--out", str(folder)]) != 0:
        sys.exit("seatrig pareto failed")


def run_optimize(folder: Path, limit: float) -> None:
    if seatrig_main(["optimize", "--travel-limit", repr(limit), "--budget", str(OPTIMIZE_BUDGET),
                     "--out", str(folder)]) != 0:
        sys.exit("seatrig optimize failed")


def report_pick(points: dict) -> dict:
    """The named point `seatrig report` compares with the paper's seat (`select_optimised`)."""
    from seatrig.excitation import band_limited_noise
    from seatrig.report.study import select_optimised
    point, result, note = select_optimised(points, seatrig.Parameters.nominal(), band_limited_noise())
    return {"point": point["point"], "tfe": point["tfe"], "travel": point["travel"],
            "max_deflection": float(abs(result.u).max()), "note": note}


def summary(pareto_dir: Path, optimize_dir: Path) -> dict:
    points = json.loads((pareto_dir / "pareto.json").read_text())
    study = json.loads((pareto_dir / "pareto_study.json").read_text())
    result = json.loads((optimize_dir / "result.json").read_text())
    nominal = seatrig.Parameters.nominal()
    return {
        "seatrig": seatrig.__version__,
        "pareto": {"command": "seatrig pareto --out DIR", "evaluations": study["evaluations"],
                   "corners": len(study["corners"]), "method": study["search"]["method"],
                   "search": study["search"]["evaluations"], "sobol_start": study["search"]["initial"],
                   "polish": study["search"]["polish"]["evaluations"],
                   "gap_filling": study["search"]["gap_filling"]["evaluations"],
                   "non_dominated": len(points["front"]), "hypervolume": points["hypervolume"]["value"],
                   "reference_point": points["hypervolume"]["reference_point"],
                   "nominal": {"tfe": study["nominal"]["tfe"], "travel": study["nominal"]["travel"]},
                   "points": [{"point": p["point"], "travel_limit": p["travel_limit"], "travel": p["travel"],
                               "tfe": p["tfe"], "design": p["design"], "found_by": p["found_by"]}
                              for p in points["points"]],
                   "report_pick": report_pick(points)},
        "optimize": {"command": f"seatrig optimize --travel-limit {result['travel_limit']!r} --budget "
                                f"{OPTIMIZE_BUDGET} --out DIR",
                     "travel_limit": result["travel_limit"], "tfe": result["tfe"], "travel": result["travel"],
                     "design": result["design"], "nominal_tfe": result["nominal"]["tfe"],
                     "nominal_travel": result["nominal"]["travel"],
                     "spring_rate": engineering_figures(nominal.with_design(**result["design"]))["spring_rate_N_per_m"],
                     "nominal_spring_rate": nominal.spring_rate},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pareto", type=Path, help="a finished `seatrig pareto --out DIR` folder to summarise")
    parser.add_argument("--optimize", type=Path, help="a finished optimize folder (the paper's seat's own travel)")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "docs" / "default_study.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        pareto_dir = args.pareto or Path(tmp) / "pareto"
        if args.pareto is None:
            run_pareto(pareto_dir)
        optimize_dir = args.optimize or Path(tmp) / "optimize"
        if args.optimize is None:
            travel = json.loads((pareto_dir / "pareto_study.json").read_text())["nominal"]["travel"]
            run_optimize(optimize_dir, travel)
        data = summary(pareto_dir, optimize_dir)
    args.out.write_text(json.dumps(data, indent=2) + "\n")
    print(f"written {args.out}")


if __name__ == "__main__":
    main()
