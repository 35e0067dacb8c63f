"""Structural optimisation of the notched segment over stock tubes (docs/model.md §10).

Pure numpy/scipy on solvers/stress's evaluation and check; never imports geometry/ or app/.

- `_stock.py`: the stock-tube catalogue;
- `_problem.py`: one tube's continuous problem and one method's run at a notch count;
- `_search.py`: the search over notch counts;
- `_results.py`: rounding, re-check, `optimise_tube`, `optimise` and their results.
"""

from notchtube.solvers.optimise._problem import (
    CONSTRAINT_KEYS,
    CONSTRAINTS,
    FEASIBLE_TOL,
    METHODS,
    SWEEP_POSES,
    Progress,
    SolverRun,
)
from notchtube.solvers.optimise._results import (
    MAX_ROUNDING_STEPS,
    OptimisationResult,
    TubeOptimum,
    optimise,
    optimise_tube,
)
from notchtube.solvers.optimise._stock import MAX_STOCK_TUBES, STOCK_FILE, StockTube, load_stock

__all__ = [
    "CONSTRAINTS",
    "CONSTRAINT_KEYS",
    "FEASIBLE_TOL",
    "MAX_ROUNDING_STEPS",
    "MAX_STOCK_TUBES",
    "METHODS",
    "STOCK_FILE",
    "SWEEP_POSES",
    "OptimisationResult",
    "Progress",
    "SolverRun",
    "StockTube",
    "TubeOptimum",
    "load_stock",
    "optimise",
    "optimise_tube",
]
