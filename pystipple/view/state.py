"""What the viewer shows: the camera and the side panel's settings, one frozen snapshot.

The server replaces the snapshot on each input and the render thread draws
whichever is newest, so nothing here is shared mutable state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..errors import InputError
from ..render.styles import STYLES
from .controls import OrbitCamera

MAX_TEXTURE_SCREEN_SIZE = 4096.0


@dataclass(frozen=True)
class StructureView:
    """One row of the side panel."""

    name: str
    visible: bool = True
    style: str = "stipple"
    opacity: float = 1.0
    lines: bool = False
    tone: bool = False

    def __post_init__(self):
        where = f"structure {self.name!r}"
        for key in ("visible", "lines", "tone"):
            if not isinstance(getattr(self, key), bool):
                raise InputError(f"expected true or false, got {getattr(self, key)!r}", where, key)
        if self.style not in STYLES:
            raise InputError(f"expected one of {', '.join(STYLES)}, got {self.style!r}", where,
                             "style")
        o = self.opacity
        if isinstance(o, bool) or not isinstance(o, (int, float)) or not 0.0 <= o <= 1.0:
            raise InputError(f"must lie in [0, 1], got {o!r}", where, "opacity")
        object.__setattr__(self, "opacity", float(o))

    def describe(self) -> dict:
        return {"name": self.name, "visible": self.visible, "style": self.style,
                "opacity": self.opacity, "lines": self.lines, "tone": self.tone}


@dataclass(frozen=True)
class ViewState:
    camera: OrbitCamera
    structures: tuple
    texture_screen_size: float   # pixels one tone-texture tile spans on screen
    input_seq: int = 0           # the newest input this state includes (for latency)

    def __post_init__(self):
        object.__setattr__(self, "structures", tuple(self.structures))
        ts = self.texture_screen_size
        if isinstance(ts, bool) or not isinstance(ts, (int, float)) or not (
                math.isfinite(ts) and 1.0 <= ts <= MAX_TEXTURE_SCREEN_SIZE):
            raise InputError(f"must lie in [1, {MAX_TEXTURE_SCREEN_SIZE:g}] pixels, got {ts!r}",
                             "view", "texture_screen_size")
        object.__setattr__(self, "texture_screen_size", float(ts))

    def structure(self, name: str) -> StructureView:
        for s in self.structures:
            if s.name == name:
                return s
        raise InputError("no such structure", "view", repr(name))

    def with_structure(self, name: str, **changes) -> ViewState:
        current = self.structure(name)
        changed = replace(current, **changes)
        return replace(self, structures=tuple(changed if s is current else s
                                              for s in self.structures))

    def describe(self) -> dict:
        return {"structures": [s.describe() for s in self.structures],
                "texture_screen_size": self.texture_screen_size,
                "camera": self.camera.table()}
