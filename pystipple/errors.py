"""The exceptions pystipple raises on purpose; anything else is a bug."""

from __future__ import annotations

import os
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
