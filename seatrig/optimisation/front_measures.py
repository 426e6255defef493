"""Measures of a front that a user can read beside its hypervolume (HV).

Both criteria are minimised: the travel s (m) and the study's criterion v (TFE or the VDV
ratio). A front is a set of (s, v) pairs; its *staircase* `best_at(front, s)` is its lowest
v among the pairs of travel at most s (a non-increasing step function of s).

- `staircase_gap(front, reference_front)`: how far the front's staircase lies above a
  reference front's (the best-known one), as the worst relative gap
  100 (best_at(front, s) - best_at(reference, s)) / best_at(reference, s) % over the travel
  range [the reference's smallest travel, its largest travel]. Both staircases are constant
  between the travels of their pairs, so the worst is found exactly at those travels (of
  either front) inside the range. Where the front has no pair of travel at most s (its
  stiffest design travels more than the reference's stiffest), the gap there is infinite:
  `StaircaseGap.percent` is then None and `uncovered_to` names the travel from which the front
  is defined. A negative gap means the front is better than the reference everywhere.
- `best_subset_hypervolume(front, reference_point, k)`: the largest HV any k pairs of the
  front reach (the HV a k-point summary of it keeps), exact, by dynamic programming over the
  pairs sorted by travel in O(k n^2) (2-D HV of a chosen subset is a sum of terms that
  depend on a pair and its chosen neighbour of smaller travel only).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Iterable

import numpy as np

#: The subset sizes whose best HV pareto.json reports, and the HV fraction the front is aimed at
#: (the whole front within 0.5 % of the best-known HV; docs/optimisation.md, "The surrogate
#: method, by measurement").
SUBSET_SIZES = (10, 20, 50)
HV_TARGET = 0.995


def _pairs(front: Iterable) -> list[tuple[float, float]]:
    return [(float(s), float(v)) for s, v in front if math.isfinite(s) and math.isfinite(v)]


def non_dominated_pairs(front: Iterable) -> list[tuple[float, float]]:
    """The non-dominated pairs of `front` (finite ones; of equal pairs one), by increasing travel."""
    out: list[tuple[float, float]] = []
    for s, v in sorted(set(_pairs(front))):
        if not out or v < out[-1][1]:
            out.append((s, v))
    return out


def best_at(front: list[tuple[float, float]], travel: float) -> float:
    """The lowest criterion of `front` (non-dominated, by travel) at travel <= `travel`;
    inf when no pair travels that little."""
    best = math.inf
    for s, v in front:
        if s > travel:
            break
        best = v
    return best


@dataclasses.dataclass(frozen=True)
class StaircaseGap:
    """The worst relative gap (%) of a front's staircase over a reference front's, the travel
    (m) where it is, the travel range [lo, hi] (m) it was taken over (the reference's
    smallest and largest travel), and, when the front does not reach down to lo,
    `uncovered_to`: its smallest travel (the gap is infinite below it; `percent` is None)."""

    percent: float | None
    at_travel: float
    lo: float
    hi: float
    uncovered_to: float | None = None

    def to_dict(self) -> dict:
        return {"percent": self.percent, "at_travel": self.at_travel, "travel_range": [self.lo, self.hi],
                "uncovered_to": self.uncovered_to, "units": {"percent": "%", "at_travel": "m", "travel_range": "m"}}


def staircase_gap(front: Iterable, reference_front: Iterable,
                  travel_range: tuple[float, float] | None = None) -> StaircaseGap:
    """The worst relative gap of `front`'s staircase over `reference_front`'s (module
    docstring); `travel_range` (lo, hi m): over that part of the reference's range only (e.g. a
    study's range of travel limits); ValueError for an empty reference front or range."""
    ref = non_dominated_pairs(reference_front)
    if not ref:
        raise ValueError("the reference front has no finite pair")
    mine = non_dominated_pairs(front)
    lo, hi = ref[0][0], ref[-1][0]
    if travel_range is not None:
        lo, hi = max(lo, float(travel_range[0])), min(hi, float(travel_range[1]))
        if lo > hi:
            raise ValueError(f"travel range {travel_range!r} m is outside the reference front's")
    if not mine or mine[0][0] > lo:
        return StaircaseGap(None, lo, lo, hi, uncovered_to=mine[0][0] if mine else None)
    worst, where = -math.inf, lo
    for s in sorted({lo} | {s for s, _ in ref + mine if lo <= s <= hi}):
        r = best_at(ref, s)
        gap = 100.0 * (best_at(mine, s) - r) / r
        if gap > worst:
            worst, where = gap, s
    return StaircaseGap(worst, where, lo, hi)


