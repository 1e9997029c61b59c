"""Vector output: the dots and lines a frame shows, as ``Stipples`` for the SVG and PDF writers.

The attribute passes (``render.dot_passes``, drawn by ``render.gl.vector``)
show, per pixel, which surface point is seen and whether some cube level's
texel is dark there; the dark pixels are grouped into one dot per texel
(``output.dots``).  Translucent passes come first: the paper they lay over
what lies behind sets the opacity of the dots beneath.  Silhouettes and
feature lines are tested against the depth of the passes the line pass
tests against (``render.gl.lines``): opaque structures' lines against the
opaque pass, translucent structures' lines against the nearest of every
surface (the translucent passes' depths, or one more pass where those lack
a structure).
"""

from __future__ import annotations

import os
from pathlib import Path
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..render.cube_mapping import cube_offset
from ..render.dot_passes import DotPass, dot_passes
from ..render.frame import ACTOR_ID_BASE
from ..render.lines import frame_segments, line_bias
from ..render.screen_box import covered_box
from ..render.styles import uses_texture
from ..render.gl.tiled import DEFAULT_TILE
from ..render.gl.vector import attribute_target, box_tiles, draw_dot_pass, render_underlay
from .dots import DotCollector, DotPixels, Level, Stipples
from .line_paths import LineSamples, StructureLines, collect

if TYPE_CHECKING:
    from tqdm import tqdm

    from ..render.actor import Actor
    from ..render.cube_size import CubeState
    from ..render.gl.tiled import TileTarget
    from ..render.gl.window import OffscreenWindow
    from ..render.lines import Lines
    from ..render.renderer import Renderer
    from ..render.tiles import Tile

# (actor, its Lines, translucent): an actor whose lines a vector file shows
LinedActor = tuple["Actor", "Lines", bool]
# (actor, depth pass "opaque" or "all", tinted, its LineSamples per kind)
LineSampling = tuple["Actor", str, bool, list[LineSamples]]
# (its pixels in a translucent layer, flat GL order; its opacity) per (actor id, faces)
Cover = dict[tuple[int, str | None], tuple[np.ndarray, float]]
# (pixels, opacity, depth) of each translucent layer, for the lines it tints
Paper = list[tuple[np.ndarray, float, np.ndarray]]


def actor_levels(actor: Actor) -> list[Level]:
    """The cube levels the shader mixes for ``actor``'s last state."""
    s = actor.last_state
    if s is None:
        raise ValueError(f"{actor.name} has not been drawn: no cube levels yet")
    levels = [Level(s.cube_size, tuple(cube_offset(actor.grid_shift, s.cube_size)),
                    1.0 - s.blend_weight)]
    if s.blend_weight > 0.0:
        levels.append(Level(s.blend_cube_size,
                            tuple(cube_offset(actor.grid_shift, s.blend_cube_size)),
                            s.blend_weight))
    return levels


def line_samples(renderer: Renderer, width: int, height: int,
                 lined: Iterable[LinedActor] | None = None) -> list[LineSampling]:
    """[(actor, depth, tinted, [LineSamples per kind])] of the actors with lines.

    ``depth`` names the pass their visibility is tested against: "opaque"
    (opaque actors) or "all" (translucent actors: every surface hides
    them); ``tinted``: lines that translucent paper in front tints (those of
    opaque actors without ``Lines.through``).  ``lined`` is [(actor, its
    Lines, translucent)] (default: from the actors' properties now).
    """
    cam = renderer.camera
    projection = cam.projection_matrix(width / height)
    view = cam.view_matrix()
    out: list[LineSampling] = []
    for a, lines, translucent in (lined_actors(renderer) if lined is None else lined):
        segments = frame_segments(a.mapper.features(), lines, cam, a.mapper.anchor, height)
        modelview = view @ a.model_matrix()
        samples = [LineSamples(segs, modelview, projection,
                               line_bias(a, cam, height, kind, lines),
                               cam.orthographic, width, height, cam.near)
                   for kind, segs in segments.items() if len(segs)]
        out.append((a, "all" if translucent else "opaque",
                    not translucent and not lines.through, samples))
    return out


def lined_actors(renderer: Renderer) -> list[LinedActor]:
    """[(actor, Lines, translucent)] of the visible actors with lines."""
    return [(a, lines, a.property.translucent) for a in renderer.actors
            if a.visible and (lines := a.property.lines) is not None]


def start_line_samples(window: OffscreenWindow, renderer: Renderer, width: int, height: int,
                       overlap: bool = True) -> Callable[[], list[LineSampling]]:
    """``line_samples`` on the context's line worker while GL draws (``overlap``); returns
    the call that waits.  The actors' features are made here (once per mesh)."""
    lined = lined_actors(renderer)
    for a, _, _ in lined:
        a.mapper.features()
    if not overlap:
        done = line_samples(renderer, width, height, lined)
        return lambda: done
    return window.line_worker.submit(line_samples, renderer, width, height,
                                                 lined).result


