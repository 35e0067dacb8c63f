"""Print the README's design-key table (Markdown) from the key table in solvers/design.

Usage: python scripts/keys_table.py > /tmp/keys.md  (tests/test_limits.py checks that
README.md holds exactly this between its keys-table markers).
"""

from __future__ import annotations

from notchtube.solvers.design import keys_markdown

if __name__ == "__main__":
    print(keys_markdown(), end="")
