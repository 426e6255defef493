"""The reproduction study behind the report: every simulation it needs, as one plain dict.

`run_study` simulates the nominal ("conventional") design, runs the Pareto study
(`seatrig.optimisation.pareto_study`), picks the optimised design the way the paper does
(the lowest-TFE Pareto point whose deflection stays inside the free travel |u| <= q_C, so
the end-stop buffers are never touched; each candidate is simulated again to check it),
characterises both designs in the virtual lab (`seatrig.lab`), compares them with a design
optimised for several operators and under manufacturing tolerances, says what both mean for
the operator's daily exposure (`seatrig.report.operator_exposure`), compares the optima for
TFE and for the VDV ratio on a floor with shocks (`seatrig.report.criterion_comparison`),
draws the figures
(`seatrig.plots`) and returns what `report.json` holds. It writes into the output folder
only what those steps produce as files: `figures/*.png`, `lab/*.csv`, `pareto/` (the
study's own files, which `--resume` continues), `robust/` (the robust optimisation) and
`criteria/tfe`, `criteria/vdv` (the two optimisations on the shock floor).

Every sentence of the page that depends on the run is built here from the run's values
(`comparison_with_paper`, `model_choices`, `changed_parameters`, `rerun_command`), so the
page only lays out.
"""

from __future__ import annotations

import json
import platform
import shlex
from pathlib import Path
from typing import Callable

import numpy as np

from .. import __version__, files, lab, plots
from ..engineering import engineering_figures
from ..errors import SeatrigError, SimulationDiverged
from ..excitation import Excitation
from ..parameters import DesignBounds, Parameters
from ..simulation import DEFAULT_TIMESTEP_S, simulate
from .criterion_comparison import criterion_comparison
from .operator_exposure import operator_exposure

SCHEMA = "seatrig-report/1"
#: The paper's Table 3: measured on the real seat (conventional -> optimised).
PAPER_TABLE3 = {"conventional_tfe": 1.050, "conventional_travel_mm": 18.2, "optimised_tfe": 0.900,
                "optimised_travel_mm": 14.8, "tfe_improvement_percent": 14.2, "travel_improvement_percent": 18.6}
#: Decimals shown (and stored in report.json's `table`) per Table-3 column.
TABLE_DECIMALS = {"conventional_tfe": 3, "conventional_travel_mm": 2, "optimised_tfe": 3,
                  "optimised_travel_mm": 2, "tfe_improvement_percent": 1, "travel_improvement_percent": 1}
TABLE_COLUMNS = tuple(TABLE_DECIMALS)
#: Decimals of the paper's own Table 3.
PAPER_DECIMALS = {"conventional_tfe": 3, "conventional_travel_mm": 1, "optimised_tfe": 3,
                  "optimised_travel_mm": 1, "tfe_improvement_percent": 1, "travel_improvement_percent": 1}
#: Manufacturing tolerances of the robustness section (half-widths, uniform) of the machined
#: dimensions, in m: wire and orifice diameters to +/- 0.01 and 0.02 mm, orifice length to
#: +/- 0.2 mm.
DIMENSION_TOLERANCES_M = {"d_s": 0.01e-3, "d_o": 0.02e-3, "l_o": 0.2e-3}
#: Tolerances relative to the run's value, in percent: static friction to +/- 10 % (seals and
#: guides vary far more than machined dimensions).
RELATIVE_TOLERANCES_PERCENT = {"F_fs": 10.0}
REPORT_TOLERANCE_SAMPLES = 40
SELECTION_RULE = ("the lowest-TFE feasible Pareto point whose simulated deflection stays inside the free "
                  "travel (max |u| <= q_C: no buffer contact), as the paper chose point u")

