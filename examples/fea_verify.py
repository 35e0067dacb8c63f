"""Verify the analytic notch model of D1 with the built-in finite-element model.

Run: python examples/fea_verify.py [NOTCHES] [REFINEMENT]   (default 1 notch at
refinement 1: a few seconds; `notchtube fea` runs the full verification).
"""

from __future__ import annotations

import sys

from notchtube.app.present import fea_text
from notchtube.solvers import Design
from notchtube.solvers.fea import verify


def main(notches: int, refinement: int) -> dict[str, object]:
    result = verify(Design.default(), notches=notches, refinement=refinement)
    print(fea_text(result))
    return result.to_dict()


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    main(*(args + [1, 1][len(args) :]))
