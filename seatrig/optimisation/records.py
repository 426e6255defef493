"""One evaluated design of a search, typed: `Evaluation`.

An evaluation is made in three steps, each a new value (`Evaluation.updated`, built on
`dataclasses.replace`), never a dict gaining keys on its way:

- what the simulation gave (`evaluation.evaluate_design`, or `CasesObjective`): the design
  (SI units), TFE, the VDV ratio, travel (m), diverged, error, wall time (s), and with a full
  record the exposure, max |u| (m) and end-stop contact; `cases` for load cases;
- the search's judgement: the tolerance block (`optimisation.tolerance`), the penalised
  objective, the violation and whether it meets its limit (`objective.penalised`);
- where it came from: the ε-constraint search's generation, candidate, point and unit-box
  sample x; COMO-CMA-ES's method and iteration; the gap filling's kind.

Dicts only at the files' edge: `Evaluation.from_record` reads what a worker returns and the
journal holds, `to_record` gives what evaluations.csv and pareto_study.json are written
from (the keys the record was given, in the order they were given, as the dicts of before).
"""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """One evaluated design; see the module docstring. A field the record was never given is
    None (`record_keys` says which were given, for `to_record`)."""

    # what the simulation gave
    design: dict
    tfe: float | None = None
    vdv_ratio: float | None = None
    travel: float | None = None
    diverged: bool = False
    error: str | None = None
    wall_time_s: float | None = None
    cases: list | None = None
    exposure: dict | None = None
    max_deflection: float | None = None
    buffer_contact: bool | None = None
    # the search's judgement
    tolerance: dict | None = None
    objective: float | None = None
    violation: float | None = None
    feasible: bool | None = None
    # where it came from
    generation: int | None = None
    candidate: int | None = None
    point: int | str | None = None
    x: list | None = None
    method: str | None = None
    iteration: int | None = None
    kind: str | None = None
    #: the record's keys in the order they were set (what `to_record` writes)
    record_keys: tuple = dataclasses.field(default=(), compare=False, repr=False)

    @classmethod
    def from_record(cls, record: dict) -> "Evaluation":
        """From the dict an evaluation returns (and the journal stores); ValueError naming a
        key no evaluation has."""
        unknown = [k for k in record if k not in _RECORD_FIELDS]
        if unknown:
            raise ValueError(f"an evaluation record has no key {unknown[0]!r} "
                             f"(the keys are {', '.join(sorted(_RECORD_FIELDS))})")
        return cls(**record, record_keys=tuple(record))

    def to_record(self) -> dict:
        """The record as a dict: the keys it was given, in their order."""
        return {k: getattr(self, k) for k in self.record_keys}

    def updated(self, **values) -> "Evaluation":
        """A new evaluation with `values` set (a key it had not been given comes last in its
        record, as dict.update would put it)."""
        keys = self.record_keys + tuple(k for k in values if k not in self.record_keys)
        return dataclasses.replace(self, **values, record_keys=keys)

    def value(self, key: str):
        """The criterion `key` ("tfe" or "vdv_ratio"; `SearchSettings.criterion_key`)."""
        if key not in _CRITERION_KEYS:
            raise ValueError(f"criterion key {key!r} is not one of {', '.join(_CRITERION_KEYS)}")
        return getattr(self, key)

    @property
    def evaluated(self) -> bool:
        """Whether the simulation gave numbers (TFE is None for a failed or diverged one)."""
        return self.tfe is not None


_RECORD_FIELDS = frozenset(f.name for f in dataclasses.fields(Evaluation)) - {"record_keys"}
_CRITERION_KEYS = ("tfe", "vdv_ratio")


def evaluations_of(records: list[dict]) -> list[Evaluation]:
    """`Evaluation.from_record` of each record (a batch's results)."""
    return [Evaluation.from_record(r) for r in records]
