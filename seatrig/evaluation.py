"""One design evaluation, as a worker process or cluster node runs it.

`evaluate_design` simulates one design and never raises for a bad one (a diverged or
failed simulation is a result); `CasesObjective` does the same over several load cases.
The excitation reaches a worker process through one small, picklable handle that the
worker resolves (`resolve_excitation`): an `ExcitationRef` with a generator recipe, the
arrays themselves, or only the fingerprint (the engine installed the arrays in every worker
once, `install`). `seatrig.executors.share` picks which. The optimiser, the robustness analysis and the benchmark all evaluate through
these, on any `concurrent.futures` executor (`seatrig.executors`).
"""

from __future__ import annotations

import collections
import hashlib
import json
import math
import threading
import time
import weakref

from . import criteria, iso2631
from .errors import SeatrigError, SimulationDiverged
from .excitation import GENERATORS, Excitation
from .parameters import Parameters
from .simulation import DEFAULT_TIMESTEP_S, simulate, simulate_criteria

# --- the excitation as workers receive it ---------------------------------------------------

#: How many excitations a process keeps that it can build again (from a recipe or arrays).
EXCITATION_CACHE_SIZE = 8
#: Guards the per-process caches of this module against evaluations in several threads.
_CACHE_LOCK = threading.RLock()


class _ExcitationCache:
    """The one per-process cache of excitations by fingerprint (thread-safe).

    Entries an engine installed in a worker (`install`: only their fingerprint travels with
    a task, so they cannot be rebuilt) are kept for the process's life: as many as the
    engine shared. Entries that can be rebuilt (from a recipe or carried arrays) are kept
    least recently used first, at most `EXCITATION_CACHE_SIZE`. A fingerprint whose
    excitation arrived altered holds the reason instead (`fault`).
    """

    def __init__(self, size: int):
        self.size = size
        self._installed: dict[str, Excitation | str] = {}
        self._rebuilt: collections.OrderedDict[str, Excitation] = collections.OrderedDict()

    def get(self, fingerprint: str) -> Excitation | None:
        with _CACHE_LOCK:
            found = self._installed.get(fingerprint)
            if isinstance(found, Excitation):
                return found
            found = self._rebuilt.get(fingerprint)
            if found is not None:
                self._rebuilt.move_to_end(fingerprint)
            return found

    def fault(self, fingerprint: str) -> str | None:
        with _CACHE_LOCK:
            found = self._installed.get(fingerprint)
            return found if isinstance(found, str) else None

    def keep(self, fingerprint: str, excitation: Excitation, installed: bool = False) -> Excitation:
        """Keep `excitation` (whose fingerprint the caller checked); the one held is returned."""
        with _CACHE_LOCK:
            if installed:
                self._installed[fingerprint] = excitation
                self._rebuilt.pop(fingerprint, None)
                return excitation
            held = self.get(fingerprint)
            if held is not None:
                return held
            self._rebuilt[fingerprint] = excitation
            while len(self._rebuilt) > self.size:
                self._rebuilt.popitem(last=False)
            return excitation

    def refuse(self, fingerprint: str, reason: str) -> None:
        with _CACHE_LOCK:
            if not isinstance(self._installed.get(fingerprint), Excitation):
                self._installed[fingerprint] = reason

    def forget(self, fingerprint: str) -> None:
        with _CACHE_LOCK:
            self._installed.pop(fingerprint, None)
            self._rebuilt.pop(fingerprint, None)

    def __len__(self) -> int:
        with _CACHE_LOCK:
            return sum(isinstance(e, Excitation) for e in self._installed.values()) + len(self._rebuilt)


_EXCITATIONS = _ExcitationCache(EXCITATION_CACHE_SIZE)