#: What each docs/model.md §15 [choice] means for the run's value, as a clause (None: the run follows
#: the extracted text there). Keyed by the parameter that holds the choice.
_CHOICE_CLAUSES: dict[str, Callable[[object], str | None]] = {
    "zeta_extra": lambda v: ("the damper's extra loss term, whose symbol the extraction lost, is left out "
                             "(zeta_extra = 0)") if v == 0 else
                            f"the damper's extra loss term, whose symbol the extraction lost, is zeta_extra = {v:g}",
    "breakaway_sign": lambda v: ("the breakaway friction force acts along sgn(F_fa) (Karnopp) where the extracted "
                                 "text reads sgn(w)") if v == "active_force" else None,
    "delta_f_scales_static": lambda v: ("delta_f scales the static friction threshold as well as the kinetic force "
                                        "(the text is ambiguous)") if v else
                                       "delta_f scales the kinetic friction force only (the text is ambiguous)",
    "hands_reference": lambda v: None if v == "inertial" else
                                 ("the hands (k2, c2) act against the floor, not the inertial frame of the paper's "
                                  "matrices"),
}
#: Parameters whose exponents the extraction lost (docs/model.md §7): restored by choice.
_RESTORED_EXPONENTS = ("v_s", "a_f", "b_f")


def software_versions() -> dict:
    import cma
    import matplotlib
    import mujoco
    import numba
    import scipy
    return {"seatrig": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "mujoco": mujoco.__version__, "matplotlib": matplotlib.__version__,
            "numba": numba.__version__, "cma": cma.__version__}


def report_tolerances(parameters: Parameters) -> dict[str, float]:
    """The half-widths (SI units) of the robustness section for this run's parameters: the
    machined dimensions' DIMENSION_TOLERANCES_M and RELATIVE_TOLERANCES_PERCENT of the run's
    values (a parameter at 0 has no relative tolerance)."""
    tolerances = dict(DIMENSION_TOLERANCES_M)
    for name, percent in RELATIVE_TOLERANCES_PERCENT.items():
        value = abs(getattr(parameters, name))
        if value > 0:
            tolerances[name] = value * percent / 100.0
    return dict(sorted(tolerances.items(), key=lambda item: list(Parameters.names()).index(item[0])))


def select_optimised(pareto: dict, parameters: Parameters, excitation: Excitation,
                     timestep: float = DEFAULT_TIMESTEP_S):
    """(point dict, its SimulationResult, note) chosen by SELECTION_RULE.

    When no point stays inside the free travel, the one with the smallest deflection is
    taken and the note says so.
    """
    points = plots.pareto_points(pareto)
    if not points:
        raise SeatrigError("the Pareto study returned no feasible point: nothing to select")
    checked = []
    for pt in sorted(points, key=lambda pt: pt["tfe"]):
        result = simulate(parameters.with_design(**pt["design"]), excitation, timestep=timestep)
        if not result.buffer_contact:
            return pt, result, ""
        checked.append((float(np.max(np.abs(result.u))), pt, result))
    deflection, pt, result = min(checked, key=lambda c: c[0])
    return pt, result, (f"no Pareto point stays inside the free travel ±{parameters.q_C * 1e3:g} mm; the point "
                        f"with the smallest deflection ({deflection * 1e3:.2f} mm) is used instead")


def table3(conventional, optimised) -> tuple[dict, dict]:
    """(rounded as shown, raw) Table-3 numbers: TFE, s_tx (mm), improvements (%)."""
    raw = {"conventional_tfe": conventional.tfe, "conventional_travel_mm": conventional.travel * 1e3,
           "optimised_tfe": optimised.tfe, "optimised_travel_mm": optimised.travel * 1e3}
    raw["tfe_improvement_percent"] = 100.0 * (1.0 - optimised.tfe / conventional.tfe)
    raw["travel_improvement_percent"] = 100.0 * (1.0 - optimised.travel / conventional.travel)
    shown = {k: round(float(v), TABLE_DECIMALS[k]) for k, v in raw.items()}
    return shown, raw


def model_choices(parameters: Parameters) -> list[str]:
    """The docs/model.md §15 choices in effect in this run where the model departs from (or settles)
    the paper's extracted text, one clause each, from the run's own values."""
    restored = ", ".join(f"{name} = {getattr(parameters, name):g} {Parameters.describe(name)['unit']}"
                         for name in _RESTORED_EXPONENTS)
    clauses = [f"the exponents the extracted Table 2 lost are restored as {restored}"]
    for name, clause in _CHOICE_CLAUSES.items():
        text = clause(getattr(parameters, name))
        if text:
            clauses.append(text)
    return clauses


