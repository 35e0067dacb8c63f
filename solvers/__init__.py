"""notchtube mechanics: design files, notch sections, Nitinol law, bending, stress, gripper.

Pure numpy/scipy; never imports geometry/, app/, viser or manifold3d.
"""

from solvers.bending import State, solve
from solvers.design import Design, DesignError
from solvers.stress import CheckResult, check

__all__ = ["CheckResult", "Design", "DesignError", "State", "check", "solve"]
