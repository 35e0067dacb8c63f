"""From a parsed design dict to a `Design`: merge over the default preset, check tables
and keys, coerce values by kind (from the key table), build the dataclasses.
"""

from __future__ import annotations

import json
import math
import unicodedata
from dataclasses import fields
from typing import Any

from notchtube.solvers.design._files import read_design_dict
from notchtube.solvers.design._limits import MAX_NAME_CHARS
from notchtube.solvers.design._schema import (
    DEFAULT_PRESET,
    INT_KEYS,
    LIST_KEYS,
    PER_NOTCH,
    PRESET_DIR,
    STRING_KEYS,
    TABLES,
    Design,
    DesignError,
)

_DEFAULT_CACHE: dict[str, Any] = {}


def default_dict() -> dict[str, Any]:
    if not _DEFAULT_CACHE:
        _DEFAULT_CACHE.update(read_design_dict(PRESET_DIR / f"{DEFAULT_PRESET}.toml"))
    return json.loads(json.dumps(_DEFAULT_CACHE))  # deep copy


def merge(base: dict[str, Any], data: dict[str, Any]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise DesignError(
            "file", "a design must be a table of design tables ([tube], [notches], ...)"
        )
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for key, value in data.items():
        if key == "name":
            out["name"] = value
            continue
        if key not in TABLES:
            known = ", ".join(["name", *TABLES])
            raise DesignError(str(key), f"unknown table or key; known: {known}")
        if not isinstance(value, dict):
            raise DesignError(str(key), f"must be a table of keys, got {_show(value)}")
        allowed = {f.name for f in fields(TABLES[key])}
        for sub, subvalue in value.items():
            if sub not in allowed:
                raise DesignError(
                    f"{key}.{sub}", f"unknown key; known keys: {', '.join(sorted(allowed))}"
                )
            out[key][sub] = subvalue
    return out


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignError(key, f"{_show(value)} is not a number")
    value = float(value)
    if not math.isfinite(value):
        raise DesignError(key, f"{value} is not a finite number")
    return value


def _coerce(table: str, key: str, value: Any) -> Any:
    dotted = f"{table}.{key}"
    if key in STRING_KEYS:
        if value not in STRING_KEYS[key]:
            allowed = " or ".join(repr(v) for v in STRING_KEYS[key])
            raise DesignError(dotted, f"{_show(value)} must be {allowed}")
        return value
    if key in INT_KEYS:
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise DesignError(dotted, f"{_show(value)} is not a whole number")
        return value
    if key in PER_NOTCH or key in LIST_KEYS:
        if isinstance(value, (list, tuple)):
            return tuple(_number(f"{dotted}[{i + 1}]", v) for i, v in enumerate(value))
        if key in LIST_KEYS:
            return (_number(dotted, value),)
        return _number(dotted, value)
    return _number(dotted, value)


def _validate_name(name: str) -> None:
    """Reject what no file format can carry: lone surrogates (not Unicode text: UTF-8, TOML
    and XML cannot encode them) and control characters, tab and newline included, and
    U+FFFE/U+FFFF (not XML 1.0 characters: the 3MF and SVG titles would be malformed)."""
    for position, char in enumerate(name, start=1):
        code = ord(char)
        if 0xD800 <= code <= 0xDFFF:
            raise DesignError(
                "name",
                f"holds a lone surrogate U+{code:04X} at character {position}; it is not "
                "valid Unicode text",
            )
        if unicodedata.category(char) == "Cc" or code in (0xFFFE, 0xFFFF):
            raise DesignError(
                "name",
                f"holds the control character U+{code:04X} at character {position}; names "
                "may not contain control characters (one line of printable text)",
            )


def build(data: dict[str, Any]) -> Design:
    name = data.get("name", "")
    if not isinstance(name, str):
        raise DesignError("name", f"{_show(name)} is not a string")
    if len(name) > MAX_NAME_CHARS:
        raise DesignError("name", f"is {len(name)} characters long; the limit is {MAX_NAME_CHARS}")
    _validate_name(name)
    parts = {}
    for table, cls in TABLES.items():
        values = data[table]
        kwargs = {f.name: _coerce(table, f.name, values[f.name]) for f in fields(cls)}
        parts[table] = cls(**kwargs)
    return Design(name=name, **parts)