def render_stipples(window: OffscreenWindow, renderer: Renderer, width: int, height: int,
                    tile: int = DEFAULT_TILE, progress: bool = False,
                    metadata: dict[str, Any] | None = None,
                    physical_size_mm: tuple[float, float] | None = None, decide: str = "gl",
                    overlap_lines: bool = True) -> Stipples:
    """Stipples (dots and lines per structure, underlay) of the frame ``renderer`` draws at
    width x height, in ``window``'s context.

    ``decide`` names who decides which pixels show a dark texel: "gl" (the
    pass's shader, as the raster does) or "twin" (the float64 twin from the
    pass's attributes: the reference, for tests).  ``overlap_lines``: line
    samples are worked out, and their visible runs joined, on the context's
    line worker while GL draws and the dots are grouped.
    """
    if decide not in ("gl", "twin"):
        raise ValueError(f"decide must be 'gl' or 'twin', not {decide!r}")
    states = renderer.advance_levels(height, width)  # once, for the whole image and every pass
    box = covered_box(renderer, width, height)  # outside it no surface: no pass draws there
    # CPU work while GL draws: GL calls and NumPy let go of the GIL
    wait_for_lines = start_line_samples(window, renderer, width, height, overlap_lines)
    drawn = render_underlay(window, renderer, width, height, tile, states, box)
    origin, underlay = drawn if drawn is not None else ((0, 0), None)
    lined = wait_for_lines()
    side, tiles = box_tiles(box, width, height, tile)
    passes = _VectorPasses(renderer, lined, decide)
    target = attribute_target(window, side)
    bar = None
    if progress:
        from ..files.progress import progress_bar

        bar = progress_bar(total=len(passes.passes) * len(tiles), desc="dot passes", unit="tile")
    try:
        for t in tiles:
            passes.tile(target, t, states, bar)
    finally:
        if bar is not None:
            bar.close()
        target.framebuffer.delete()
    names = [a.name for a in renderer.actors if a.visible and uses_texture(a.property.style)]
    jobs = [(a.name, a.property.lines, samples) for a, _, _, samples in lined]

    def paths() -> list[StructureLines]:
        return [entry for entry in (collect(*job) for job in jobs) if len(entry)]

    lines = window.line_worker.submit(paths).result if overlap_lines else paths
    dots = passes.collector.dots(list(dict.fromkeys(names)))  # while the worker joins lines
    return Stipples(width, height, renderer.background, dots, underlay, dict(metadata or {}),
                    physical_size_mm, lines(), origin)