def changed_parameters(parameters: Parameters) -> list[dict]:
    """The parameters of the run that differ from the paper's nominal values (docs/model.md §2-§7), in
    the order of `Parameters.names()`: {name, value, nominal, unit, text ("F_fs = 100 N
    (paper 150 N)")}."""
    nominal = Parameters.nominal()
    changed = []
    for name in Parameters.names():
        value, paper = getattr(parameters, name), getattr(nominal, name)
        if value != paper:
            unit = Parameters.describe(name)["unit"]
            changed.append({"name": name, "value": value, "nominal": paper, "unit": unit,
                            "text": f"{name} = {_value_text(value, unit)} (paper {_value_text(paper, unit)})"})
    return changed


def _value_text(value, unit: str) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:g}" if unit in ("", "-") else f"{value:g} {unit}"


def comparison_with_paper(table: dict, excitation: Excitation, parameters: Parameters, optimised_point: int,
                          kept_points: list[int], travel_limits: int) -> dict:
    """How this run's Table 3 compares with the paper's, and why they differ, built from the
    run: {"agreement": the direction of each change and the numbers, "reasons": one sentence
    each (the excitation, the model choices in effect, the parameters changed from the
    paper's, which point is used)}. `comparison_sentence` joins them."""
    p = PAPER_TABLE3
    same_tfe = table["tfe_improvement_percent"] > 0
    same_travel = table["travel_improvement_percent"] > 0
    if same_tfe and same_travel:
        direction = "Both criteria improve, as in the paper"
    elif same_tfe or same_travel:
        direction = ("The direction of the change differs from the paper's for "
                     + ("the travel" if same_tfe else "TFE"))
    else:
        direction = "Neither criterion improves here, unlike in the paper"
    agreement = (f"{direction}: TFE {table['conventional_tfe']:.3f} → {table['optimised_tfe']:.3f} "
                 f"(improvement {table['tfe_improvement_percent']:.1f} %) and s_tx "
                 f"{table['conventional_travel_mm']:.2f} → {table['optimised_travel_mm']:.2f} mm "
                 f"(improvement {table['travel_improvement_percent']:.1f} %), "
                 f"against the paper's measured {p['conventional_tfe']:.3f} → {p['optimised_tfe']:.3f} "
                 f"(improvement {p['tfe_improvement_percent']} %) and {p['conventional_travel_mm']} → "
                 f"{p['optimised_travel_mm']} mm (improvement {p['travel_improvement_percent']} %). "
                 "The absolute values are not expected to agree:")
    kind = excitation.source.get("kind", "recorded")
    reasons = [f"The paper measured a real seat with a person on a vibration rig under its own excitation, whose "
               f"level it does not give; these are simulations of the 3-DOF model on a {excitation.duration:g} s "
               f"'{kind}' excitation ({excitation.describe()['measured']['rms_acceleration']:.2f} m/s² RMS).",
               "In the model, " + "; ".join(model_choices(parameters)) + "."]
    changed = changed_parameters(parameters)
    if changed:
        reasons.append("Changed from the paper's values for this run: " + ", ".join(c["text"] for c in changed) + ".")
    else:
        reasons.append("Every parameter has the paper's value.")
    if len(kept_points) == 1:
        kept = f"point {kept_points[0]} is the only one of the study's {travel_limits} left on the front"
    else:
        kept = (f"points {', '.join(str(n) for n in kept_points[:-1])} and {kept_points[-1]} of the study's "
                f"{travel_limits} remain on the front")
    reasons.append(f"The paper's optimised seat was a built configuration close to its point u, the last of its "
                   f"front; the optimised design here is the simulated Pareto point {optimised_point} itself ({kept}).")
    return {"agreement": agreement, "reasons": reasons}


