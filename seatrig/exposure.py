"""ISO 2631-1:1997 evaluation of one frequency-weighted acceleration record, and what it
means for an operator's working day.

Built on the weightings of `seatrig.iso2631` (W_d fore-aft on the seat surface, W_k
vertical). For one record:

- basic method (ISO 2631-1 §6.1): weighted RMS a_w (m/s^2) over the whole record;
- additional methods (§6.3): running RMS with linear integration, tau = 1 s, and its
  maximum MTVV (m/s^2); VDV = (integral of a_w(t)^4 dt)^(1/4) (m/s^1.75);
  crest factor = peak |a_w(t)| / a_w;
- the standard's checks for when the basic method is not enough (§6.2, §6.3.3): crest
  factor > 9, MTVV / a_w > 1.5, VDV / (a_w T^(1/4)) > 1.75;
- health (Annex B, k = 1.4 for x on the seat surface): the daily exposure
  A(8) = k a_w sqrt(T_e / 8 h) and the exposure VDV = k VDV (T_e / T_record)^(1/4)
  against Directive 2002/44/EC (A(8): action 0.5, limit 1.15 m/s^2; VDV: action 9.1,
  limit 21 m/s^1.75) with the hours at which each is reached; the health guidance caution
  zone of Annex B in both of its forms (`caution_zone_bounds`);
- comfort (Annex C, k = 1): a_w on the approximate reaction scale;
- SEAT (ISO 10326-1): 100 x seat a_w / floor a_w, and the same ratio of VDVs;
- the seat surface's three axes (`evaluate_axes`, `axes_assessment`): x and y weighted by
  W_d, z by W_k, each summarised as above with its own k (health 1.4, 1.4, 1); health on
  the highest axis (Directive 2002/44/EC: the highest of 1.4 a_wx, 1.4 a_wy, a_wz, and of
  the VDVs alike), comfort by the vector sum a_v (ISO 2631-1 §6.5, k = 1 on the seat);
- a simulated run (`exposure_of`): the floor against the seat on the run's axis, fore-aft
  (W_d, k = 1.4) for the horizontal seat, vertical z (W_k, k = 1) for the vertical seat.

The running RMS uses the record only (samples before t = 0 count as zero), so its first
second ramps up and never exceeds a full window's value of a stationary signal. The W_d
filter starts from rest: a record that starts in mid-vibration has a start transient of
about a second. For a sine that starts abruptly at t = 0 (measured, 1-8 Hz) MTVV comes out
up to 6 % high and the peak, so the crest factor, up to 40 % high (8 Hz, where W_d is
small and the transient is not); the whole-record a_w and VDV of a 120 s record move by
less than 0.2 %. Records that start and end quietly have no such transient.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import iso2631
from .errors import SeatrigError, finite, shown

#: Multiplying factors k (ISO 2631-1 §7.2.3, §8.2.2): x on the seat surface.
K_HEALTH_X = 1.4
K_COMFORT_X = 1.0
#: The seat surface's three translational axes: the weighting of each (ISO 2631-1 §7.2 health,
#: §8.2 comfort: W_d for x and y, W_k for z) and its multiplying factor k for health (§7.2: 1.4,
#: 1.4, 1; Directive 2002/44/EC, Annex part B, point 1: "1.4 a_wx, 1.4 a_wy, a_wz for a seated
#: or standing worker") and for comfort on the seat surface (§8.2: 1, 1, 1).
K_HEALTH_Y, K_HEALTH_Z = 1.4, 1.0
K_COMFORT_Y, K_COMFORT_Z = 1.0, 1.0
AXES = {
    "x": {"weighting": "Wd", "k_health": K_HEALTH_X, "k_comfort": K_COMFORT_X},
    "y": {"weighting": "Wd", "k_health": K_HEALTH_Y, "k_comfort": K_COMFORT_Y},
    "z": {"weighting": "Wk", "k_health": K_HEALTH_Z, "k_comfort": K_COMFORT_Z},
}
#: Running-RMS integration time (s), ISO 2631-1 §6.3.1 (recommended tau = 1 s).
RUNNING_RMS_TAU_S = 1.0
#: When the basic method may underestimate (ISO 2631-1 §6.2, §6.3.3).
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_TO_RMS_RATIO_LIMIT = 1.75
#: Directive 2002/44/EC Art. 3(2): whole-body daily exposure action and limit values.
A8_ACTION_M_S2 = 0.5
A8_LIMIT_M_S2 = 1.15
VDV_ACTION_M_S175 = 9.1
VDV_LIMIT_M_S175 = 21.0
#: Reference duration of A(8) and of the caution zone (h).
REFERENCE_HOURS = 8.0
#: ISO 2631-1:1997 Annex B, Figure B.1, health guidance caution zone. Equation (B.1),
#: a_w T^(1/2) = const: the zone's lower and upper limits at 8 h (m/s^2); at T hours they
#: are these times sqrt(8 h / T) (at 4 h: 0.61 and 1.22 m/s^2). Equation (B.2), the VDV
#: form: the zone lies between these vibration dose values (m/s^1.75). As reproduced in the
#: literature (the standard's own page was not available to us): see README, "Exposure".
CAUTION_ZONE_8H_M_S2 = (0.43, 0.86)
CAUTION_ZONE_VDV_M_S175 = (8.5, 17.0)
#: ISO 2631-1:1997 Annex C (C.2.3): approximate reactions to a_w (k = 1) in public
#: transport; the ranges overlap on purpose (the standard's own wording).
COMFORT_SCALE = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)
#: ISO/TR 25398:2006 fore-aft (x) examples for track-type tractors (m/s^2), used as floor
#: W_d levels (k = 1) by `scaled_to_floor_level`.
TR25398_FORE_AFT_M_S2 = {"dozing": 0.74, "ripping": 1.25, "transfer": 0.87}


@dataclasses.dataclass(frozen=True, eq=False)
class RecordEvaluation:
    """ISO 2631-1 values of one weighted record (m/s^2, m/s^1.75, s; k not applied)."""

    weighted: np.ndarray        # a_w(t), m/s^2
    running_rms: np.ndarray     # a_w(t0) over the preceding tau, m/s^2
    sample_rate: float          # Hz
    a_w: float
    mtvv: float
    vdv: float
    peak: float

    @property
    def duration(self) -> float:
        """Record length T (s): samples times the sampling interval."""
        return self.weighted.size / self.sample_rate

    @property
    def crest_factor(self) -> float:
        return self.peak / self.a_w if self.a_w > 0 else math.nan

    @property
    def mtvv_ratio(self) -> float:
        return self.mtvv / self.a_w if self.a_w > 0 else math.nan

    @property
    def vdv_to_rms_ratio(self) -> float:
        """VDV / (a_w T^(1/4)), the record's VDV against the one its RMS would give (ISO 2631-1
        §6.3.3; not the seat/floor `criteria.vdv_ratio`): 1.107 for a sine ((3/8)^(1/4) x sqrt 2),
        1.32 for Gaussian noise."""
        return self.vdv / (self.a_w * self.duration ** 0.25) if self.a_w > 0 else math.nan

    def checks(self) -> dict:
        """The standard's three checks: each ratio, its limit and whether it is exceeded."""
        return {name: {"value": value, "limit": limit, "exceeded": bool(value > limit)}
                for name, value, limit in (("crest_factor", self.crest_factor, CREST_FACTOR_LIMIT),
                                           ("mtvv_ratio", self.mtvv_ratio, MTVV_RATIO_LIMIT),
                                           ("vdv_to_rms_ratio", self.vdv_to_rms_ratio, VDV_TO_RMS_RATIO_LIMIT))}

    @property
    def basic_method_sufficient(self) -> bool:
        return not any(c["exceeded"] for c in self.checks().values())


