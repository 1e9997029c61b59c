"""Scene files written back: a scene's TOML tables as text that ``tomllib`` reads to the same values.

Floats are written with ``repr``, which reads back to the same double, so a
camera saved by the viewer loads to the very same numbers.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _key(key: object) -> str:
    text = str(key)
    return text if BARE_KEY.fullmatch(text) else toml_string(text)  # "$" would let "a\n" pass


def toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes, plus DEL, which TOML refuses raw."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items()) + " }" \
            if value else "{}"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _sub_section(path: list[str], value: Any) -> bool:
    """Tables two levels down ([volumes.ct]) and tables of tables are sections; deeper
    tables are written inline."""
    return isinstance(value, dict) and (len(path) < 2 or _all_tables(value))


def _section(lines: list[str], path: list[str], table: dict[str, Any]) -> None:
    """Plain keys (and inline tables) first, then sub-tables, then arrays of tables."""
    plain = [(k, v) for k, v in table.items()
             if not _is_table_array(v) and not _sub_section(path, v)]
    header = bool(path) and (bool(plain) or not table)
    if header:
        lines.append(f"[{'.'.join(_key(p) for p in path)}]")
    lines += [f"{_key(k)} = {_value(v)}" for k, v in plain]
    if header or plain:
        lines.append("")
    for k, v in table.items():
        if _sub_section(path, v):
            _section(lines, path + [k], v)
    for k, v in table.items():
        if _is_table_array(v):
            for entry in v:
                lines.append(f"[[{'.'.join(_key(p) for p in path + [k])}]]")
                lines += [f"{_key(ek)} = {_value(ev)}" for ek, ev in entry.items()]
                lines.append("")


def _all_tables(value: Any) -> bool:
    """A table whose every value is a table is written as sub-sections ([volumes.ct])."""
    return bool(value) and all(isinstance(v, dict) for v in value.values())


def scene_text(table: dict[str, Any], header: str = "") -> str:
    """TOML text for a scene's tables (``tomllib.loads`` of it gives ``table`` back).

    Top-level tables become sections, tables of tables (``volumes``) their
    sub-sections, lists of tables (``structure``) arrays of tables; tables
    inside those are written inline.
    """
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    top = {k: v for k, v in table.items() if not isinstance(v, dict) and not _is_table_array(v)}
    lines += [f"{_key(k)} = {_value(v)}" for k, v in top.items()]
    if lines:
        lines.append("")
    for k, v in table.items():
        if isinstance(v, dict):
            _section(lines, [k], v)
    for k, v in table.items():
        if _is_table_array(v):
            _section(lines, [], {k: v})
    return "\n".join(lines).rstrip("\n") + "\n"
