"""Transverse-load stress check over the reachable poses, and tip deflection (docs/model.md §7).

Pure numpy on solvers/bending.py's segment model and solvers/chain.py's batched chain;
never imports geometry/, app/ or a UI.

- `_torsion.py`: torsion model per notch, stress coefficients at the check points;
- `_segment.py`: the cached tension-independent `Segment` (keyed on `mechanics_key`);
- `_poses.py`: exact branch poses; `_field.py`: levers, loads, stresses, deflection;
- `_sweep.py`: sweep of both branches, `evaluate`; `_check.py`: `check` and its result;
- `_messages.py`: the check's messages (benchmarks: benchmarks/stress.py).
"""

from notchtube.solvers.stress._check import (
    BranchCurve,
    CheckResult,
    Criterion,
    Governing,
    check,
)
from notchtube.solvers.stress._field import LoadResponse, PointStress, load_response, section_stress
from notchtube.solvers.stress._messages import LIMIT_TOLERANCE, knock_down_suffix
from notchtube.solvers.stress._poses import (
    BRANCHES,
    FIRST_PASS_POSES,
    POSES_PER_BRANCH,
    branch_angles,
)
from notchtube.solvers.stress._segment import FACE_SIGN, FACES, notch_twist, segment
from notchtube.solvers.stress._sweep import Evaluation, evaluate
from notchtube.solvers.stress._torsion import (
    CORNERS,
    TORSION_MODELS,
    StressCoefficients,
    TorsionModel,
    check_points,
    stress_coefficients,
    torsion_model,
)

__all__ = [
    "BRANCHES",
    "CORNERS",
    "FACES",
    "FACE_SIGN",
    "FIRST_PASS_POSES",
    "LIMIT_TOLERANCE",
    "POSES_PER_BRANCH",
    "TORSION_MODELS",
    "BranchCurve",
    "CheckResult",
    "Criterion",
    "Evaluation",
    "Governing",
    "LoadResponse",
    "PointStress",
    "StressCoefficients",
    "TorsionModel",
    "branch_angles",
    "check",
    "check_points",
    "evaluate",
    "knock_down_suffix",
    "load_response",
    "notch_twist",
    "section_stress",
    "segment",
    "stress_coefficients",
    "torsion_model",
]