class ExcitationRef:
    """The one small, picklable handle by which an `Excitation` reaches an evaluation in
    another process (a local worker or a Dask worker), which turns it back into one.

    It carries the fingerprint and one of: the generator recipe (a generated excitation:
    generated again in the worker), the arrays (anything else, e.g. a CSV record), or nothing
    (`installed=True`: the engine sent the excitation to each worker once, `install`, and a
    task carries only the fingerprint, some 100 bytes). The worker checks the fingerprint
    and keeps the excitation in its one bounded cache (`_ExcitationCache`), so it builds it
    once per run. `seatrig.executors.share` picks which.
    """

    __slots__ = ("fingerprint", "recipe", "arrays")

    def __init__(self, excitation: Excitation, installed: bool = False):
        self.fingerprint = excitation.fingerprint
        self.recipe = None if installed else _recipe_of(excitation)
        self.arrays = None if installed or self.recipe is not None else (
            excitation.x, excitation.v, excitation.a, excitation.sample_rate, dict(excitation.source))
        # this process holds it already: an evaluation run here resolves it for free
        _EXCITATIONS.keep(self.fingerprint, excitation, installed=installed)

    @property
    def installed(self) -> bool:
        """Only the fingerprint travels: the engine installed the excitation in its workers."""
        return self.recipe is None and self.arrays is None

    def __getstate__(self):
        return self.fingerprint, self.recipe, self.arrays

    def __setstate__(self, state):
        self.fingerprint, self.recipe, self.arrays = state

    def resolve(self) -> Excitation:
        found = _EXCITATIONS.get(self.fingerprint)
        if found is not None:
            return found
        if self.installed:
            raise RuntimeError(_EXCITATIONS.fault(self.fingerprint) or
                               f"excitation {self.fingerprint} was not shared with this worker process "
                               "(share it through seatrig.executors.share before submitting)")
        if self.recipe is not None:
            excitation = _from_recipe(self.recipe)
        else:
            x, v, a, rate, source = self.arrays
            excitation = Excitation(x, v, a, rate, source)
        if excitation.fingerprint != self.fingerprint:
            raise RuntimeError(f"the worker rebuilt excitation {excitation.fingerprint}, not {self.fingerprint}: "
                               "its numpy or seatrig differs from the client's")
        return _EXCITATIONS.keep(self.fingerprint, excitation)

    def __repr__(self) -> str:
        how = "recipe" if self.recipe is not None else ("arrays" if self.arrays is not None else "installed")
        return f"<ExcitationRef {self.fingerprint} ({how})>"


def _recipe_of(excitation: Excitation) -> dict | None:
    """The generator recipe that rebuilds `excitation` exactly, or None."""
    source = excitation.source
    if source.get("kind") not in GENERATORS:
        return None
    args = {k: v for k, v in source.items() if k not in ("kind", "notes", "segment_s")}
    recipe = {"kind": source["kind"], "args": args, "sample_rate": excitation.sample_rate,
              "segment_s": source.get("segment_s")}
    try:
        if _from_recipe(recipe).fingerprint == excitation.fingerprint:
            return recipe
    except (SeatrigError, TypeError):
        pass
    return None


def _from_recipe(recipe: dict) -> Excitation:
    excitation = GENERATORS[recipe["kind"]](**recipe["args"], sample_rate=recipe["sample_rate"])
    if recipe.get("segment_s"):
        excitation = excitation.segment(*recipe["segment_s"])
    return excitation


def install(excitations) -> None:
    """Worker side: keep the excitations an engine sends to this process once (run by a local
    pool's initializer, or on a Dask worker before a task that names them), each checked to
    have arrived intact, for the process's life: tasks then carry `ExcitationRef`s with only
    the fingerprint. `excitations` maps fingerprint -> Excitation.

    A fingerprint that does not match is not installed; the evaluations that need it fail
    with the reason (an initializer that raised would only break the pool, saying nothing).
    """
    for fingerprint, sent in excitations.items():
        if _EXCITATIONS.get(fingerprint) is sent:
            continue  # this very object was checked when it was installed
        excitation = Excitation(sent.x, sent.v, sent.a, sent.sample_rate, dict(sent.source))
        if excitation.fingerprint == fingerprint:
            _EXCITATIONS.keep(fingerprint, sent, installed=True)
        else:
            _EXCITATIONS.refuse(fingerprint, f"excitation {fingerprint} arrived in worker process as "
                                             f"{excitation.fingerprint}: its arrays changed on the way")


def resolve_excitation(excitation) -> Excitation:
    """The `Excitation` an evaluation was given, itself or through its `ExcitationRef`."""
    return excitation if isinstance(excitation, Excitation) else excitation.resolve()


# --- the floor's side of the criteria, once per excitation -------------------------------------

