"""Export the D1 segment for manufacturing and review: STL and 3MF of the as-cut tube,
the laser cut pattern as DXF and SVG (each with its JSON sidecar), and the bent review GLB.

Run: python examples/export_files.py [OUT_DIR]   (default ./out).
"""

from __future__ import annotations

import sys
from pathlib import Path

from notchtube.geometry.export import export_files
from notchtube.solvers import Design, solve


def main(out_dir: Path) -> list[str]:
    design = Design.default()
    out_dir.mkdir(parents=True, exist_ok=True)
    straight = export_files(
        design,
        stl=out_dir / "d1.stl",
        threemf=out_dir / "d1.3mf",
        dxf=out_dir / "d1-pattern.dxf",
        svg=out_dir / "d1-pattern.svg",
    )
    state = solve(design, bending_tension=2.0)
    review = export_files(
        design, glb=out_dir / "d1-bent.glb", deformed=True, angles_rad=state.angles
    )
    written = [*straight.files, *review.files]
    for path in written:
        print(f"wrote {path}")
    return written


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "out"))
