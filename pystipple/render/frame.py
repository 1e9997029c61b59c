"""What one frame draws, as typed values: the passes, their actors and faces, GL-free.

A ``Renderer`` (``render.renderer``) plans a ``Frame``; a drawer
(``render.gl.drawer``) carries it out.  Everything a pass needs that can be
worked out on the CPU (the projection of a tile, the programs' features,
the cube state, which clusters of a closed mesh face the eye, the depth
range of depth cueing, the line pass's depth pulls) is decided here, so the
drawer only sets GL state and draws, and another drawer (a test, a
different API) could draw the same frame.

Actor ids: an attribute pass writes ``ACTOR_ID_BASE + index`` of the actor
in ``Renderer.actors`` (0 where no surface covers the pixel);
``actor_index`` reads them back.  ``stipple.frag`` stores the id it is given.
"""

from __future__ import annotations

import builtins
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only
    from ..texture.tone_texture import ToneTexture
    from .actor import Actor
    from .cube_size import CubeState
    from .lighting import Light
    from .lines import Lines
    from .mapper import StippleMapper
    from .property import Property
    from .tiles import Tile

ACTOR_ID_BASE = 1  # ids start here: 0 marks a pixel no surface covers

# Faces a surface draw keeps: every one, or only those facing the eye or away from it.
FACES = ("all", "front", "back")


def actor_id(index: int) -> int:
    """The id an attribute pass writes for the actor at ``index`` of ``Renderer.actors``."""
    return ACTOR_ID_BASE + int(index)


def actor_index(ids: np.ndarray) -> np.ndarray:
    """Actor indices of attribute-pass ids (float as read back; -1 where none)."""
    return np.rint(ids).astype(np.int64) - ACTOR_ID_BASE


@dataclass(frozen=True)
class SurfaceDraw:
    """One actor's triangles in one pass: its program, uniforms and which triangles."""

    actor: Actor
    index: int  # in Renderer.actors
    property: Property  # the actor's, when the frame was planned
    style: str  # the program's style (an actor's own, or the pass's: attributes, ...)
    defines: tuple[str, ...]  # the program's #defines (styles.shader_defines)
    texture: ToneTexture
    state: CubeState
    modelview: np.ndarray
    faces: str = "all"  # FACES: culled to front or back faces, or none culled
    # (first, count) triangle runs (mapper.draw_ranges), None: all
    ranges: tuple[np.ndarray, np.ndarray] | None = None
    depth_range: tuple[float, float] | None = None  # of depth cueing, when the tone has depth
    round_dots: bool = False
    colour: bool = True  # False: into depth alone
    record: bool = True  # this draw reports the actor in the frame's records
    mapper: StippleMapper | None = None  # the level of detail drawn (None: the actor's own)
    lod: dict[str, Any] | None = None  # that level's faces and projected error (None: LOD off)

    # builtins.property: the field "property" above hides the name for type checkers
    @builtins.property
    def drawn_mapper(self) -> StippleMapper:
        return self.actor.mapper if self.mapper is None else self.mapper

    @builtins.property
    def actor_id(self) -> int:
        return actor_id(self.index)


@dataclass(frozen=True)
class SurfacePass:
    """Surface draws with one blend and depth-write setting."""

    draws: tuple[SurfaceDraw, ...]
    blend: bool = False  # translucent: alpha blending, depth writes off
    name: str = "opaque"


@dataclass(frozen=True)
class LineDraw:
    """One actor's silhouettes and feature lines in a line pass."""

    actor: Actor
    index: int
    lines: Lines
    modelview: np.ndarray
    view: dict[str, np.ndarray]  # what the segments need of the camera (lines.frame_view)
    per_pixel: float  # object length of a pixel at the actor's anchor
    bias: dict[str, float]  # line kind -> depth pull (render.lines.depth_bias)


@dataclass(frozen=True)
class LinePass:
    """Lines drawn with depth testing.  ``through``: after the translucent surfaces,
    tested against opaque depth only; ``depth_first``: translucent actors whose depth
    goes in (no colour) before their own lines."""

    lines: tuple[LineDraw, ...]
    through: bool = False
    depth_first: tuple[tuple[Actor, np.ndarray], ...] = ()  # (actor, modelview) pairs
    lines_after: tuple[LineDraw, ...] = ()  # of translucent actors, after their depth
    near: float = 0.01
    orthographic: bool = False


@dataclass(frozen=True)
class Frame:
    """One frame: size, matrices, the colour it clears to and its passes in order."""

    width: int
    height: int
    projection: np.ndarray
    view: np.ndarray
    clear: tuple[float, float, float, float]
    passes: tuple[SurfacePass | LinePass, ...]  # drawn in order
    light: Light | None = None
    tile: Tile | None = None
    line_height: int = 0  # pixels of the whole image, which line lengths are measured in

    def line_draws(self) -> list[LineDraw]:
        """Every LineDraw of the frame (their segments can be worked out before drawing)."""
        return [d for p in self.passes if isinstance(p, LinePass)
                for d in p.lines + p.lines_after]


@dataclass
class DrawRecord:
    """What a frame drew of one actor, for ``--json`` and tests (``as_dict``)."""

    index: int
    actor: str
    faces: int
    drawn_faces: int
    style: str
    cube_size: float
    level: int
    ratio: float
    blend_weight: float
    dots: str
    lines: dict[str, int] | None = field(default=None)  # segments per line kind
    lod: dict[str, Any] | None = field(default=None)  # the level drawn: level, faces, error_px

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "actor": self.actor, "faces": self.faces, "drawn_faces": self.drawn_faces,
            "style": self.style, "cube_size": self.cube_size, "level": self.level,
            "ratio": self.ratio, "blend_weight": self.blend_weight, "dots": self.dots}
        if self.lines is not None:
            out["lines"] = self.lines
        if self.lod is not None:
            out["lod"] = dict(self.lod)
        return out
