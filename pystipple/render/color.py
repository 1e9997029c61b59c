"""Colours: three values in [0, 1], checked in one place for every value object."""

from __future__ import annotations

from typing import Any

from ..errors import InputError


def check_color(value: Any, source: str = "property",
                field: str = "color") -> tuple[float, float, float]:
    """``value`` as an (r, g, b) tuple of floats in [0, 1], or a one-line InputError."""
    try:
        color = tuple(float(c) for c in value)
    except (TypeError, ValueError):
        color = ()
    if len(color) != 3 or not all(0.0 <= c <= 1.0 for c in color):
        raise InputError(f"expected three values in [0, 1], got {value!r}", source, field)
    return color