def best_subset_hypervolume(front: Iterable, reference_point: tuple[float, float], k: int
                            ) -> tuple[float, list[tuple[float, float]]]:
    """The largest HV of at most `k` pairs of `front` inside the box below `reference_point`,
    and those pairs (by travel); exact (module docstring). All of the front when it has at
    most k pairs in the box."""
    if k < 1:
        raise ValueError(f"subset size {k!r} must be >= 1")
    rs, rv = (float(v) for v in reference_point)
    pts = [(s, v) for s, v in non_dominated_pairs(front) if s < rs and v < rv]
    n = len(pts)
    if n == 0:
        return 0.0, []
    s = np.array([p[0] for p in pts])
    v = np.array([p[1] for p in pts])
    width = rs - s  # a chosen pair i after the chosen p (travel s_p < s_i) adds (rs - s_i)(v_p - v_i)
    gain = width[None, :] * (v[:, None] - v[None, :])  # gain[p, i]
    later = np.triu(np.ones((n, n), dtype=bool), 1)  # p < i
    gain = np.where(later, gain, -np.inf)
    best = width * (rv - v)  # one pair: the first chosen
    choice = [np.full(n, -1)]
    values = [best]
    for _ in range(1, min(k, n)):
        total = values[-1][:, None] + gain
        p = np.argmax(total, axis=0)
        values.append(total[p, np.arange(n)])
        choice.append(p)
    # adding a pair never lowers the HV: the best uses min(k, n) pairs
    last = values[-1]
    i = int(np.argmax(last))
    hv = float(last[i])
    chosen = []
    for m in range(len(values) - 1, -1, -1):
        chosen.append(i)
        i = int(choice[m][i])
    return hv, [pts[j] for j in sorted(chosen)]


def front_measures(front: Iterable, reference_point: tuple[float, float] | None,
                   reference_front: Iterable | None = None, sizes=SUBSET_SIZES,
                   travel_range: tuple[float, float] | None = None) -> dict:
    """What pareto.json's `front_measures` holds: for each k of `sizes`, the best k-point
    subset's HV and its fraction of the front's own HV (and, with `reference_front`, of the
    reference front's HV); with `reference_front`: the front's HV as a fraction of the
    reference's and the staircase gap, over the reference's travel range and (`travel_range`,
    the study's range of travel limits) over that part of it (None where they do not meet).
    The HV target `HV_TARGET` beside them."""
    from .front import hypervolume
    pairs = _pairs(front)
    out: dict = {"hv_target_fraction": HV_TARGET, "best_subsets": [], "reference_front": None}
    if reference_point is None:
        return out
    own = hypervolume(pairs, reference_point)
    ref_pairs = _pairs(reference_front) if reference_front is not None else None
    ref_hv = hypervolume(ref_pairs, reference_point) if ref_pairs else None
    for k in sizes:
        hv, _ = best_subset_hypervolume(pairs, reference_point, k)
        entry = {"k": k, "hypervolume": hv, "fraction_of_front": hv / own if own > 0 else None}
        if ref_hv:
            entry["fraction_of_reference"] = hv / ref_hv
        out["best_subsets"].append(entry)
    if ref_pairs:
        out["reference_front"] = {"pairs": len(non_dominated_pairs(ref_pairs)), "hypervolume": ref_hv,
                                  "hv_fraction": own / ref_hv if ref_hv else None,
                                  "staircase_gap": staircase_gap(pairs, ref_pairs).to_dict(),
                                  "staircase_gap_over_limits": None}
        if travel_range is not None:
            try:
                out["reference_front"]["staircase_gap_over_limits"] = \
                    staircase_gap(pairs, ref_pairs, travel_range).to_dict()
            except ValueError:  # the study's range lies outside the reference front's
                pass
    return out


def read_reference_front(path, key: str = "tfe") -> list[tuple[float, float]]:
    """The (travel, criterion `key`) pairs of a best-known front from a study's front.csv or
    pareto.json (its `front`); SeatrigError naming the file when it has none."""
    import csv
    import json
    from pathlib import Path
    from ..errors import SeatrigError
    path = Path(path)
    try:
        if path.suffix == ".json":
            rows = json.loads(path.read_text("utf-8")).get("front") or []
        else:
            with open(path, newline="", encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
        pairs = [(float(r["travel"]), float(r[key])) for r in rows if r.get("travel") not in (None, "")
                 and r.get(key) not in (None, "")]
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        raise SeatrigError(f"reference front {path}: not a study's front.csv or pareto.json "
                           f"({type(exc).__name__}: {exc})") from None
    pairs = _pairs(pairs)
    if not pairs:
        raise SeatrigError(f"reference front {path} holds no (travel, {key}) pair")
    return pairs