def rerun_command(parameters: Parameters, excitation: Excitation, out_dir, points: int, budget, seed: int,
                  timestep: float, bounds: DesignBounds) -> str | None:
    """The `seatrig report` command line that repeats this run (None where the run's
    excitation or bounds cannot be given on the command line)."""
    from ..excitation import band_limited_noise
    words = ["seatrig", "report"]
    if excitation.source.get("kind") == "csv":
        words += ["--excitation", str(excitation.source["file"])]
    elif band_limited_noise(duration=excitation.duration, sample_rate=excitation.sample_rate).fingerprint \
            == excitation.fingerprint:
        if band_limited_noise(sample_rate=excitation.sample_rate).fingerprint != excitation.fingerprint:
            words += ["--duration", f"{excitation.duration:g}"]
    else:
        return None
    if bounds.to_dict() != DesignBounds().to_dict():
        return None
    for c in changed_parameters(parameters):
        value = c["value"]
        words += ["--set", f"{c['name']}={str(value).lower() if isinstance(value, bool) else value!r}"]
    words += ["--points", str(points), "--budget", str(budget), "--seed", str(seed), "--timestep", f"{timestep!r}",
              "--out", str(out_dir)]
    return " ".join(shlex.quote(w) for w in words)


def run_study(parameters: Parameters, excitation: Excitation, out_dir, points: int = 10, budget: int | None = None,
              seed: int = 0, timestep: float = DEFAULT_TIMESTEP_S, resume: bool = False,
              bounds: DesignBounds = DesignBounds(), executor=None,
              progress: Callable[[str], None] | None = None,
              tolerance_samples: int = REPORT_TOLERANCE_SAMPLES) -> dict:
    """Run the whole study with `timestep` (s) everywhere; returns what report.json holds.

    Writes the figures, lab curves and the optimisers' folders into `out_dir` (not the page:
    see `seatrig.report.page`). A diverging conventional design raises `SimulationDiverged`
    before the study starts (every comparison of the report is against it).
    """
    from .. import optimisation

    say = progress or (lambda message: None)
    out = files.ensure_writable_folder(out_dir)
    if resume:
        check_resumable(out / "report.json", excitation)
    figdir = files.ensure_writable_folder(out / "figures")
    labdir = files.ensure_writable_folder(out / "lab")
    say("simulating the nominal (conventional) design")
    try:
        conventional = simulate(parameters, excitation, timestep=timestep)
    except SimulationDiverged as exc:
        raise SimulationDiverged(f"the conventional (nominal) design diverged, and every comparison of the report "
                                 f"is against it: {exc}", exc.time_s) from None
    say("running the Pareto study")
    kwargs = {} if budget is None else {"budget": budget}
    study = optimisation.pareto_study(parameters, excitation, points=points, bounds=bounds, seed=seed,
                                      executor=executor, out_dir=out / "pareto", resume=resume,
                                      timestep=timestep, **kwargs)
    pareto = study.to_dict()
    point, optimised, selection_note = select_optimised(pareto, parameters, excitation, timestep)
    best = parameters.with_design(**point["design"])
    ordered = plots.pareto_points(pareto)

    say("characterising both designs in the virtual lab")
    tests = lab.default_tests()
    labs = [lab.characterise(parameters, "conventional", tests, timestep=timestep),
            lab.characterise(best, "optimised", tests, timestep=timestep)]
    for r in labs:
        r.write_csv(labdir)

    say("drawing the figures")
    figures = {}
    drawn = [parameters, best]
    fc = plots.force_characteristics(drawn, figdir, labels=["conventional", "optimised"], bounds=bounds,
                                     friction_loops=lab.friction_loops(plots.friction_loop_designs(drawn, True, bounds)))
    figures["force_characteristics"], figures["design_variables"] = fc
    # the designs the Pareto figure shows, simulated here unless they are the two already simulated
    simulated = (conventional, optimised)
    designs = [p for _, p in plots.pareto_figure_designs(pareto, parameters)]
    shown = [next((r for r in simulated if r.parameters == p), None) or simulate(p, excitation, timestep=timestep)
             for p in designs]
    figures["pareto_front"], figures["pareto"], *hv_figure = plots.pareto_figures(
        pareto, parameters, shown, figdir, friction_loops=lab.friction_loops(designs))
    if hv_figure:
        figures["pareto_hypervolume"] = hv_figure[0]
    figures["comparison"] = plots.comparison_figure(conventional, optimised, figdir / "comparison.png")
    figures["lab"] = plots.lab_figure(labs, figdir / "lab_characteristics.png")
    figures["time_histories"] = plots.response_figures(optimised, figdir / "optimised", "png")[0]

    say("comparing with a design optimised for light, paper and heavy operators, and under tolerances")
    robust = robustness_section(parameters, excitation, best, point, out / "robust", bounds=bounds,
                                budget=pareto.get("budget", budget), seed=seed, timestep=timestep, executor=executor,
                                resume=resume, samples=tolerance_samples)

    say("simulating both designs on floors scaled to the ISO/TR 25398 levels")
    operator = operator_exposure((parameters, conventional), (best, optimised), excitation, timestep, executor)

    say("optimising for TFE and for the VDV ratio on a floor with shocks")
    criteria = criterion_comparison(parameters, excitation, point, out / "criteria", bounds=bounds,
                                    budget=pareto.get("budget", budget), seed=seed, timestep=timestep,
                                    executor=executor, resume=resume)

    shown, raw = table3(conventional, optimised)
    comparison = comparison_with_paper(shown, excitation, parameters, point["point"], [pt["point"] for pt in ordered],
                                       points)
    nominal = pareto.get("nominal")
    return {
        "schema": SCHEMA,
        "table": shown, "table_raw": raw, "paper_table3": PAPER_TABLE3,
        "comparison_sentence": " ".join([comparison["agreement"], *comparison["reasons"]]),
        "comparison": comparison,
        "model_choices": model_choices(parameters),
        "changed_parameters": changed_parameters(parameters),
        "selection_rule": SELECTION_RULE, "selection_note": selection_note,
        "conventional": {"design": parameters.design, "engineering": engineering_figures(parameters),
                         **_criteria(conventional)},
        # `pareto_point` is the study's own number (`point` in pareto.json and pareto.csv)
        "optimised": {"design": best.design, "engineering": engineering_figures(best), "pareto_point": point["point"],
                      "travel_limit": point.get("travel_limit"), **_criteria(optimised)},
        "lab": {r.label: dict(r.figures) for r in labs},
        "lab_tests": [{"name": t.name, "waveform": t.waveform, "frequency_hz": t.frequency,
                       "amplitude_m": t.amplitude, "mounted": list(t.mounted)} for t in tests],
        "lab_tests_text": lab.describe_tests(tests),
        "robustness": robust,
        "operator_exposure": operator,
        "criterion_comparison": criteria,
        "pareto": {"points": [{"point": pt["point"], "design": pt["design"], "tfe": pt["tfe"], "travel": pt["travel"],
                               "travel_limit": pt.get("travel_limit"), "feasible": pt.get("feasible", True)}
                              for pt in ordered],
                   "removed": [{"point": pt["point"], "travel_limit": pt.get("travel_limit"),
                                "removed_because": pt.get("removed_because")} for pt in pareto.get("dominated", [])],
                   "nominal": _nominal_in_study(nominal, out / "pareto"),
                   "evaluations": pareto.get("evaluations"),
                   "method": pareto.get("method"),
                   "front_size": len(pareto.get("front") or []),
                   "hypervolume": {k: v for k, v in (pareto.get("hypervolume") or {}).items() if k != "attainment"}
                   or None,
                   # the best 10-, 20-, 50-design subsets' share of the front's HV (front_measures)
                   "front_measures": pareto.get("front_measures"),
                   "folder": str(out / "pareto")},
        "settings": {"points": points, "budget": pareto.get("budget", budget), "seed": seed, "timestep": timestep,
                     "bounds": bounds.to_dict()},
        "rerun_command": rerun_command(parameters, excitation, out_dir, points, pareto.get("budget", budget), seed,
                                       timestep, bounds),
        "parameters": parameters.to_dict(),
        "excitation": excitation.describe(),
        "versions": software_versions(),
        "figures": {k: str(Path(v).relative_to(out)) for k, v in figures.items()},
        "units": {"travel": "m", "travel_mm": "mm", "design": "SI (m, -)"},
    }


