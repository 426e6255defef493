"""The report's TFE-versus-VDV section: the seat optimised for TFE and the seat optimised for
the VDV ratio, on a floor with shocks, at a travel limit both searches can meet: the selected
Pareto design's own travel on that floor (the shocks move the seat further than the study's
floor did, so the study's limit may be below every design there, and two searches that both
fail the limit tell nothing about the criteria).

TFE is a ratio of RMS values: a few end-stop impacts barely move it. The VDV (fourth power)
weighs such peaks much more. So the two optima are searched on a floor with shocks
(`shock_floor`: the report's band noise with superposed half-sine pulses, SHOCK_PULSES),
each by `seatrig.optimisation.optimize` with the report's budget, seed, bounds, step and
executor, both warm-started at the selected Pareto design; each answer's numbers are those of
its final re-simulation (`OptimisationResult`: TFE, VDV ratio, travel, max |u|, end-stop
contact and the exposure of `seatrig.exposure.exposure_of`). `findings` says, from the run's
numbers, what the comparison shows.
"""

from __future__ import annotations

from pathlib import Path

from ..excitation import Excitation, shock_noise

#: The pulses superposed on the report's band noise (`seatrig.excitation.shock_noise`): a
#: half-sine of this floor acceleration (m/s^2) and duration (s), at this mean rate (1/s):
#: a vehicle hitting a bump every 2 s (a record too short for one pulse at that rate gets
#: one: the rate is raised to 1 / the time between the fades, see `shock_floor`).
SHOCK_PULSES = {"pulse_amplitude": 15.0, "pulse_duration": 0.1, "pulse_rate": 0.5}
#: The band noise's fade at each end (s; `band_limited_noise`'s default): no pulse lies there.
NOISE_FADE_S = 2.0
CRITERIA = ("tfe", "vdv")
LABELS = {"tfe": "optimised for TFE", "vdv": "optimised for VDV ratio"}


def shock_floor(excitation: Excitation) -> Excitation:
    """The default band noise (`band_limited_noise`'s defaults: 0.5-10 Hz, 1 m/s^2 RMS, seed
    2017) of the report excitation's duration and sample rate, plus SHOCK_PULSES (at least
    one pulse)."""
    between_fades = excitation.duration - 2 * NOISE_FADE_S
    rate = max(SHOCK_PULSES["pulse_rate"], 1.0 / between_fades) if between_fades > 0 else SHOCK_PULSES["pulse_rate"]
    return shock_noise(duration=excitation.duration, sample_rate=excitation.sample_rate, fade=NOISE_FADE_S,
                       **{**SHOCK_PULSES, "pulse_rate": rate})


def pulse_count(floor: Excitation) -> int:
    """How many pulses `shock_noise` put into `floor` (one per equal slot between the fades)."""
    source = floor.source
    return int(round(source["pulse_rate"] * (floor.t[-1] - 2 * source["fade"])))


def design_row(result) -> dict:
    """One row of the table from an `OptimisationResult` (SI units; hours for hours_to_eav;
    A(8) and exposure VDV with k = 1.4 for 8 h)."""
    seat = result.exposure["seat"]
    return {"design": dict(result.design), "feasible": bool(result.feasible), "tfe": result.tfe,
            "vdv_ratio": result.vdv_ratio, "travel": result.travel, "max_deflection": result.max_deflection,
            "buffer_contact": bool(result.buffer_contact), "a8": seat["a8"], "vdv_exposure": seat["vdv_exposure"],
            "hours_to_eav": seat["hours_to_eav"], "hours_to_eav_vdv": seat["hours_to_eav_vdv"],
            "evaluations": result.evaluations}


def criterion_comparison(parameters, excitation: Excitation, point: dict, folder: Path, bounds, budget: int,
                         seed: int, timestep: float, executor, resume: bool) -> dict:
    """report.json's `criterion_comparison`: both optimisations (their folders under
    `folder`, which `--resume` continues) and the table."""
    from .. import optimisation
    from ..simulation import simulate
    floor = shock_floor(excitation)
    study_limit = point.get("travel_limit") or point["travel"]
    # the warm start meets this limit, so each search has a feasible design from its first generation
    limit = simulate(parameters.with_design(**point["design"]), floor, timestep=timestep).travel
    rows = {}
    for criterion in CRITERIA:
        out = Path(folder) / criterion
        result = optimisation.optimize(parameters, floor, limit, bounds=bounds, budget=budget, seed=seed,
                                       executor=executor, out_dir=out,
                                       resume=resume and optimisation.resumable(out), x0=point["design"],
                                       sigma0=optimisation.WARM_SIGMA0, timestep=timestep, criterion=criterion)
        rows[criterion] = design_row(result)
    floor_exposure = result.exposure["floor"]
    table = {"travel_limit": limit, "study_travel_limit": study_limit,
             "travel_limit_source": "the selected Pareto design's travel on the shock floor",
             "q_C": parameters.q_C, "budget": budget, "seed": seed,
             "shock_floor": {**floor.describe(), "duration": floor.duration,
                             "pulses": pulse_count(floor), "a_w": floor_exposure["a_w"],
                             "vdv": floor_exposure["vdv"], "crest_factor": floor_exposure["crest_factor"]},
             "designs": rows}
    table["findings"] = findings(table)
    return table


