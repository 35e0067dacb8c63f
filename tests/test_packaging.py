"""The code imports itself by its installed names (notchtube.app, ...), never by the bare
folder names that would shadow or collide with other projects' packages."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BARE = re.compile(r"^\s*(?:from|import)\s+(app|geometry|solvers|static)(?:[.\s]|$)", re.M)


def test_no_bare_top_level_imports() -> None:
    offenders = [
        f"{path.relative_to(ROOT)}:{text[: m.start()].count(chr(10)) + 1}"
        for folder in ("app", "geometry", "solvers", "static", "tests", "scripts")
        for path in sorted((ROOT / folder).rglob("*.py"))
        for text in [path.read_text(encoding="utf-8")]
        for m in BARE.finditer(text)
    ]
    assert offenders == []


def test_every_benchmark_module_exists() -> None:
    """`notchtube bench` imports each benchmark module; none may be missing (the old
    optional list skipped an absent FEA package in silence)."""
    import importlib

    from notchtube.app.bench import BENCHMARK_MODULES

    for name in BENCHMARK_MODULES:
        assert callable(importlib.import_module(name).benchmarks), name
