"""Stress-check a shipped preset under the 1 N transverse suturing load.

Run: python examples/check_preset.py [PRESET] [CORRECTION]   (default "optimised", the
FEA-corrected model's optimum, and the FEA-corrected model "fea"; "none" is the paper's model; see `notchtube check --help` for
the same from the command line).
"""

from __future__ import annotations

import math
import sys

from notchtube.solvers import Design, check


def main(preset: str, correction: str | None = None) -> dict[str, float]:
    design = Design.preset(preset)
    if correction is not None:
        design = design.with_values({"model.correction": correction})
    result = check(design)
    g = result.governing
    verdict = "PASS" if result.passes else "FAIL"
    print(
        f"{design.name}: {verdict}, max utilisation {result.utilisation:.3f} "
        f"(allowable {result.allowable_stress:.0f} MPa)"
    )
    print(f"  governing: notch {g.notch}, corner {g.corner}, beam {g.beam}")
    print(
        f"  Θ_max {math.degrees(result.bending_angle_max):.1f}°, "
        f"tip deflection {result.tip_deflection:.3f} mm under the transverse load"
    )
    for message in result.messages:
        print(f"  - {message}")
    return {"utilisation": float(result.utilisation), "passes": float(result.passes)}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "optimised", *sys.argv[2:3])
