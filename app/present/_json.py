"""Results as strict JSON values: numpy arrays to lists, non-finite floats to null (so the
output always parses; JSON has no Infinity or NaN), mapping keys to strings."""

from __future__ import annotations

import math
from typing import Any


def finite(value: Any) -> Any:
    """`value` with arrays as lists, NaN and +-inf as None and dict keys as str,
    recursively (tuples become lists)."""
    if hasattr(value, "tolist") and not isinstance(value, (int, float)):
        value = value.tolist()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    return value