class _VectorPasses:
    """The dot passes of one export, tile by tile: what each shows becomes dots, and the
    depth of each tests the lines that depend on it."""

    def __init__(self, renderer: Renderer, lined: list[LineSampling], decide: str) -> None:
        self.renderer, self.lined, self.decide = renderer, lined, decide
        self.collector = DotCollector()
        self.index = {id(a): k for k, a in enumerate(renderer.actors)}
        self.passes = dot_passes(renderer)
        visible = [a for a in renderer.actors if a.visible]
        self.opaque_lines = any(depth == "opaque" for _, depth, _, _ in lined)
        tinted_lines = any(tinted for _, _, tinted, _ in lined)
        self.all_lines = any(depth == "all" for _, depth, _, _ in lined)
        # Every surface's depth is the nearest of the translucent passes' (each draws the
        # opaque structures and one face of one translucent structure), unless a
        # translucent structure has no passes (it is not stippled): then one more pass
        # draws them all.
        self.from_layers = all(uses_texture(a.property.style) for a in visible
                               if a.property.translucent)
        if self.all_lines and not self.from_layers:
            self.passes.append(DotPass(tuple(visible), None, "all"))
        self.layer_depth = tinted_lines or (self.all_lines and self.from_layers)
        # Translucent passes first: the paper they lay over what lies behind.
        self.order = sorted(range(len(self.passes)),
                            key=lambda k: (not self.passes[k].translucent,
                                           self.passes[k].faces == "all"))

    def tile(self, target: TileTarget, t: Tile, states: dict[int, CubeState],
             bar: tqdm | None = None) -> None:
        cover: Cover = {}
        paper: Paper = []
        depths: list[np.ndarray] = []  # each translucent layer's depth
        # back-face dots wait for their front face's paper
        pending: dict[int, tuple[DotPixels, np.ndarray]] = {}
        for number in self.order:
            p = self.passes[number]
            actor, faces = p.actor, p.faces
            if actor is None and faces is None and self.all_lines and self.from_layers:
                # the translucent passes are done: the nearest of them is every surface
                _test_lines(self.lined, "all", np.minimum.reduce(depths), t, ())
            stippled = [a for a in p.occluders if uses_texture(a.property.style)]
            if faces == "all" or (actor is None and not stippled):
                if faces == "all" or self.opaque_lines:
                    seen = draw_dot_pass(target, self.renderer, p, t, states, pixels=False,
                                         depth=True)
                    _test_lines(self.lined, "all" if faces == "all" else "opaque", seen.depth, t,
                                paper)
            else:
                self._dots(target, t, states, number, p, stippled, cover, paper, depths,
                           pending)
            if bar is not None:
                bar.update()

    def _dots(self, target: TileTarget, t: Tile, states: dict[int, CubeState], number: int,
              p: DotPass, stippled: list[Actor], cover: Cover, paper: Paper,
              depths: list[np.ndarray], pending: dict[int, tuple[DotPixels, np.ndarray]]
              ) -> None:
        actor, faces = p.actor, p.faces
        seen = draw_dot_pass(target, self.renderer, p, t, states,
                             depth=(actor is None and self.opaque_lines)
                             or (actor is not None and self.layer_depth))
        first, second = seen.first, seen.second
        assert first is not None and second is not None  # drawn with pixels
        # the id, and in its fraction which levels' texels are dark (stipple.frag)
        covered = np.flatnonzero(second[:, 3] > 0.0)
        code = second[covered, 3]
        whole = np.floor(code)
        ids = whole.astype(np.int64) - ACTOR_ID_BASE
        if actor is None:
            collect_from = stippled
            if self.opaque_lines:
                _test_lines(self.lined, "opaque", seen.depth, t, paper)
        else:
            collect_from = [actor]
            mine = np.zeros(len(second), dtype=bool)
            mine[covered[ids == self.index[id(actor)]]] = True
            cover[(id(actor), faces)] = (mine, actor.property.opacity)
            if self.layer_depth:
                assert seen.depth is not None  # drawn with its depth
                depths.append(seen.depth)
                paper.append((mine.reshape(t.height, t.width)[::-1], actor.property.opacity,
                              depths[-1]))
        for a in collect_from:
            pick = ids == self.index[id(a)]
            dark = None
            if self.decide == "gl":  # only pixels some level finds dark go on
                dark = np.rint(4.0 * (code[pick] - whole[pick])).astype(np.int64)
                flat = covered[pick][dark > 0]
                dark = dark[dark > 0]
            else:
                flat = covered[pick]
            if not len(flat):
                continue
            gl_row, col = np.divmod(flat, t.width)
            prop = a.property
            pixels = DotPixels(a.name, number * len(self.renderer.actors) + self.index[id(a)],
                               (prop.texture or self.renderer.texture).grey,
                               t.top + t.height - 1 - gl_row, t.left + col, first[flat, :3],
                               second[flat, :3], first[flat, 3], actor_levels(a),
                               prop.dot_opacity, prop.hit, dark)
            if faces == "back":
                # a back face shows through its own front face (the next pass)
                pending[id(a)] = (pixels, flat)
            elif actor is None and cover:
                # every translucent surface in front of an opaque one covers it
                self.collector.add_pixels(pixels, np.prod(
                    [1.0 - opacity * m[flat] for m, opacity in cover.values()], axis=0))
            else:
                self.collector.add_pixels(pixels)
        if faces == "front" and id(actor) in pending:
            pixels, flat = pending.pop(id(actor))
            m, opacity = cover[(id(actor), "front")]
            self.collector.add_pixels(pixels, 1.0 - opacity * m[flat])


def _test_lines(lined: Iterable[LineSampling], depth: str, tile_depth: np.ndarray | None,
                tile: Tile, paper: Sequence[tuple[np.ndarray, float, np.ndarray]]) -> None:
    for _, kind, tinted, samples in lined:
        if kind == depth:
            assert tile_depth is not None  # a tile with line samples has drawn its depth
            for s in samples:
                s.test(tile_depth, tile.left, tile.top, paper if tinted else ())


def write_vector_frames(path: str | os.PathLike[str], frames: Iterable[Stipples],
                        suffix: str) -> Path:
    """Write Stipples frames as frame_0000.svg (or .pdf) ... into a new folder; all or nothing."""
    from ..files.atomic import atomic_folder
    from ..files.formats import output_format

    folder = Path(path)
    write = output_format(f"frame{suffix}", ("vector",)).load()
    with atomic_folder(folder) as staging:
        for k, stipples in enumerate(frames):
            write(staging / f"frame_{k:04d}{suffix}", stipples)
    return folder
