"""The verdict in one line: PASS/FAIL of the stress check with its governing criterion
("FAIL — stress 215 % of allowable at notch 1, corner B (Θ 83°)"), and every criterion's
value and limit with units (utilisation and strains in %, deflections in mm, forces in N).

Pure formatting of the check's JSON (`CheckResult.to_dict()`); computes nothing but the
value / limit ratios that rank the criteria.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from notchtube.app.present._rows import CriterionRow, criterion_rows

PERCENT_CRITERIA = {
    "stress utilisation": "of allowable",
    "closure strain": "",
}
"""Criteria shown in %: the utilisation (a fraction of the allowable stress) and strains."""
SHORT_NAMES = {"stress utilisation": "stress"}
"""The badge's shorter names of the check's criteria."""


@dataclass(frozen=True)
class Verdict:
    """The check's verdict and its governing criterion in one line."""

    passes: bool
    """The check's `passes` (every criterion met, design inside the model's validity)."""
    criterion: str | None
    """Name of the governing criterion (the largest value / limit; a failing one when the
    design fails on a criterion), None when only the model's validity fails it."""
    ratio: float | None
    """value / limit of that criterion (inf when it cannot be reached)."""
    text: str
    """One line, e.g. "FAIL — closure strain 116 % of recoverable at notch 3 (6.97 % vs
    6.00 %)"."""


def criterion_values(row: CriterionRow) -> tuple[str, str]:
    """(value, limit) of a criterion as text with units: stress utilisation and strains
    in %, the others in their unit ("unreachable" when the value cannot be reached)."""
    if row.name in PERCENT_CRITERIA:
        limit = f"{100 * row.limit:.3g} %"
        value = "unreachable" if row.value is None else f"{100 * row.value:.3g} %"
        return value, limit
    unit = f" {row.unit}" if row.unit else ""
    value = "unreachable" if row.value is None else f"{row.value:.4g}{unit}"
    return value, f"{row.limit:.4g}{unit}"


def _ratio(row: CriterionRow) -> float:
    if row.value is None:
        return math.inf
    return row.value / row.limit if row.limit > 0 else math.inf


def _describe(
    row: CriterionRow, check: dict[str, Any], closure_strains: Sequence[float] | None
) -> str:
    ratio = _ratio(row)
    value, limit = criterion_values(row)
    if row.name == "stress utilisation":
        g = check["governing"]
        return (
            f"stress {100 * ratio:.0f} % of allowable at notch {g['notch']}, corner "
            f"{g['corner']} (Θ {g['bending_angle_deg']:.0f}°)"
        )
    if row.name == "closure strain":
        where = ""
        if closure_strains is not None and len(closure_strains):
            where = f" at notch {int(np.argmax(closure_strains)) + 1}"
        return f"closure strain {100 * ratio:.0f} % of recoverable{where} ({value} vs {limit})"
    if row.value is None:
        return f"{row.name}: unreachable (limit {limit})"
    return f"{row.name} {100 * ratio:.0f} % of limit ({value} vs {limit})"


def verdict(check: dict[str, Any], closure_strains: Sequence[float] | None = None) -> Verdict:
    """The one-line verdict of a check (`CheckResult.to_dict()`); `closure_strains` (one
    per notch, base first) names the notch of the closure-strain criterion."""
    rows = criterion_rows(check)
    failing = [r for r in rows if not r.ok]
    ranked = sorted(failing or rows, key=_ratio, reverse=True)
    passes = bool(check["passes"])
    if not passes and not failing:
        return Verdict(
            False,
            None,
            None,
            "FAIL — outside the validated range of the FEA-corrected model (verify with FEA)",
        )
    if not ranked:
        return Verdict(passes, None, None, "PASS" if passes else "FAIL")
    top = ranked[0]
    head = "PASS — worst:" if passes else "FAIL —"
    text = f"{head} {_describe(top, check, closure_strains)}"
    if len(failing) > 1:
        text += f"; {len(failing)} of {len(rows)} criteria fail"
    return Verdict(passes, top.name, _ratio(top), text)
