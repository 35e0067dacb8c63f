"""notchtube mechanics: design files, notch sections, Nitinol law, bending, stress, gripper.

Pure numpy/scipy; never imports geometry/, app/, viser or manifold3d.
"""

from solvers.design import Design, DesignError

__all__ = ["Design", "DesignError"]
