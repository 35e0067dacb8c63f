"""Package layout: the top-level folders install under one `notchtube` namespace.

`app/`, `geometry/`, `solvers/` and `static/` stay at the top of the repository (the
layout the project was asked for) and install as `notchtube.app`, `notchtube.geometry`,
`notchtube.solvers` and `notchtube.static`; their sub-packages are found automatically, so
a new sub-package can never be left out of the wheel. Everything else lives in
pyproject.toml.
"""

from setuptools import find_packages, setup

TOP_LEVEL = ("app", "geometry", "solvers", "static")

packages = find_packages(include=[p for top in TOP_LEVEL for p in (top, f"{top}.*")])

setup(
    packages=[f"notchtube.{name}" for name in packages],
    package_dir={f"notchtube.{top}": top for top in TOP_LEVEL},
    package_data={"notchtube.static": ["*.toml", "*.csv", "*.json", "presets/*.toml"]},
)
