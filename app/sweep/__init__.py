"""Design sweeps: a task (solve, check, fea, fea-cell) over a grid or a Latin-hypercube
sample of design keys, on dask.distributed, written to Parquet or CSV, resumable.

Generic orchestration of the app layer (it depends on dask): spec parsing and validation
(`spec`), sampling (`sampling`), the task registry (`tasks`), result files (`store`) and
the cluster run (`engine`). The solvers never import it.
"""

from notchtube.app.sweep.engine import (
    Point,
    SweepAborted,
    SweepProgress,
    SweepSummary,
    build_points,
    open_client,
    point_key,
    run_sweep,
)
from notchtube.app.sweep.progress import ProgressBar
from notchtube.app.sweep.sampling import grid_points, lhs_points, spec_points
from notchtube.app.sweep.spec import Axis, SpecError, SweepSpec, load_spec, parse_spec
from notchtube.app.sweep.store import read_rows, write_rows
from notchtube.app.sweep.tasks import TASKS, Setting, Task, get_task, register

__all__ = [
    "TASKS",
    "Axis",
    "Point",
    "ProgressBar",
    "Setting",
    "SpecError",
    "SweepAborted",
    "SweepProgress",
    "SweepSpec",
    "SweepSummary",
    "Task",
    "build_points",
    "get_task",
    "grid_points",
    "lhs_points",
    "load_spec",
    "open_client",
    "parse_spec",
    "point_key",
    "read_rows",
    "register",
    "run_sweep",
    "spec_points",
    "write_rows",
]
