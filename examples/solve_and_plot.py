"""Solve the D1 reference segment along its loading/unloading loop and plot Θ(F_b).

Run: python examples/solve_and_plot.py [OUT_DIR]   (writes theta_loop.csv and
theta_loop.svg there; default ./out). Uses only the public Python API.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from notchtube.solvers import Design, solve
from notchtube.solvers.bending import tension_sweep

WIDTH, HEIGHT, MARGIN = 480, 320, 48


def svg_plot(x: np.ndarray, curves: dict[str, np.ndarray], x_label: str, y_label: str) -> str:
    """A small self-contained SVG line chart (no plotting library needed)."""
    top = max(float(np.max(c)) for c in curves.values()) * 1.05 or 1.0
    right = float(np.max(x)) or 1.0

    def px(xv: float, yv: float) -> str:
        sx = MARGIN + (WIDTH - 2 * MARGIN) * xv / right
        sy = HEIGHT - MARGIN - (HEIGHT - 2 * MARGIN) * yv / top
        return f"{sx:.1f},{sy:.1f}"

    colours = ["#1f77b4", "#d62728", "#2ca02c"]
    lines = [
        f'<polyline fill="none" stroke="{colours[i % 3]}" stroke-width="2" '
        f'points="{" ".join(px(a, b) for a, b in zip(x, y, strict=True))}"/>'
        f'<text x="{WIDTH - MARGIN - 90}" y="{MARGIN + 16 * i}" fill="{colours[i % 3]}" '
        f'font-size="12">{name}</text>'
        for i, (name, y) in enumerate(curves.items())
    ]
    axes = (
        f'<line x1="{MARGIN}" y1="{HEIGHT - MARGIN}" x2="{WIDTH - MARGIN}" '
        f'y2="{HEIGHT - MARGIN}" stroke="black"/>'
        f'<line x1="{MARGIN}" y1="{MARGIN}" x2="{MARGIN}" y2="{HEIGHT - MARGIN}" stroke="black"/>'
        f'<text x="{WIDTH / 2}" y="{HEIGHT - 12}" font-size="12" text-anchor="middle">{x_label}</text>'
        f'<text x="14" y="{HEIGHT / 2}" font-size="12" transform="rotate(-90 14 {HEIGHT / 2})" '
        f'text-anchor="middle">{y_label} (0 to {top:.0f})</text>'
    )
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}">'
        f'<rect width="100%" height="100%" fill="white"/>{axes}{"".join(lines)}</svg>\n'
    )


def main(out_dir: Path) -> dict[str, float]:
    design = Design.default()
    state = solve(design, bending_tension=2.0)
    print(
        f"{design.name}: Θ = {math.degrees(state.bending_angle):.1f}° at 2 N "
        f"({'converged' if state.converged else 'NOT converged'}, {state.iterations} iterations)"
    )
    sweep = tension_sweep(design, 4.0, samples=21)
    loading, unloading = np.degrees(sweep.loading), np.degrees(sweep.unloading)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = ["tension_n,loading_deg,unloading_deg"] + [
        f"{t:.4g},{a:.4f},{b:.4f}"
        for t, a, b in zip(sweep.tensions, loading, unloading, strict=True)
    ]
    (out_dir / "theta_loop.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    svg = svg_plot(
        sweep.tensions,
        {"loading": loading, "unloading": unloading},
        "bending tension (N)",
        "Θ (deg)",
    )
    (out_dir / "theta_loop.svg").write_text(svg, encoding="utf-8")
    print(f"wrote {out_dir / 'theta_loop.csv'} and {out_dir / 'theta_loop.svg'}")
    return {"theta_2n_deg": math.degrees(state.bending_angle), "theta_4n_deg": float(loading[-1])}


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "out"))
