"""CMA-ES design search under a travel limit, and the Pareto study (MODEL.md §11).

The package, one concern per module:

- `settings`: `SearchSettings` (bounds, budget, seed, penalty, popsize, sigma0, timestep),
  checked once, and the defaults;
- `objective`: the penalised objective, the choice of the answer, the unit-box scaling;
- `cmaes`: one optimisation (`optimize`), pycma's ask/tell loop under one travel limit;
- `tolerance`: that limit under manufacturing tolerances (`ToleranceConstraint`: a seeded
  Monte Carlo per candidate, common random numbers, the screen by the nominal travel);
- `pareto`: the Pareto study (`pareto_study`), corners, the non-dominated filter;
- `batch`: evaluating a generation on an engine, journaling each result as it completes;
- `journal`: the evaluation journal (journal.jsonl), which makes an interruption lose nothing;
- `checkpoint`: checkpoints, their replay into a fresh pycma and the run's random state;
- `interrupts`: Ctrl-C handling (`OptimisationInterrupted`);
- `results`: `OptimisationResult` and `ParetoResult`; `outputs`: the CSV and JSON files.

Interruptions: Ctrl-C (SIGINT) stops after the evaluations in flight have finished and been
journaled (`OptimisationInterrupted`); a kill (SIGKILL, power loss) loses at most the
evaluations in flight and a torn last journal line. Either way `resume=True` finishes with
exactly the answer of an uninterrupted run.
"""

from ..evaluation import CASE_OBJECTIVES, CasesObjective, ExcitationRef, evaluate_design  # noqa: F401 (API)
from .cmaes import TOLFUN, TOLX, optimize
from .interrupts import OptimisationInterrupted
from .journal import Journal, journal_key, resumable
from .objective import FAILED_OBJECTIVE, best_feasible, from_unit, in_bounds, least_violating, penalised, to_unit
from .outputs import EVALUATION_COLUMNS, PARETO_COLUMNS, write_evaluations, write_pareto_csv
from .pareto import RANGE_LOW_MARGIN, corner_designs, non_dominated, pareto_study
from .results import OptimisationResult, ParetoResult
from .tolerance import DEFAULT_SAMPLES, ToleranceConstraint
from .settings import (CRITERIA, DEFAULT_BUDGET, DEFAULT_POINTS, PENALTY_WEIGHT, SIGMA0, WARM_SIGMA0,
                       SearchSettings, check_timestep)

__all__ = ["optimize", "pareto_study", "SearchSettings", "OptimisationInterrupted", "OptimisationResult",
           "ParetoResult", "to_unit", "from_unit", "in_bounds", "penalised", "best_feasible", "least_violating",
           "resumable", "Journal", "journal_key", "non_dominated", "corner_designs", "write_evaluations",
           "write_pareto_csv", "DEFAULT_BUDGET", "DEFAULT_POINTS", "SIGMA0", "WARM_SIGMA0", "PENALTY_WEIGHT",
           "FAILED_OBJECTIVE", "TOLFUN", "TOLX", "RANGE_LOW_MARGIN", "EVALUATION_COLUMNS", "PARETO_COLUMNS",
           "evaluate_design", "CasesObjective", "CASE_OBJECTIVES", "ExcitationRef", "check_timestep", "CRITERIA",
           "ToleranceConstraint", "DEFAULT_SAMPLES"]
