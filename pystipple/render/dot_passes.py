"""The attribute passes a vector export draws to find the visible texels, GL-free.

Opaque structures share one pass, where the depth test leaves only the
frontmost surface.  A translucent structure shows its back faces and its
front faces through each other, so each is one more pass, with the opaque
structures drawn too so that they still hide what lies behind them.  In a
pass, structures whose pixels are not read go into depth alone.  The pass
writes the stipple stage's inputs and, for stippled structures, each cube
level's dot decision (``styles.DOT_DECISION_STYLE``, see ``stipple.frag``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .frame import Frame, SurfaceDraw, SurfacePass
from .styles import DOT_DECISION_STYLE, MEASUREMENT_STYLE, uses_texture
from .tiles import Tile

if TYPE_CHECKING:
    from .actor import Actor
    from .cube_size import CubeState
    from .renderer import Renderer


@dataclass(frozen=True)
class DotPass:
    """``occluders`` (actors drawn for the depth test, and for their dots when ``actor``
    is None), one translucent ``actor`` and its ``faces`` ("back" or "front"), or
    ``faces="all"``: every occluder into depth alone (what hides translucent lines)."""

    occluders: tuple[Actor, ...]
    actor: Actor | None = None
    faces: str | None = None

    @property
    def translucent(self) -> bool:
        return self.actor is not None


def dot_passes(renderer: Renderer) -> list[DotPass]:
    """The opaque pass, then a back-face and a front-face pass per translucent stippled actor."""
    visible = [a for a in renderer.actors if a.visible]
    opaque = tuple(a for a in visible if not a.property.translucent)
    out = [DotPass(opaque)]
    for actor in visible:
        if actor.property.translucent and uses_texture(actor.property.style):
            out += [DotPass(opaque, actor, "back"), DotPass(opaque, actor, "front")]
    return out


def plan_dot_pass(renderer: Renderer, dot_pass: DotPass, tile: Tile, states: dict[int, CubeState],
                  colour: bool = True) -> Frame:
    """The frame of one pass over ``tile``.  With a translucent actor only its pixels are
    read, so the occluders go into depth alone; ``colour=False`` draws everything into
    depth alone.  Without one, the occluders without dots go into depth first, before
    the stippled ones, whose pixels are read and carry the dot decision.  Closed meshes
    are drawn as the raster draws them: without their back faces, nearest first."""
    cam = renderer.camera  # clipping range and cube states: advance_levels, for every pass
    view = cam.view_matrix()
    bounds = renderer.bounds()
    index = {id(a): k for k, a in enumerate(renderer.actors)}

    def style(a: Actor, read: bool) -> str:
        return DOT_DECISION_STYLE if read and uses_texture(a.property.style) \
            else MEASUREMENT_STYLE

    occluders: Sequence[Actor] = dot_pass.occluders
    actor = dot_pass.actor
    occluders_read = colour and actor is None
    if actor is None:  # pixels of structures without dots are never read: depth alone, first
        occluders = sorted(occluders, key=lambda a: uses_texture(a.property.style))
    draws: list[SurfaceDraw] = []
    for a in occluders:
        read = occluders_read and uses_texture(a.property.style)
        cull = a.mapper.closed
        draws.append(renderer.surface_draw(index[id(a)], a, view, style(a, occluders_read),
                                           states[id(a)], bounds,
                                           "front" if cull else "all", cull, colour=read,
                                           record=False))
    if actor is not None:
        faces = dot_pass.faces
        if faces not in ("back", "front"):
            raise ValueError(f"a translucent actor's pass draws back or front faces, not {faces!r}")
        draws.append(renderer.surface_draw(index[id(actor)], actor, view, style(actor, colour),
                                           states[id(actor)], bounds, faces,
                                           faces == "front", colour=colour,
                                           record=False))
    return Frame(tile.width, tile.height, renderer.projection(tile.width, tile.height, tile),
                 view, (0.0, 0.0, 0.0, 0.0), (SurfacePass(tuple(draws)),), renderer.light,
                 tile, tile.image_height)
