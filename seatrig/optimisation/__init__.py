"""CMA-ES design search under a travel limit, and the Pareto study (docs/model.md §11).

The package, one concern per module:

- `settings`: `SearchSettings` (bounds, budget, seed, penalty, popsize, sigma0, timestep),
  checked once, and the defaults;
- `objective`: the penalised objective, the choice of the answer, the unit-box scaling;
- `records`: one evaluated design (`Evaluation`), typed; dicts only at the files' edge;
- `protocol`: the ask/tell protocol every search implements (`SearchMethod`, `Candidate`);
- `loop`: the one loop that runs a search (`run_search`): evaluation on the engine with the
  journal, the stopping rule, progress, Ctrl-C;
- `batch`: the one batch evaluation (`BatchEvaluator`), journaling each result as it completes;
- `journal`: the evaluation journal (journal.jsonl), a run's only storage;
- `cmaes`: the ε-constraint CMA-ES of one travel limit (`CmaesSearch`) and `optimize`;
- `tolerance`: that limit under manufacturing tolerances (`ToleranceConstraint`: a seeded
  Monte Carlo per candidate, common random numbers, the screen by the nominal travel);
- `pareto`: the Pareto study (`pareto_study`), corners, the non-dominated filter;
  `comocma_front` (COMO-CMA-ES), `surrogate` (the surrogate-assisted search), `polish` (the named points' polish), `gap_filling`, `front` (the archive and its hypervolume),
  `stopping` (the hypervolume rule);
- `interrupts`: Ctrl-C handling (`OptimisationInterrupted`);
- `results`: `OptimisationResult`, `ParetoResult`, its named points (`NamedPoint`) and what its
  searches did (`EpsilonSummary`, `ComoSummary`, `SurrogateSummary`, `PolishSummary`,
  `GapFillingSummary`); `outputs`: the CSV,
  JSON and TOML files.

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
from .results import (ComoSummary, EpsilonSummary, GapFillingSummary, OptimisationResult, ParetoResult,
                      PolishSummary, SurrogateSummary)
from .tolerance import DEFAULT_SAMPLES, ToleranceConstraint
from .settings import (CRITERIA, DEFAULT_BUDGET, DEFAULT_POINTS, PENALTY_WEIGHT, SIGMA0, WARM_SIGMA0,
                       SearchSettings, check_timestep)

from .loop import run_search
from .protocol import Candidate, SearchMethod

#: The package's public names; the others it imports are its modules' own, for those modules.
__all__ = ["optimize", "pareto_study", "SearchSettings", "OptimisationResult", "ParetoResult",
           "EpsilonSummary", "ComoSummary", "SurrogateSummary", "PolishSummary", "GapFillingSummary",
           "OptimisationInterrupted", "ToleranceConstraint", "CasesObjective", "resumable",
           "SearchMethod", "Candidate", "run_search", "DEFAULT_BUDGET", "DEFAULT_POINTS"]