def robustness_section(parameters: Parameters, excitation: Excitation, paper_optimum: Parameters, point: dict,
                       folder: Path, bounds: DesignBounds, budget: int, seed: int, timestep: float, executor,
                       resume: bool, samples: int) -> dict:
    """The paper-style optimum against one optimised for ISO 7096's light and heavy operators
    and the paper's subject together (worst-case TFE, the same travel limit in every case),
    each in every case and under `report_tolerances` (seeded Monte Carlo), all with `timestep`."""
    from .. import optimisation, robustness
    from ..cases import builtin_cases
    from ..evaluation import CasesObjective
    cases = builtin_cases(parameters, excitation)
    objective = CasesObjective(cases, "worst")
    limit = point.get("travel_limit") or point["travel"]
    tolerances = report_tolerances(parameters)
    robust = optimisation.optimize(parameters, excitation, limit, bounds=bounds, budget=budget, seed=seed,
                                   executor=executor, out_dir=folder, resume=resume and optimisation.resumable(folder),
                                   x0=paper_optimum.design, sigma0=optimisation.WARM_SIGMA0, timestep=timestep,
                                   evaluate=objective)
    rows = {}
    for label, design in (("conventional", parameters.design), ("paper-style optimum", paper_optimum.design),
                          ("robust optimum", robust.design)):
        record = objective(None, None, design, timestep)
        mc = robustness.monte_carlo(parameters.with_design(**design), excitation, tolerances, samples=samples,
                                    seed=seed, travel_limit=limit, executor=executor, timestep=timestep)
        rows[label] = {"design": design, "cases": record["cases"], "worst_tfe": record["tfe"],
                       "worst_travel": record["travel"], "error": record["error"],
                       "tolerances": {"tfe_p95": mc["tfe"]["p95"] if mc["tfe"] else None,
                                      "travel_p95": mc["travel"]["p95"] if mc["travel"] else None,
                                      "p_exceed": mc["p_exceed"], "failed": mc["diverged"]}}
    return {"travel_limit": limit, "cases": [c.description for c in cases], "tolerances": tolerances,
            "tolerances_percent": {k: v for k, v in RELATIVE_TOLERANCES_PERCENT.items() if k in tolerances},
            "samples": samples, "robust_feasible": robust.feasible, "designs": rows}


