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
    """`notchtube bench` imports each module of benchmarks/ (the checkout's folder, found
    beside the package); none may be missing (the old optional list skipped an absent FEA
    package in silence), and every benchmarks/*.py is listed."""
    import importlib

    from notchtube.app.cli._batch import benchmarks_folder, benchmarks_package

    assert benchmarks_folder() == ROOT / "benchmarks"
    modules = benchmarks_package().MODULES
    for name in modules:
        assert callable(importlib.import_module(name).benchmarks), name
    on_disk = {f"benchmarks.{p.stem}" for p in (ROOT / "benchmarks").glob("[!_]*.py")}
    assert set(modules) == on_disk


def test_test_tooling_is_not_shipped() -> None:
    """The probe client and the benchmark hooks live in tests/support/ and benchmarks/,
    outside the installed folders."""
    shipped = [
        p.relative_to(ROOT)
        for top in ("app", "geometry", "solvers")
        for p in (ROOT / top).rglob("*.py")
    ]
    assert not [p for p in shipped if p.name in ("probe.py", "bench.py", "bench_server.py")]