def running_rms(weighted_acceleration, sample_rate: float, tau: float = RUNNING_RMS_TAU_S) -> np.ndarray:
    """Running RMS with linear integration (ISO 2631-1 eq. 2): sqrt(1/tau integral over
    [t0 - tau, t0] of a_w^2 dt) at every sample t0; samples before the record count as 0."""
    aw = np.asarray(weighted_acceleration, float)
    n = max(1, int(round(tau * sample_rate)))
    energy = np.concatenate([[0.0], np.cumsum(aw * aw)])
    start = np.maximum(np.arange(1, aw.size + 1) - n, 0)
    window = energy[1:] - energy[start]
    return np.sqrt(np.maximum(window, 0.0) / n)


def evaluate(acceleration, sample_rate: float, weighted: bool = False, curve: str = "Wd") -> RecordEvaluation:
    """Evaluate one record: raw acceleration (m/s^2), weighted here by `curve` (W_d by
    default), or `weighted=True` for a record that is already frequency-weighted."""
    a = np.asarray(acceleration, float)
    if a.ndim != 1 or a.size < 2:
        raise SeatrigError("an acceleration record must be a 1-D array of at least 2 samples")
    if not np.all(np.isfinite(a)):
        raise SeatrigError(f"the acceleration record holds NaN or infinite values (first at sample {int(np.flatnonzero(~np.isfinite(a))[0])})")
    aw = a if weighted else iso2631.weighted(a, sample_rate, curve)
    rr = running_rms(aw, sample_rate)
    return RecordEvaluation(weighted=aw, running_rms=rr, sample_rate=float(sample_rate),
                            a_w=iso2631.rms(aw), mtvv=float(np.max(rr)),
                            vdv=iso2631.dose(aw, sample_rate), peak=float(np.max(np.abs(aw))))


