"""Layering: solvers never load geometry/app/viser/manifold3d; geometry never loads app/viser."""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest


def loaded_modules(statement: str) -> set[str]:
    code = f"import sys, json\n{statement}\nprint(json.dumps(sorted(sys.modules)))"
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    return set(json.loads(proc.stdout.strip().splitlines()[-1]))


SOLVER_MODULES = ["solvers"] + [
    f"solvers.{m.name}"
    for m in pkgutil.iter_modules([str(Path(__file__).resolve().parent.parent / "solvers")])
]


@pytest.mark.parametrize("module", SOLVER_MODULES)
def test_solvers_do_not_import_mesh_or_ui(module: str) -> None:
    mods = loaded_modules(f"import {module}")
    forbidden = {"viser", "manifold3d", "trimesh", "ezdxf", "geometry", "app"}
    assert not forbidden & {m.split(".")[0] for m in mods}


def test_geometry_does_not_import_app_or_viser() -> None:
    mods = loaded_modules(
        "import importlib, pkgutil, geometry\n"
        "[importlib.import_module('geometry.' + m.name) for m in pkgutil.iter_modules(geometry.__path__)]"
    )
    assert not {"viser", "app"} & {m.split(".")[0] for m in mods}
