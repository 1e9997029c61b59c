"""The exceptions pystipple raises on purpose (anything else is a bug), and the warning a
name moved out of the public API gives for one release."""

from __future__ import annotations

import importlib
import os
import warnings
from collections.abc import Callable
from typing import Any


class PystippleError(Exception):
    """Base class of every error pystipple reports to its users."""


class InputError(PystippleError, ValueError):
    """Bad input: a file, a field of a file, or an argument.

    The message reads ``SOURCE: FIELD: what is wrong`` so a user sees at
    once which file and which field to fix.
    """

    def __init__(self, message: str, source: str | os.PathLike[str] | None = None,
                 field: str | None = None) -> None:
        self.source = None if source is None else str(source)
        self.field = field
        self.reason = message
        parts = [p for p in (self.source, field, message) if p]
        super().__init__(": ".join(parts))

    # through a worker's pipe with its source and field
    def __reduce__(self) -> tuple[type[InputError], tuple[Any, ...]]:
        return type(self), (self.reason, self.source, self.field)


class ContextError(PystippleError, RuntimeError):
    """No offscreen OpenGL context could be made or used."""


class ShaderError(PystippleError, RuntimeError):
    """A GLSL program failed to compile or link, or a uniform is unknown."""


class GLError(PystippleError, RuntimeError):
    """OpenGL reported an error after a call (checked in debug mode)."""


class MovedWarning(DeprecationWarning):
    """A public name moved or was renamed: the message names its replacement; the old
    name works for one more release."""


def warn_moved(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn (MovedWarning) that ``old`` is now ``new``."""
    warnings.warn(f"{old} is deprecated and goes in the next release: use {new}",
                  MovedWarning, stacklevel=stacklevel)


def moved_names(module: str, moves: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that keeps names moved out of ``module`` for one release.

    ``moves`` maps an old name to its new module (``"pystipple.volumes.labels"``) or
    module and name (``"pystipple.batch.animate:render_animation"``).  Using an old name
    warns with its replacement; the new module is imported by name on that use only, so
    the old one does not import it (no import circle through the shim).
    """
    def __getattr__(name: str) -> Any:
        if name not in moves:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        where, _, new = moves[name].partition(":")
        warn_moved(f"{module}.{name}", f"{where}.{new or name}")
        return getattr(importlib.import_module(where), new or name)

    return __getattr__