# --- health: daily exposure --------------------------------------------------------------

#: The longest daily exposure (h): A(8) and the exposure VDV are per working day, which has 24 hours.
MAX_DAILY_HOURS = 24.0


def _check_hours(hours: float) -> float:
    if not (isinstance(hours, (int, float)) and not isinstance(hours, bool) and finite(hours)
            and 0 < hours <= MAX_DAILY_HOURS):
        raise SeatrigError(f"exposure time {shown(hours)} h is not allowed: a daily exposure must be > 0 h and at most "
                           f"{MAX_DAILY_HOURS:g} h")
    return float(hours)


def a8(a_w: float, hours: float, k: float = K_HEALTH_X) -> float:
    """Daily exposure A(8) = k a_w sqrt(T_e / 8 h) (m/s^2) for `hours` of exposure T_e."""
    return k * a_w * math.sqrt(_check_hours(hours) / REFERENCE_HOURS)


def vdv_exposure(vdv: float, record_s: float, hours: float, k: float = K_HEALTH_X) -> float:
    """Exposure VDV = k VDV (T_e / T_record)^(1/4) (m/s^1.75): the record repeated for T_e."""
    return k * vdv * (_check_hours(hours) * 3600.0 / record_s) ** 0.25


def hours_to_a8(a_w: float, a8_value: float, k: float = K_HEALTH_X) -> float:
    """Hours of exposure at which A(8) reaches `a8_value`: 8 h (a8_value / (k a_w))^2."""
    return REFERENCE_HOURS * (a8_value / (k * a_w)) ** 2 if a_w > 0 else math.inf


def hours_to_vdv(vdv: float, record_s: float, vdv_value: float, k: float = K_HEALTH_X) -> float:
    """Hours at which the exposure VDV reaches `vdv_value`: T_record (vdv_value / (k VDV))^4."""
    return record_s * (vdv_value / (k * vdv)) ** 4 / 3600.0 if vdv > 0 else math.inf


def caution_zone_bounds(hours: float) -> dict:
    """ISO 2631-1 Annex B health guidance caution zone for an exposure of `hours`:
    the (lower, upper) k a_w (m/s^2) from eq. (B.1), a_w T^(1/2) = const through the 8 h
    limits, and the (lower, upper) VDV (m/s^1.75) of the VDV form (B.2)."""
    scale = math.sqrt(REFERENCE_HOURS / _check_hours(hours))
    lo, hi = CAUTION_ZONE_8H_M_S2
    return {"a_w": (lo * scale, hi * scale), "vdv": CAUTION_ZONE_VDV_M_S175}


