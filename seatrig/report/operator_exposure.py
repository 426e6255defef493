"""The report's operator table: what the conventional and the optimised seat mean for the
operator's working day (ISO 2631-1, Directive 2002/44/EC), on the report's floor and on
floors scaled to the ISO/TR 25398 fore-aft levels for track-type tractors.

Each level is applied at the floor: the whole floor signal (x, v, a) is scaled so that its
W_d-weighted RMS (k = 1) is the level (`seatrig.exposure.scaled_to_floor_level`), and both
designs are simulated again on it; friction and the end stops make the seat non-linear, so
the seat's values do not scale with the floor. The report's own level reuses the report's
two simulations. A design that diverges or fails on a floor gives a row without numbers
and the reason (`error`).
"""

from __future__ import annotations

from .. import exposure
from ..errors import SimulationDiverged
from ..simulation import simulate

#: Exposure time of the table (h): A(8), the exposure VDV and the caution zone are for it.
TABLE_HOURS = exposure.REFERENCE_HOURS
#: The floor levels of the table besides the report's own, lowest first: (name, W_d RMS m/s^2).
FLOOR_LEVELS = tuple(sorted(exposure.TR25398_FORE_AFT_M_S2.items(), key=lambda item: item[1]))
DESIGNS = ("conventional", "optimised")


def design_row(result) -> dict:
    """The table's numbers for one simulation (SI units, hours for hours_to_*; k = 1.4 and
    TABLE_HOURS of exposure for a8 and vdv_exposure)."""
    e = exposure.exposure_of(result, TABLE_HOURS)
    seat, floor = e["seat"], e["floor"]
    return {"error": None, "diverged": False,
            "floor_a_w": floor["a_w"], "seat_a_w": seat["a_w"], "a8": seat["a8"],
            "hours_to_eav": seat["hours_to_eav"], "hours_to_eav_vdv": seat["hours_to_eav_vdv"],
            "vdv_exposure": seat["vdv_exposure"], "seat_percent": e["seat_percent"],
            "seat_percent_vdv": e["seat_percent_vdv"], "caution_zone_a_w": seat["caution_zone"]["a_w_form"],
            "caution_zone_vdv": seat["caution_zone"]["vdv_form"], "buffer_contact": bool(result.buffer_contact)}


def failed_row(reason: str, diverged: bool) -> dict:
    return {"error": reason, "diverged": diverged}


def simulated_row(parameters, excitation, timestep: float) -> dict:
    """Simulate `parameters` on `excitation` (an Excitation or an `ExcitationRef`) and return
    its `design_row`; never raises: a divergence or any failure is a `failed_row`.
    Top-level and picklable: the report's executor runs it."""
    try:
        if hasattr(excitation, "resolve"):
            excitation = excitation.resolve()
        return design_row(simulate(parameters, excitation, timestep=timestep))
    except SimulationDiverged as exc:
        return failed_row(str(exc), True)
    except Exception as exc:  # noqa: BLE001 - a failed design is a row of the table, not a crash
        return failed_row(f"{type(exc).__name__}: {exc}", False)


def row_at_floor_level(parameters, excitation, job: dict, timestep: float) -> dict:
    """`simulated_row` of `parameters` on `excitation` scaled by job["scale"] (to the floor
    level job["floor_a_w"] m/s^2), in the signature of every batch evaluation
    (`optimisation.batch.BatchEvaluator`); the scaling runs in the worker, so the one
    excitation shared with the workers serves every level."""
    if hasattr(excitation, "resolve"):
        excitation = excitation.resolve()
    return simulated_row(parameters, exposure.scaled_by(excitation, job["scale"], job["floor_a_w"]), timestep)


def operator_exposure(conventional: tuple, optimised: tuple, excitation, timestep: float, executor=None) -> dict:
    """The operator table of report.json. `conventional` and `optimised` are (Parameters,
    SimulationResult on `excitation`); the scaled floors' simulations run on `executor`
    (a `concurrent.futures.Executor`, or serially with None) through the one batch evaluation."""
    from ..optimisation.batch import BatchEvaluator
    own = exposure.evaluate(excitation.a, excitation.sample_rate).a_w
    scaled = [exposure.scaled_to_floor_level(excitation, level) for _, level in FLOOR_LEVELS]
    jobs = [(designs[0], {"floor_a_w": floor.source["floor_a_w"], "scale": floor.source["scale"]})
            for floor in scaled for designs in (conventional, optimised)]
    evaluator = BatchEvaluator.on(executor, row_at_floor_level, conventional[0], excitation, timestep)
    rows = evaluator([job for _, job in jobs], parameters=[p for p, _ in jobs])
    levels = [{"name": "this run's floor", "target_floor_a_w": None, "scale": 1.0, "floor_a_w": own,
               "designs": {"conventional": design_row(conventional[1]), "optimised": design_row(optimised[1])}}]
    for i, ((name, level), floor) in enumerate(zip(FLOOR_LEVELS, scaled)):
        levels.append({"name": name, "target_floor_a_w": level, "scale": floor.source["scale"],
                       "floor_a_w": exposure.evaluate(floor.a, floor.sample_rate).a_w,
                       "designs": dict(zip(DESIGNS, rows[2 * i:2 * i + 2]))})
    return {"hours": TABLE_HOURS, "k_health": exposure.K_HEALTH_X,
            "a8_action": exposure.A8_ACTION_M_S2, "vdv_action": exposure.VDV_ACTION_M_S175,
            "caution_zone": {"a_w_bounds": list(exposure.caution_zone_bounds(TABLE_HOURS)["a_w"]),
                             "vdv_bounds": list(exposure.CAUTION_ZONE_VDV_M_S175)},
            "tr25398_levels": dict(FLOOR_LEVELS), "levels": levels}


def failures(table: dict) -> list[str]:
    """One sentence per design that has no numbers at some level."""
    return [f"{level['name']}, {label}: {row['error']}" for level in table["levels"]
            for label, row in level["designs"].items() if row["error"]]
