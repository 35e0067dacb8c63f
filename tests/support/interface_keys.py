"""JSON keys that interfaces.md promises for each command (one list, shared by the tests)."""

SOLVE_KEYS = (
    "converged",
    "iterations",
    "bending_angle_deg",
    "notch_angles_deg",
    "notch_closed",
    "tip_position_mm",
    "max_strain",
    "gripper_influence_deg",
)
CHECK_KEYS = (
    "passes",
    "utilisation",
    "max_von_mises_mpa",
    "governing",
    "bending_angle_max_deg",
    "closure_strain",
    "tip_deflection_mm",
    "messages",
)