def _zone(value: float, bounds) -> str:
    lo, hi = bounds
    return "below" if value < lo else ("above" if value > hi else "within")


def comfort_reactions(a_w: float) -> list[str]:
    """The ISO 2631-1 Annex C reactions whose range holds a_w (k = 1); ranges overlap."""
    return [label for lo, hi, label in COMFORT_SCALE if lo <= a_w <= hi]


def record_summary(ev: RecordEvaluation, hours: float = REFERENCE_HOURS, k: float = K_HEALTH_X,
                   k_comfort: float = K_COMFORT_X) -> dict:
    """What `assess --json` and `simulate --json` write for one record (SI units; hours for
    the hours_to_* keys; a8 and vdv_exposure with the health factor `k` (1.4, x) for `hours`
    of exposure; comfort with `k_comfort`)."""
    hours = _check_hours(hours)
    T = ev.duration
    k_aw = k * ev.a_w
    exposure_vdv = vdv_exposure(ev.vdv, T, hours, k)
    zone = caution_zone_bounds(hours)
    return {
        "a_w": ev.a_w, "mtvv": ev.mtvv, "vdv": ev.vdv, "crest_factor": ev.crest_factor, "peak": ev.peak,
        "duration_s": T,
        "a8": a8(ev.a_w, hours, k), "vdv_exposure": exposure_vdv,
        "hours_to_eav": hours_to_a8(ev.a_w, A8_ACTION_M_S2, k), "hours_to_elv": hours_to_a8(ev.a_w, A8_LIMIT_M_S2, k),
        "hours_to_eav_vdv": hours_to_vdv(ev.vdv, T, VDV_ACTION_M_S175, k),
        "hours_to_elv_vdv": hours_to_vdv(ev.vdv, T, VDV_LIMIT_M_S175, k),
        "checks": ev.checks(), "basic_method_sufficient": ev.basic_method_sufficient,
        "caution_zone": {"k_a_w": k_aw, "a_w_bounds": list(zone["a_w"]), "a_w_form": _zone(k_aw, zone["a_w"]),
                         "vdv_bounds": list(zone["vdv"]), "vdv_form": _zone(exposure_vdv, zone["vdv"])},
        "comfort": comfort_reactions(k_comfort * ev.a_w),
    }


# --- the seat surface's three axes ------------------------------------------------------------

def evaluate_axes(records: dict, sample_rate: float) -> dict:
    """{axis: RecordEvaluation} of raw accelerations {axis: array} (axes "x", "y", "z", any
    subset), each weighted by its axis's curve (W_d for x and y, W_k for z)."""
    unknown = [a for a in records if a not in AXES]
    if unknown:
        raise SeatrigError(f"unknown axis {unknown[0]!r}: the seat surface's axes are {', '.join(AXES)}")
    if not records:
        raise SeatrigError("no axis to assess: give at least one of x, y, z")
    return {axis: evaluate(records[axis], sample_rate, curve=AXES[axis]["weighting"])
            for axis in AXES if axis in records}