def check_resumable(path: Path, excitation: Excitation) -> None:
    """Refuse to resume in a folder whose earlier report used another excitation or seatrig
    version (before anything runs; the Pareto study checks its own files as well)."""
    if not path.is_file():
        return
    try:
        earlier = json.loads(path.read_text("utf-8"))
        fingerprint = earlier["excitation"]["fingerprint"]
        version = earlier["versions"]["seatrig"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise SeatrigError(f"--resume: {path} is not a seatrig report ({exc}); use another --out") from None
    if fingerprint != excitation.fingerprint:
        raise SeatrigError(f"--resume: the report in {path.parent} was made with another excitation (fingerprint "
                           f"{fingerprint}, now {excitation.fingerprint}); use the same excitation or another --out")
    if version != __version__:
        raise SeatrigError(f"--resume: the report in {path.parent} was made by seatrig {version}, this is "
                           f"{__version__}; rerun without --resume or use another --out")


def _nominal_in_study(nominal: dict | None, folder: Path) -> dict | None:
    """The study's evaluation of the nominal design; where it failed, `error` says so."""
    if nominal is None or nominal.get("tfe") is not None:
        return nominal
    reason = nominal.get("error") or f"the reason is in {folder / 'journal.jsonl'}"
    return {**nominal, "error": f"the Pareto study's evaluation of the nominal design failed: {reason}"}


def _criteria(result) -> dict:
    return {"tfe": result.tfe, "travel": result.travel, "max_deflection": float(np.max(np.abs(result.u))),
            "buffer_contact": result.buffer_contact, "seat_weighted_rms": result.seat_weighted_rms,
            "floor_weighted_rms": result.floor_weighted_rms}