def _change(new: float, old: float) -> float:
    return 100.0 * (new / old - 1.0)


def findings(table: dict) -> list[str]:
    """What the table shows, one sentence each, built from its numbers (nothing is concluded
    about the criteria from a search that did not meet the travel limit)."""
    t, v = table["designs"]["tfe"], table["designs"]["vdv"]
    q_c_mm = table["q_C"] * 1e3
    infeasible = [c for c, row in table["designs"].items() if not row["feasible"]]
    if infeasible:
        return [f"No design of the {table['designs'][c]['evaluations']} evaluations "
                f"{LABELS[c].replace('optimised', 'optimising')} met the travel limit "
                f"{table['travel_limit'] * 1e3:.2f} mm: its row is the least-violating design (travel "
                f"{table['designs'][c]['travel'] * 1e3:.2f} mm), and no conclusion about the two criteria is drawn; "
                "a larger --budget searches further." for c in infeasible]
    out = [f"Optimised for the VDV ratio, the seat's VDV ratio is {v['vdv_ratio']:.4f} against "
           f"{t['vdv_ratio']:.4f} for the TFE optimum ({_change(v['vdv_ratio'], t['vdv_ratio']):+.2f} %), "
           f"at a TFE of {v['tfe']:.4f} against {t['tfe']:.4f} ({_change(v['tfe'], t['tfe']):+.2f} %)."]
    if t["design"] == v["design"]:
        out.append("Both searches ended at the same design: on this floor and budget the two criteria rank the "
                   "designs alike.")
    contact = {k: row["buffer_contact"] for k, row in table["designs"].items()}
    if contact["tfe"] != contact["vdv"]:
        hits, free = ("tfe", "vdv") if contact["tfe"] else ("vdv", "tfe")
        out.append(f"The {LABELS[hits].replace('optimised', 'design optimised')} reaches the end stops "
                   f"(max |u| {table['designs'][hits]['max_deflection'] * 1e3:.2f} mm > q_C {q_c_mm:g} mm), the "
                   f"{LABELS[free].replace('optimised', 'design optimised')} stays inside the free travel "
                   f"(max |u| {table['designs'][free]['max_deflection'] * 1e3:.2f} mm).")
    else:
        state = "both reach the end stops" if contact["tfe"] else "neither reaches the end stops"
        out.append(f"At this limit {state} (max |u| {t['max_deflection'] * 1e3:.2f} and "
                   f"{v['max_deflection'] * 1e3:.2f} mm, q_C {q_c_mm:g} mm).")
    vdv_gap = abs(_change(v["vdv_ratio"], t["vdv_ratio"]))
    tfe_gap = abs(_change(v["tfe"], t["tfe"]))
    if t["design"] == v["design"]:
        pass  # nothing to tell apart
    elif vdv_gap > tfe_gap:
        out.append(f"Between the two designs the VDV ratio differs by {vdv_gap:.2f} % and TFE by {tfe_gap:.2f} %: "
                   "the VDV, a fourth-power measure, tells the designs' response to the shocks apart more than the "
                   "RMS ratio TFE, which averages the short impacts over the whole record.")
    else:
        out.append(f"Between the two designs TFE differs by {tfe_gap:.2f} % and the VDV ratio by {vdv_gap:.2f} %: "
                   "here the shocks do not separate the designs more in VDV than in RMS.")
    out.append(f"For the operator (8 h, k = 1.4): A(8) {t['a8']:.3f} vs {v['a8']:.3f} m/s², exposure VDV "
               f"{t['vdv_exposure']:.2f} vs {v['vdv_exposure']:.2f} m/s^1.75 (TFE optimum vs VDV optimum).")
    return out