def axes_assessment(evaluations: dict, hours: float = REFERENCE_HOURS) -> dict:
    """The assessment of the seat surface's axes `evaluations` ({axis: RecordEvaluation}, any
    subset of x, y, z, each weighted by its axis's curve: `evaluate_axes`):

    - "axes": per axis, `record_summary` with that axis's k (health: 1.4, 1.4, 1; comfort 1)
      and its "weighting", "k", "k_a_w" and "k_vdv" (k times the record's VDV);
    - "overall": health by Directive 2002/44/EC (Annex part B, point 1) / ISO 2631-1 §7.2, the highest
      axis: "a8" = the largest k a_w sqrt(T_e / 8 h) and "a8_axis" the axis that gives it,
      "vdv_exposure" and "vdv_axis" the same for k VDV (T_e / T)^(1/4) (ties go to the first
      of x, y, z); the hours at which the governing axis reaches the action and limit values;
      whether each value is exceeded; comfort (ISO 2631-1 §6.5, §8.2) by the vector sum of the
      axes given, a_v = sqrt(sum of (k a_w)^2) with k = 1, on the Annex C scale.
    """
    hours = _check_hours(hours)
    unknown = [a for a in evaluations if a not in AXES]
    if unknown:
        raise SeatrigError(f"unknown axis {unknown[0]!r}: the seat surface's axes are {', '.join(AXES)}")
    if not evaluations:
        raise SeatrigError("no axis to assess: give at least one of x, y, z")
    evaluations = {axis: evaluations[axis] for axis in AXES if axis in evaluations}
    axes = {}
    for axis, ev in evaluations.items():
        spec = AXES[axis]
        k = spec["k_health"]
        axes[axis] = {"weighting": spec["weighting"], "k": k, "k_comfort": spec["k_comfort"],
                      "k_a_w": k * ev.a_w, "k_vdv": k * ev.vdv,
                      **record_summary(ev, hours, k, spec["k_comfort"])}
    a8_axis = max(axes, key=lambda a: axes[a]["a8"])          # max() keeps the first of equals
    vdv_axis = max(axes, key=lambda a: axes[a]["vdv_exposure"])
    a8_value, vdv_value = axes[a8_axis]["a8"], axes[vdv_axis]["vdv_exposure"]
    a_v = math.sqrt(sum((s["k_comfort"] * s["a_w"]) ** 2 for s in axes.values()))
    exceeded = {"a8_action": a8_value > A8_ACTION_M_S2, "a8_limit": a8_value > A8_LIMIT_M_S2,
                "vdv_action": vdv_value > VDV_ACTION_M_S175, "vdv_limit": vdv_value > VDV_LIMIT_M_S175}
    overall = {
        "axes_assessed": list(axes), "axes_not_given": [a for a in AXES if a not in axes],
        "a8": a8_value, "a8_axis": a8_axis, "vdv_exposure": vdv_value, "vdv_axis": vdv_axis,
        "hours_to_eav": axes[a8_axis]["hours_to_eav"], "hours_to_elv": axes[a8_axis]["hours_to_elv"],
        "hours_to_eav_vdv": axes[vdv_axis]["hours_to_eav_vdv"], "hours_to_elv_vdv": axes[vdv_axis]["hours_to_elv_vdv"],
        "exceeded": exceeded,
        "action_value_exceeded": exceeded["a8_action"] or exceeded["vdv_action"],
        "limit_value_exceeded": exceeded["a8_limit"] or exceeded["vdv_limit"],
        "a_v": a_v, "comfort": comfort_reactions(a_v),
        "basic_method_sufficient": all(s["basic_method_sufficient"] for s in axes.values()),
    }
    return {"hours": hours, "axes": axes, "overall": overall}


# --- seat against floor ---------------------------------------------------------------------

def seat_percent(seat: RecordEvaluation, floor: RecordEvaluation) -> float:
    """SEAT (ISO 10326-1) = 100 x seat a_w / floor a_w, both weighted alike (W_d for the
    horizontal seat, whose seat is the seat frame, so SEAT = 100 TFE; W_k for the vertical
    seat, SEAT = 100 x its criterion SEAT/100)."""
    if not floor.a_w > 0:
        raise SeatrigError("the floor's weighted acceleration is zero: SEAT is undefined")
    return 100.0 * seat.a_w / floor.a_w


def seat_percent_vdv(seat: RecordEvaluation, floor: RecordEvaluation) -> float:
    """VDV-based SEAT = 100 x seat VDV / floor VDV."""
    if not floor.vdv > 0:
        raise SeatrigError("the floor's vibration dose value is zero: the VDV SEAT is undefined")
    return 100.0 * seat.vdv / floor.vdv


