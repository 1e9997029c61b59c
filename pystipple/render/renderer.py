"""Renderer: a camera, a light and actors, and the plan of each frame they make (GL-free).

The renderer holds the scene (VTK's vtkRenderer: actors, camera, light,
background) and plans frames as typed values (``render.frame``); a window
of ``render.gl`` draws them.  Opaque actors are drawn first, then
translucent ones, back faces before front faces, ordered so nested closed
surfaces (a vessel inside a liver) blend correctly: back faces
outermost-first (farthest corner first), then front faces innermost-first
(farthest nearest point first).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .actor import Actor
from .camera import Camera, box_corners
from .color import check_color
from .cube_size import CubeState
from .frame import Frame, LineDraw, LinePass, SurfaceDraw, SurfacePass
from .level_service import LevelService
from .lighting import Light
from .lines import frame_view, line_bias
from .styles import MEASUREMENT_STYLE, shader_defines
from .tiles import Tile
from .tone import depth_range

if TYPE_CHECKING:
    from ..texture.tone_texture import ToneTexture
    from .mapper import StippleMapper


class Renderer:
    """What one picture or sequence shows: ``actors``, ``camera``, ``light``, ``background``.

    Settings: ``auto_clipping`` (fit near and far to the visible bounds each frame),
    ``cluster_culling`` (skip back-facing clusters of closed opaque meshes),
    ``front_to_back`` (draw the rest nearest first, so hidden fragments fail the depth test
    early) and ``overlap_lines`` (work out line segments on the context's worker thread
    while the surfaces draw).  GL-free: an ``OffscreenWindow`` draws it.  ``levels`` is
    the service that picks each actor's level of detail per frame
    (``render.level_service``).

    Parameters
    ----------
    background : sequence of 3 float, optional
        RGB in [0, 1]; default white (paper).
    texture : ToneTexture, optional
        The tone texture of actors whose property has none; default the shipped one.
    levels : LevelService, optional
        Levels of detail: chains, their disk cache and the choice per frame; whoever
        runs the renderer may pass its own (the viewer's builds in the background).
        Default: one that builds a chain when a frame first needs it.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> renderer = ps.Renderer(background=(1.0, 1.0, 1.0))
    >>> ball = renderer.add_actor(trimesh.creation.icosphere(subdivisions=2), style="shade")
    >>> camera = renderer.reset_camera()  # the camera fitted to the visible actors
    >>> renderer.bounds().round(3).tolist()  # (2, 3): low and high corner, world units
    [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]
    """

    def __init__(self, background: Sequence[float] = (1.0, 1.0, 1.0),
                 texture: ToneTexture | None = None,
                 levels: LevelService | None = None) -> None:
        self.background = check_color(background, "renderer", "background")
        self.title = ""  # what the picture shows (an output's metadata)
        self.labels = False  # its pictures name their structures (a scene's labels = true)
        self.camera = Camera()
        self.light = Light()
        self.actors: list[Actor] = []
        self.levels = levels if levels is not None else LevelService()
        self._texture = texture
        self.auto_clipping = True
        self.cluster_culling = True
        self.front_to_back = True
        self.overlap_lines = True
        self.last_frame: list[dict[str, Any]] = []  # what the last whole frame drew, per actor
        # (visible mappers, bounds): bounds change with them only
        self._bounds_of: tuple[tuple[StippleMapper, ...], np.ndarray] | None = None

    @property
    def texture(self) -> ToneTexture:
        if self._texture is None:
            # start-up: on the path of every command
            from ..texture.tone_texture import default_texture

            self._texture = default_texture()
        return self._texture

    @texture.setter
    def texture(self, value: ToneTexture | None) -> None:
        self._texture = value

    def add_actor(self, actor: Any, **property_fields: Any) -> Actor:
        """Add ``actor`` (or a mesh, made into one with ``property_fields``).  Names are
        made unique (``name (2)``), so records, SVG groups and scene files can use them."""
        if not isinstance(actor, Actor):
            actor = Actor(actor, **property_fields)
        taken = {a.name for a in self.actors}
        if actor.name in taken:
            n = 2
            while f"{actor.name} ({n})" in taken:
                n += 1
            actor.name = f"{actor.name} ({n})"
        self.actors.append(actor)
        return actor

    def remove_actor(self, actor: Actor) -> None:
        self.actors.remove(actor)

    def bounds(self) -> np.ndarray:
        """(2, 3) box around the visible actors ((-1, 1) cube when none is visible)."""
        visible = tuple(a.mapper for a in self.actors if a.visible)
        if self._bounds_of is None or self._bounds_of[0] != visible:
            if visible:
                stacked = np.stack([m.bounds for m in visible])
                box = np.array([stacked[:, 0].min(axis=0), stacked[:, 1].max(axis=0)])
            else:
                box = np.array([[-1.0] * 3, [1.0] * 3])
            box.flags.writeable = False
            self._bounds_of = (visible, box)
        return self._bounds_of[1]

    def reset_camera(self) -> Camera:
        self.camera.reset(self.bounds())
        for actor in self.actors:
            actor.reset_levels()
        return self.camera

    def advance_levels(self, height: int, width: int | None = None) -> dict[int, CubeState]:
        """Fit the clipping range, advance every visible actor's cube levels by one frame and
        pick the level of detail it draws (``levels.choose``; ``width`` defaults to
        ``height``).

        Returns {id(actor): CubeState}.  ``plan`` does this itself unless given
        ``states``; a frame drawn in parts or tiles does it once and hands the
        states to each part.
        """
        if self.auto_clipping:
            self.camera.reset_clipping_range(self.bounds())
        states: dict[int, CubeState] = {}
        for actor in self.actors:
            if actor.visible:
                texture = actor.property.texture or self.texture
                state = actor.levels(texture.size).update(
                    self.camera.world_per_pixel(actor.center, height))
                actor.last_state = states[id(actor)] = state
                actor.drawn_mapper, actor.last_lod = self.levels.choose(
                    actor, self.camera, width or height, height)
        return states

    # -- planning ----------------------------------------------------------
    def projection(self, width: int, height: int, tile: Tile | None = None) -> np.ndarray:
        """The projection of a ``width`` x ``height`` frame, or of ``tile`` of a larger one."""
        if tile is None:
            return self.camera.projection_matrix(width / height)
        return tile.crop(self.camera.projection_matrix(tile.image_width / tile.image_height))

    def plan(self, width: int, height: int, style: str | None = None,
             part: tuple[int, int] | None = None, states: dict[int, CubeState] | None = None,
             tile: Tile | None = None, blank: bool = False) -> Frame:
        """The frame the renderer draws at ``width`` x ``height``.

        ``style`` overrides every actor's style (``attributes`` for the
        measurement pass).  ``part = (k, n)`` keeps only the k-th of n slices
        of each opaque mesh (sort-last rendering, ``render.gl.split_window``).
        ``tile`` (a ``render.tiles.Tile`` of ``width`` x ``height``) is that
        part of a larger image, through an off-axis cut of its projection.
        Give parts and tiles the ``states`` of ``advance_levels`` for the
        whole image, so each has the same cube size and level.  ``blank``:
        every tone texture blank and no lines (paper, colour and shading
        alone: a vector file's underlay).
        """
        cam = self.camera
        if states is None:
            states = self.advance_levels(height, width)
        measuring = style == MEASUREMENT_STYLE
        view = cam.view_matrix()
        bounds = self.bounds()
        visible = [(k, a) for k, a in enumerate(self.actors) if a.visible]
        opaque = [(k, a) for k, a in visible if measuring or not a.property.translucent]
        translucent = [(k, a) for k, a in visible
                       if not measuring and a.property.translucent]

        def surface(k: int, actor: Actor, faces: str = "all", skip_back: bool = False,
                    sliced: tuple[int, int] | None = None, record: bool = True) -> SurfaceDraw:
            return self.surface_draw(k, actor, view, style, states[id(actor)], bounds,
                                     faces, skip_back, sliced, blank=blank, record=record)

        passes: list[SurfacePass | LinePass] = []
        draws = []
        for k, actor in opaque:
            cull = actor.mapper.closed and not measuring
            draws.append(surface(k, actor, "front" if cull else "all", cull, part))
        passes.append(SurfacePass(tuple(draws)))
        # Lines of opaque structures go under the translucent ones, except those that
        # show through them (Lines.through: focus outlines).  A split frame draws them in
        # its first part; the depth merge hides what the other parts cover.
        lined = not measuring and not blank and (part is None or part[0] == 0) \
            and any(a.property.lines is not None for _, a in visible)
        line_height = tile.image_height if tile is not None else height
        if lined:
            passes.append(self._line_pass(opaque, (), False, view, line_height))
        if translucent:
            eye = cam.position
            far = {k: _corner_distance(a.bounds, eye, max) for k, a in translucent}
            near = {k: _corner_distance(a.bounds, eye, min) for k, a in translucent}
            back = sorted(translucent, key=lambda ka: -far[ka[0]])
            front = sorted(translucent, key=lambda ka: -near[ka[0]])
            passes.append(SurfacePass(tuple(surface(k, a, "back") for k, a in back),
                                      blend=True, name="translucent back faces"))
            passes.append(SurfacePass(tuple(surface(k, a, "front", record=False)
                                            for k, a in front),
                                      blend=True, name="translucent front faces"))
        if lined:
            passes.append(self._line_pass(opaque, translucent, True, view, line_height))
        clear = (0.0, 0.0, 0.0, 0.0) if measuring else (*self.background, 1.0)
        return Frame(width, height, self.projection(width, height, tile), view, clear,
                     tuple(passes), self.light, tile, line_height)

    def surface_draw(self, index: int, actor: Actor, view: np.ndarray, style: str | None,
                     state: CubeState, bounds: np.ndarray, faces: str = "all",
                     skip_back_clusters: bool = False, part: tuple[int, int] | None = None,
                     blank: bool = False, colour: bool = True,
                     record: bool = True) -> SurfaceDraw:
        """One actor's draw: its program's features, uniforms and triangle runs.

        ``skip_back_clusters`` leaves out clusters of a closed mesh that face
        away (with ``faces="front"``, so the picture is the same), nearest
        first when ``front_to_back``; ``part`` keeps one slice of them.
        """
        cam = self.camera
        prop = actor.property
        texture = prop.texture or self.texture
        if blank:
            texture = texture.blank()
        chosen = style or prop.style
        round_dots = prop.round_dots(texture.size, state)
        defines = shader_defines(chosen, specular=prop.material.specular > 0.0,
                                 two_sided=prop.material.two_sided,
                                 orthographic=cam.orthographic,
                                 blend=state.blend_weight > 0.0, hit=prop.hit, tone=prop.tone,
                                 round_dots=round_dots)
        ranges = None
        mapper = actor.drawn_mapper
        if skip_back_clusters and self.cluster_culling:
            if cam.orthographic:
                ranges = mapper.draw_ranges(cull_direction=cam.direction_of_projection,
                                            nearest_first=self.front_to_back)
            else:
                ranges = mapper.draw_ranges(cull_eye=cam.position - mapper.anchor,
                                            nearest_first=self.front_to_back)
        if part is not None:
            ranges = mapper.part_ranges(ranges, *part)
        return SurfaceDraw(actor, index, prop, chosen, defines, texture, state,
                           view @ actor.model_matrix(), faces, ranges,
                           depth_range(bounds, view) if prop.tone is not None else None,
                           round_dots, colour, record, mapper, actor.last_lod)

    def _line_pass(self, opaque: Iterable[tuple[int, Actor]],
                   translucent: Iterable[tuple[int, Actor]], through: bool, view: np.ndarray,
                   height: int) -> LinePass:
        """The lines of opaque actors whose ``Lines.through`` is ``through``; with
        ``through``, the translucent actors' depth and then their own lines too."""
        cam = self.camera
        lined = [(k, a) for k, a in opaque if a.property.lines is not None
                 and a.property.lines.through == through]
        lined_translucent = [(k, a) for k, a in translucent if a.property.lines is not None]

        def line_draw(k: int, actor: Actor) -> LineDraw:
            lines = actor.property.lines
            assert lines is not None  # only actors with lines are lined
            seen, per_pixel = frame_view(lines, cam, actor.mapper.anchor, height)
            bias = {kind: line_bias(actor, cam, height, kind) for kind in lines.kinds}
            return LineDraw(actor, k, lines, view @ actor.model_matrix(), seen, per_pixel, bias)

        depth_first = tuple((a, view @ a.model_matrix()) for _, a in translucent) \
            if lined_translucent else ()
        return LinePass(tuple(line_draw(k, a) for k, a in lined), through, depth_first,
                        tuple(line_draw(k, a) for k, a in lined_translucent),
                        cam.near, cam.orthographic)


def _corner_distance(bounds: np.ndarray, eye: np.ndarray,
                     pick: Callable[[np.ndarray], Any]) -> float:
    return float(pick(np.linalg.norm(box_corners(bounds) - eye, axis=1)))
