"""Identification: from measurements to a parameters file.

- `records`: laboratory records of the suspension (t, u, F) and their checks;
- `suspension`: the force laws fitted to those records (`fit_suspension`, a least-squares fit
  of the spring, buffer, damper and friction laws);
- `body`: the seated body (or any parameters) fitted to a seated test's floor and seat
  records (`body.fit_body`: CMA-ES, an ask/tell search run by the optimisation's one loop, on
  the transmissibility mismatch), with its predictive check on another record.
"""

from .records import Record, make_record, read_record, write_record
from .suspension import IdentificationError, SuspensionFit, fit_suspension

__all__ = ["Record", "make_record", "read_record", "write_record", "IdentificationError", "SuspensionFit",
           "fit_suspension"]
