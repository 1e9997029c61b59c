"""Wording for error messages about names: closest known names, and long lists cut short."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def did_you_mean(name: object, known: Iterable[object], limit: int = 3) -> str:
    """`` (did you mean 'a' or 'b'?)`` for the closest of ``known`` to ``name``, else ``""``."""
    known = [str(k) for k in known]
    lowered = {k.lower(): k for k in known}
    matches = set(difflib.get_close_matches(str(name).lower(), list(lowered), n=limit, cutoff=0.6))
    if not matches:
        return ""
    shown = [repr(k) for k in lowered.values() if k.lower() in matches]  # in the known order
    text = shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]
    return f" (did you mean {text}?)"


def listed(items: Iterable[object], noun: str, limit: int = 10, one: str | None = None) -> str:
    """``"3 labels: a, b, c"``; longer lists end ``", ... and 107 more"``.

    ``noun`` is plural; ``one`` is its singular (default: ``noun`` less its last letter).
    """
    items = [str(i) for i in items]
    if not items:
        return f"no {noun}"
    head = ", ".join(items[:limit])
    more = len(items) - limit
    word = noun if len(items) != 1 else (one or noun[:-1])
    return f"{len(items)} {word}: {head}" + (f", ... and {more} more" if more > 0 else "")
