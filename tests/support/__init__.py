"""Helpers of the tests, the benchmarks and scripts/load_dashboard.py (never shipped):

- `probe.py`: `ProbeClient`, a minimal viser-protocol client that connects like a tab;
- `tabs.py`: `Tab`, a probe tab and its server-side session;
- `interface_keys.py`: the JSON keys interfaces.md promises.

Fixtures live in tests/conftest.py.
"""