#: (excitation fingerprint, sample rate Hz) -> the floor's (W_d-weighted RMS m/s^2, VDV m/s^1.75)
_FLOOR_CRITERIA: dict[tuple[str, float], tuple[float, float]] = {}
#: Excitations seen -> their fingerprint (hashing 60 s of samples costs about 1 ms an evaluation)
_FINGERPRINTS: "weakref.WeakKeyDictionary[Excitation, str]" = weakref.WeakKeyDictionary()
FLOOR_CACHE_SIZE = 8


def _fingerprint(excitation: Excitation) -> str:
    with _CACHE_LOCK:
        found = _FINGERPRINTS.get(excitation)
    if found is None:  # an Excitation is frozen with read-only arrays: its fingerprint never changes
        found = excitation.fingerprint
        with _CACHE_LOCK:
            _FINGERPRINTS[excitation] = found
    return found


def floor_criteria(excitation: Excitation, sample_rate: float) -> tuple[float, float]:
    """The floor's W_d-weighted RMS acceleration (m/s^2) and VDV (m/s^1.75) of `excitation`
    at `sample_rate` Hz, as `SimulationResult.floor_weighted_rms` / `.floor_vdv` compute
    them, computed once per excitation and rate (a bounded, thread-safe per-process cache:
    every candidate of a search has the same floor)."""
    key = (_fingerprint(excitation), float(sample_rate))
    with _CACHE_LOCK:
        found = _FLOOR_CRITERIA.get(key)
    if found is not None:
        return found
    found = (iso2631.weighted_rms(excitation.a, sample_rate, "Wd"), iso2631.vdv(excitation.a, sample_rate, "Wd"))
    with _CACHE_LOCK:
        if key not in _FLOOR_CRITERIA and len(_FLOOR_CRITERIA) >= FLOOR_CACHE_SIZE:
            _FLOOR_CRITERIA.pop(next(iter(_FLOOR_CRITERIA)))
        return _FLOOR_CRITERIA.setdefault(key, found)


def _criteria_of(run) -> tuple[float, float, float]:
    """(TFE, VDV ratio, travel m) of a `simulation.CriteriaRun`: the very operations of
    `SimulationResult.tfe`, `.vdv_ratio` and `.travel` (criteria.tfe_from, .vdv_ratio_from),
    with the floor's side cached and the seat's W_d filtering done once."""
    floor_rms, floor_vdv = floor_criteria(run.excitation, run.sample_rate)
    seat_weighted = iso2631.weighted(run.a1, run.sample_rate, "Wd")
    return (criteria.tfe_from(iso2631.rms(seat_weighted), floor_rms),
            criteria.vdv_ratio_from(iso2631.dose(seat_weighted, run.sample_rate), floor_vdv), run.travel)


# --- one evaluation -------------------------------------------------------------------------

def evaluate_design(parameters: Parameters, excitation: Excitation | ExcitationRef, design: dict,
                    timestep: float = DEFAULT_TIMESTEP_S, full: bool = False) -> dict:
    """Simulate one design; never raises for a bad design.

    Returns {design, tfe, vdv_ratio, travel (m), diverged (bool), error (message or None),
    wall_time_s}; `vdv_ratio` is W_d-weighted VDV seat frame / floor (the `--criterion vdv`
    objective). The default records only what these need (`simulation.simulate_criteria`,
    the floor's side computed once per excitation: `floor_criteria`); `full=True` (for the
    designs a search writes out, not for every candidate) simulates with the full record and
    adds `exposure` (`seatrig.exposure.exposure_of`, as `simulate --json` writes it, 8 h),
    `max_deflection` (max |u|, m) and `buffer_contact` (end-stop reached). A diverged
    simulation or any exception gives tfe = vdv_ratio = travel = None and the reason.
    Top-level and picklable: this is what the executors run.
    """
    start = time.perf_counter()
    record = {"design": {k: float(v) for k, v in design.items()}, "tfe": None, "vdv_ratio": None, "travel": None,
              "diverged": False, "error": None}
    try:
        excitation = resolve_excitation(excitation)
        if full:
            result = simulate(parameters.with_design(**design), excitation, timestep)
            tfe, vdv_ratio, travel = float(result.tfe), float(result.vdv_ratio), float(result.travel)
        else:  # a candidate: record only what the criteria need (bit-identical numbers)
            tfe, vdv_ratio, travel = map(float, _criteria_of(simulate_criteria(parameters.with_design(**design),
                                                                               excitation, timestep)))
        if not (math.isfinite(tfe) and math.isfinite(vdv_ratio) and math.isfinite(travel)):
            raise ValueError(f"non-finite criteria (TFE {tfe}, VDV ratio {vdv_ratio}, travel {travel})")
        full_record = {}
        if full:
            from .exposure import exposure_of
            full_record = {"exposure": exposure_of(result), "max_deflection": float(abs(result.u).max()),
                           "buffer_contact": result.buffer_contact}
        record.update(tfe=tfe, vdv_ratio=vdv_ratio, travel=travel, **full_record)
    except SimulationDiverged as exc:
        record["diverged"], record["error"] = True, str(exc)
    except Exception as exc:  # noqa: BLE001 - a failed design is a result, not a crash
        record["error"] = f"{type(exc).__name__}: {exc}"
    record["wall_time_s"] = time.perf_counter() - start
    return record