def _axis_spec(axis: str | None) -> dict:
    """AXES[axis]; None is the fore-aft x of the one-axis assessment."""
    if axis is not None and axis not in AXES:
        raise SeatrigError(f"unknown axis {axis!r}: the seat surface's axes are {', '.join(AXES)}")
    return AXES["x" if axis is None else axis]


def assessment(floor: RecordEvaluation | None, seat: RecordEvaluation, hours: float = REFERENCE_HOURS,
               axis: str | None = None) -> dict:
    """The whole assessment: `floor` (None when only the seat is judged) and `seat` record
    summaries, top-level SEAT values (None without a floor), and the exposure time.

    `axis` None: fore-aft, the records weighted by W_d, k = 1.4 for health (what `assess`
    and the horizontal seat's runs write, with no "axis" key). `axis` "x", "y" or "z": that
    axis of `AXES`, the records weighted by its curve (`evaluate(..., curve=AXES[axis]
    ["weighting"])`: W_k for z), its k for health and comfort (z: 1 and 1), and "axis" recorded.
    """
    spec = _axis_spec(axis)
    k, k_comfort = spec["k_health"], spec["k_comfort"]
    out = {"hours": _check_hours(hours), "k_health": k, "k_comfort": k_comfort, "weighting": spec["weighting"],
           "floor": record_summary(floor, hours, k, k_comfort) if floor is not None else None,
           "seat": record_summary(seat, hours, k, k_comfort),
           "seat_percent": seat_percent(seat, floor) if floor is not None else None,
           "seat_percent_vdv": seat_percent_vdv(seat, floor) if floor is not None else None}
    return out if axis is None else {"axis": axis, **out}


def exposure_of(result, hours: float = REFERENCE_HOURS) -> dict:
    """The assessment of a run, the floor's acceleration against the seat's `seat_a` (what
    `simulate --json` writes under "exposure"), on the run's own axis `EXPOSURE_AXIS`: a
    `SimulationResult` (the horizontal seat) has none, so fore-aft (W_d, k = 1.4; the seat
    frame's acceleration a1); a `VerticalResult` has "z" (W_k, k = 1; the platform against
    the cushion/occupant interface), so its SEAT here is its criterion SEAT/100 times 100,
    and "base" is "platform" (its `BASE_NAME`: what the tables call its "floor")."""
    axis = getattr(result, "EXPOSURE_AXIS", None)
    curve, rate = _axis_spec(axis)["weighting"], result.sample_rate
    out = assessment(evaluate(result.floor_a, rate, curve=curve), evaluate(result.seat_a, rate, curve=curve),
                     hours, axis)
    base = getattr(result, "BASE_NAME", None)  # what the tables call the moving base, where not the floor
    return out if base is None else {**out, "base": base}


def scaled_to_floor_level(excitation, floor_a_w: float):
    """The excitation scaled (x, v, a alike) so that its W_d-weighted floor RMS (k = 1) is
    `floor_a_w` m/s^2, e.g. `TR25398_FORE_AFT_M_S2["dozing"]`. The seat must be simulated
    again on it: friction and end stops make the seat's response non-linear in the level."""
    if not (isinstance(floor_a_w, (int, float)) and finite(floor_a_w) and floor_a_w > 0):
        raise SeatrigError(f"floor level {shown(floor_a_w)} m/s^2 is not allowed: must be finite and > 0")
    now = iso2631.weighted_rms(excitation.a, excitation.sample_rate, "Wd")
    if not now > 0:
        raise SeatrigError("the excitation's weighted acceleration is zero: it cannot be scaled to a level")
    return scaled_by(excitation, floor_a_w / now, floor_a_w)


def scaled_by(excitation, scale: float, floor_a_w: float | None = None):
    """The excitation with x, v and a multiplied by `scale` (what `scaled_to_floor_level` gives
    for the level `floor_a_w` m/s^2, once its scale is known)."""
    from .excitation import Excitation
    source = {"kind": "scaled", "floor_a_w": floor_a_w, "scale": scale, "of": dict(excitation.source)}
    return Excitation(excitation.x * scale, excitation.v * scale, excitation.a * scale, excitation.sample_rate,
                      source)
