"""notchtube mechanics: design files, notch sections, Nitinol law, bending, stress, gripper.

Pure numpy/scipy; never imports geometry/, app/, viser or manifold3d.
"""

from notchtube.solvers.bending import State, solve
from notchtube.solvers.design import Design, DesignError
from notchtube.solvers.stress import CheckResult, check

__all__ = ["CheckResult", "Design", "DesignError", "State", "check", "solve"]