#: The keys `evaluate_design(..., full=True)` adds to a record.
FULL_RECORD_KEYS = ("exposure", "max_deflection", "buffer_contact")

CASE_OBJECTIVES = ("worst", "mean")


class CasesObjective:
    """Evaluates a design in every load case (each a `seatrig.cases.LoadCase`): the design
    variables are applied to each case's own body and excitation.

    The record's `tfe` and `vdv_ratio` are each the worst case's (or, with `combine="mean"`,
    the weighted mean), its `travel` the largest of all cases, so the travel limit must hold
    in every case; `cases` lists each case's TFE, VDV ratio and travel (with `full=True` also
    each case's exposure, and the record's `exposure` is the case of the highest seat A(8)).
    Any failing case makes the design infeasible.
    Picklable, with the signature of `evaluate_design` (the `parameters` and `excitation`
    it is called with are not used: each case carries its own).
    """

    def __init__(self, cases, combine: str = "worst"):
        if combine not in CASE_OBJECTIVES:
            raise SeatrigError(f"case objective {combine!r} is not allowed: use one of {', '.join(CASE_OBJECTIVES)}")
        if not cases:
            raise SeatrigError("no load cases given")
        self.combine = combine
        self.names = [c.name for c in cases]
        self.weights = [float(c.weight) for c in cases]
        self.parameters = [c.parameters for c in cases]
        self.excitations = [ExcitationRef(c.excitation) for c in cases]
        digest = hashlib.sha256(json.dumps([combine, self.names, self.weights, [p.to_dict() for p in self.parameters],
                                            [e.fingerprint for e in self.excitations]], sort_keys=True).encode())
        self.fingerprint = digest.hexdigest()[:16]

    def __call__(self, parameters, excitation, design: dict, timestep: float = DEFAULT_TIMESTEP_S,
                 full: bool = False) -> dict:
        start = time.perf_counter()
        per_case = [evaluate_design(p, e, design, timestep, full) for p, e in zip(self.parameters, self.excitations)]
        record = {"design": {k: float(v) for k, v in design.items()}, "tfe": None, "vdv_ratio": None, "travel": None,
                  "diverged": any(r["diverged"] for r in per_case), "error": None,
                  "cases": [{"case": n, "tfe": r["tfe"], "vdv_ratio": r.get("vdv_ratio"), "travel": r["travel"],
                             **({"exposure": r.get("exposure")} if full else {})}
                            for n, r in zip(self.names, per_case)]}
        failed = [(n, r) for n, r in zip(self.names, per_case) if r["tfe"] is None]
        if failed:
            record["error"] = f"case {failed[0][0]!r}: {failed[0][1]['error']}"
        else:
            record["tfe"] = self._combined([r["tfe"] for r in per_case])
            record["vdv_ratio"] = self._combined([r["vdv_ratio"] for r in per_case])
            record["travel"] = max(r["travel"] for r in per_case)
            if full:  # the operator's exposure of the case that exposes the seat most
                record["exposure"] = max((r["exposure"] for r in per_case), key=lambda e: e["seat"]["a8"])
        record["wall_time_s"] = time.perf_counter() - start
        return record

    def _combined(self, values: list[float]) -> float:
        """The worst (largest) value of the cases, or their weighted mean."""
        return max(values) if self.combine == "worst" else \
            sum(w * v for w, v in zip(self.weights, values)) / sum(self.weights)
