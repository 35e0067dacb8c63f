"""Results to text: one presentation of the typed results (State, CheckResult,
Compensation, Calibration, GripperReport, OptimisationResult, FeaResult, CellResult) for
both front ends.

- `_rows.py`: the rows both renderings show (per notch, needle, criterion, fitted value,
  FE notch), pure data;
- `_text.py`: plain text for the command line (`solve_text`, `check_text`, ...);
- `_badge.py`: the one-line PASS/FAIL verdict with its governing criterion, and each
  criterion's value and limit with units;
- `_markdown.py`: markdown for the dashboard (`summary_markdown`, `check_markdown`, ...),
  untrusted strings escaped with `notchtube.app.dashboard.text.safe`.

`fea_text` renders both FEA results (`FeaResult`, `CellResult`); solvers/fea/ formats no text.
"""

from notchtube.app.present._badge import Verdict, criterion_values, verdict
from notchtube.app.present._json import finite
from notchtube.app.present._markdown import (
    COMPARED_KEYS,
    applied_markdown,
    calibrate_markdown,
    check_markdown,
    comparison_markdown,
    compensate_markdown,
    fea_markdown,
    fea_report_markdown,
    gripper_markdown,
    notch_table_markdown,
    number_text,
    optimise_markdown,
    stale_markdown,
    summary_markdown,
)
from notchtube.app.present._rows import (
    CriterionRow,
    FittedRow,
    NeedleRow,
    NotchRow,
    criterion_rows,
    fea_notch_rows,
    fitted_label,
    fitted_rows,
    needle_rows,
    notch_rows,
)
from notchtube.app.present._text import (
    calibrate_text,
    check_text,
    compensate_text,
    fea_text,
    gripper_text,
    optimise_text,
    solve_text,
    validate_text,
)

__all__ = [
    "COMPARED_KEYS",
    "CriterionRow",
    "FittedRow",
    "NeedleRow",
    "NotchRow",
    "Verdict",
    "applied_markdown",
    "calibrate_markdown",
    "calibrate_text",
    "check_markdown",
    "check_text",
    "comparison_markdown",
    "compensate_markdown",
    "compensate_text",
    "criterion_rows",
    "criterion_values",
    "fea_markdown",
    "fea_notch_rows",
    "fea_report_markdown",
    "fea_text",
    "finite",
    "fitted_label",
    "fitted_rows",
    "gripper_markdown",
    "gripper_text",
    "needle_rows",
    "notch_rows",
    "notch_table_markdown",
    "number_text",
    "optimise_markdown",
    "optimise_text",
    "solve_text",
    "stale_markdown",
    "summary_markdown",
    "validate_text",
    "verdict",
]
