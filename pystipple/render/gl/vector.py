"""The GL side of vector output: which texels are seen, and the paper beneath them.

Dots come from attribute passes drawn tile by tile (so any image size works
in bounded memory), over the rectangle the surfaces can cover only, with the
stipple shader's dot decision in them (``styles.DOT_DECISION_STYLE``), so
only dark pixels reach the CPU.  Opaque structures share one pass, where
the depth test leaves only the frontmost surface.  A translucent structure shows its back
faces and its front faces through each other, so each is one more pass,
with the opaque structures drawn too so that they still hide what lies
behind them.  Shading and the colour of colour-stippled paper go into a
raster underlay: the same render with a blank tone texture and no lines,
i.e. the image without its dots and lines.  Silhouettes and feature lines
are tested against the depth of the passes the line pass tests against
(``render.gl.lines``): opaque structures' lines against the opaque pass,
translucent structures' lines against the nearest of every surface (the
translucent passes' depths, or one more pass where those lack a structure).
"""

import numpy as np

from ...output.dots import DotCollector, Level, Stipples
from ...output.line_paths import LineSamples, collect
from ..tiles import split
from ..screen_box import covered_box
from ...texture.tone_texture import ToneTexture
from ..styles import DOT_DECISION_STYLE, MEASUREMENT_STYLE, uses_texture
from ..lines import frame_segments
from .lines import line_bias, line_worker
from .stipple_program import cube_offset
from .renderer import begin_pass
from .tiled import DEFAULT_TILE, TileTarget
from .window import check_gl_errors, gl_call_errors


# Line samples worked out on the line worker while the underlay draws, and their
# visible runs joined there while the dots are grouped (off: in turn, for the benches'
# stage times).
OVERLAP_LINES = True


def actor_levels(actor):
    """The cube levels the shader mixes for ``actor``'s last state."""
    s = actor.last_state
    levels = [Level(s.cube_size, tuple(cube_offset(actor.grid_shift, s.cube_size)),
                    1.0 - s.blend_weight)]
    if s.blend_weight > 0.0:
        levels.append(Level(s.blend_cube_size,
                            tuple(cube_offset(actor.grid_shift, s.blend_cube_size)),
                            s.blend_weight))
    return levels


def layers(renderer):
    """(occluders, translucent actor or None, faces) for each attribute pass."""
    visible = [a for a in renderer.actors if a.visible]
    opaque = [a for a in visible if not a.property.translucent]
    out = [(opaque, None, None)]
    for actor in visible:
        if actor.property.translucent and uses_texture(actor.property.style):
            out += [(opaque, actor, "back"), (opaque, actor, "front")]
    return out


def _draw_layer(renderer, resources, tile, occluders, actor, faces, states, colour=True):
    """One attribute pass.  With a translucent ``actor`` only its pixels are read, so the
    occluders go into depth alone (colour writes off); ``colour=False`` draws everything
    into depth alone.  Without one, the occluders without dots go into depth alone too,
    before the stippled ones, whose pixels are read and carry the dot decision."""
    from OpenGL import GL

    def style(a, read):
        return DOT_DECISION_STYLE if read and uses_texture(a.property.style) \
            else MEASUREMENT_STYLE

    cam = renderer.camera  # clipping range and cube states: advance_levels, for every pass
    begin_pass(tile.width, tile.height, (0.0, 0.0, 0.0, 0.0))
    GL.glLoadMatrixd(tile.crop(cam.projection_matrix(tile.image_width / tile.image_height)).T)
    view = cam.view_matrix()
    occluders_read = colour and actor is None
    if actor is None:  # pixels of structures without dots are never read: depth alone, first
        occluders = sorted(occluders, key=lambda a: uses_texture(a.property.style))
    GL.glColorMask(GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE)
    try:
        for a in occluders:
            if occluders_read and uses_texture(a.property.style):
                GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
            # as the raster draws them: closed meshes without their back faces, nearest first
            cull = a.mapper.closed
            if cull:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glCullFace(GL.GL_BACK)
            renderer._draw_actor(resources, a, view, style(a, occluders_read), None,
                                 skip_back_clusters=cull, states=states)
            if cull:
                GL.glDisable(GL.GL_CULL_FACE)
        if colour:
            GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        if actor is not None:
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_FRONT if faces == "back" else GL.GL_BACK)
            renderer._draw_actor(resources, actor, view, style(actor, colour), None,
                                 skip_back_clusters=faces == "front", states=states)
            GL.glDisable(GL.GL_CULL_FACE)
    finally:
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
    GL.glUseProgram(0)


def _box_tiles(box, width, height, tile):
    """(side, tiles) of the passes over ``box`` (``screen_box.covered_box``)."""
    side = max(1, min(int(tile), max(box[2] - box[0], box[3] - box[1])))
    return side, [t for row in split(width, height, side, box=box) for t in row]


def render_underlay(window, renderer, width, height, tile=DEFAULT_TILE, states=None, box=None):
    """The image with every tone texture blank and no lines: paper, colour and shading.

    Returns ((left, top), pixels (h, w, 3) uint8) of the smallest rectangle
    outside which that image is the plain background, or None where it is
    all background (white stipple paper on white).  Only ``box`` (default:
    ``covered_box``) is drawn: no surface lies outside it.
    """
    blanks = {}

    def blank(texture):
        if texture.uid not in blanks:
            blanks[texture.uid] = ToneTexture(np.zeros_like(texture.grey), texture.tones,
                                              f"{texture.name} (blank)")
        return blanks[texture.uid]

    if states is None:
        states = renderer.advance_levels(height)
    if box is None:
        box = covered_box(renderer, width, height)
    side, tiles = _box_tiles(box, width, height, tile)
    if not tiles:
        return None
    left, top = box[0], box[1]
    image = np.empty((box[3] - top, box[2] - left, 3), dtype=np.uint8)
    differs = np.zeros(image.shape[:2], dtype=bool)
    # RGBA bytes read as one little-endian uint32 per pixel, alpha masked off
    rgb = np.array([*np.round(255.0 * np.asarray(renderer.background)), 0], dtype=np.uint8)
    background = rgb.view("<u4")[0]
    saved_texture = renderer.texture
    saved = [(a, a.property) for a in renderer.actors]
    target = TileTarget(window, side)
    try:
        renderer.texture = blank(saved_texture)
        for a, prop in saved:  # the lines are paths in the vector file
            if prop.texture is not None or prop.lines is not None:
                a.property = prop.replace(lines=None, texture=None if prop.texture is None
                                          else blank(prop.texture))
        for t in tiles:
            target.draw(renderer, t, states)
            rgba = target.read(t)
            rows = slice(t.top - top, t.top - top + t.height)
            cols = slice(t.left - left, t.left - left + t.width)
            image[rows, cols] = rgba[..., :3]
            differs[rows, cols] = (np.ascontiguousarray(rgba).view("<u4")[..., 0]
                                   & np.uint32(0x00FFFFFF)) != background
    finally:
        target.framebuffer.delete()
        renderer.texture = saved_texture
        for a, prop in saved:
            a.property = prop
    rows, cols = np.flatnonzero(differs.any(axis=1)), np.flatnonzero(differs.any(axis=0))
    if not len(rows):
        return None
    return ((left + int(cols[0]), top + int(rows[0])),
            image[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1])


def line_samples(renderer, width, height, lined=None):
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
    out = []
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


def lined_actors(renderer):
    """[(actor, Lines, translucent)] of the visible actors with lines."""
    return [(a, a.property.lines, a.property.translucent) for a in renderer.actors
            if a.visible and a.property.lines is not None]


def start_line_samples(renderer, width, height):
    """``line_samples`` on the line worker while GL draws; returns the call that waits.

    The actors' lines are read here: the underlay pass swaps the properties
    while the worker runs.  Their features are made here too (once per mesh).
    """
    lined = lined_actors(renderer)
    for a, _, _ in lined:
        a.mapper.features()
    if not OVERLAP_LINES:
        done = line_samples(renderer, width, height, lined)
        return lambda: done
    return line_worker().submit(line_samples, renderer, width, height, lined).result


def render_stipples(window, renderer, width, height, tile=DEFAULT_TILE, progress=False,
                    metadata=None, physical_size_mm=None, decide="gl"):
    """Stipples (dots and lines per structure, underlay) of the frame ``renderer`` draws at
    width x height.

    ``decide`` names who decides which pixels show a dark texel: "gl" (the
    pass's shader, as the raster does) or "twin" (the float64 twin from the
    pass's attributes: the reference, for tests).
    """
    if decide not in ("gl", "twin"):
        raise ValueError(f"decide must be 'gl' or 'twin', not {decide!r}")
    states = renderer.advance_levels(height)  # once, for the whole image and every pass
    box = covered_box(renderer, width, height)  # outside it no surface: no pass draws there
    # CPU work while GL draws: GL calls and NumPy let go of the GIL
    wait_for_lines = start_line_samples(renderer, width, height)
    underlay = render_underlay(window, renderer, width, height, tile, states, box)
    origin, underlay = underlay if underlay is not None else ((0, 0), None)
    lined = wait_for_lines()
    side, tiles = _box_tiles(box, width, height, tile)
    target = TileTarget(window, side, ("rgba32f", "rgba32f"))
    collector = DotCollector()
    pending = {}  # back-face dots wait for their front face's paper
    passes = layers(renderer)
    visible = [a for a in renderer.actors if a.visible]
    opaque_lines = any(depth == "opaque" for _, depth, _, _ in lined)
    tinted_lines = any(tinted for _, _, tinted, _ in lined)
    all_lines = any(depth == "all" for _, depth, _, _ in lined)
    # Every surface's depth is the nearest of the translucent passes' (each draws the
    # opaque structures and one face of one translucent structure), unless a translucent
    # structure has no passes (it is not stippled): then one more pass draws them all.
    from_layers = all(uses_texture(a.property.style) for a in visible if a.property.translucent)
    if all_lines and not from_layers:
        passes.append((visible, None, "all"))
    layer_depth = tinted_lines or (all_lines and from_layers)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(passes) * len(tiles), desc="dot passes", unit="tile", leave=False)
    try:
        for t in tiles:
            # Translucent passes first: the paper they lay over what lies behind.
            order = sorted(range(len(passes)), key=lambda k: (passes[k][1] is None,
                                                              passes[k][2] == "all"))
            # (actor, faces) -> (its pixels in the layer, flat GL order; its opacity)
            cover = {}
            paper = []  # (pixels, opacity, depth) of each translucent layer, for tinted lines
            depths = []  # each translucent layer's depth
            for number in order:
                occluders, actor, faces = passes[number]
                if actor is None and faces is None and all_lines and from_layers:
                    # the translucent passes are done: the nearest of them is every surface
                    _test_lines(lined, "all", np.minimum.reduce(depths), t, ())
                stippled = [a for a in occluders if uses_texture(a.property.style)]
                if faces == "all" or (actor is None and not stippled):
                    if faces == "all" or opaque_lines:
                        _depth_pass(window, renderer, target, t, occluders, states, lined,
                                    "all" if faces == "all" else "opaque", paper)
                    if bar is not None:
                        bar.update()
                    continue  # no opaque stippled structure: no dots to collect
                window.context.make_current()
                target.framebuffer.bind()
                with gl_call_errors():
                    _draw_layer(renderer, window.resources, t, occluders, actor, faces, states)
                check_gl_errors("dot pass")
                # GL order (bottom row first), flat: pixels are gathered, never flipped whole
                first = target.read(t, 0, flip=False).reshape(-1, 4)
                second = target.read(t, 1, flip=False).reshape(-1, 4)
                # the id, and in its fraction which levels' texels are dark (stipple.frag)
                covered = np.flatnonzero(second[:, 3] > 0.0)
                code = second[covered, 3]
                whole = np.floor(code)
                ids = whole.astype(np.int64) - 1
                if actor is None:
                    collect_from = stippled
                    if opaque_lines:
                        _test_lines(lined, "opaque", target.read_depth(t), t, paper)
                else:
                    collect_from = [actor]
                    mine = np.zeros(len(second), dtype=bool)
                    mine[covered[ids == renderer.actors.index(actor)]] = True
                    cover[(id(actor), faces)] = (mine, actor.property.opacity)
                    if layer_depth:
                        depths.append(target.read_depth(t))
                        paper.append((mine.reshape(t.height, t.width)[::-1],
                                      actor.property.opacity, depths[-1]))
                for a in collect_from:
                    pick = ids == renderer.actors.index(a)
                    dark = None
                    if decide == "gl":  # only pixels some level finds dark go on
                        dark = np.rint(4.0 * (code[pick] - whole[pick])).astype(np.int64)
                        flat = covered[pick][dark > 0]
                        dark = dark[dark > 0]
                    else:
                        flat = covered[pick]
                    if not len(flat):
                        continue
                    gl_row, col = np.divmod(flat, t.width)
                    prop = a.property
                    part = number * len(renderer.actors) + renderer.actors.index(a)
                    pixels = (a.name, part, (prop.texture or renderer.texture).grey,
                              t.top + t.height - 1 - gl_row, t.left + col, first[flat, :3],
                              second[flat, :3], first[flat, 3], actor_levels(a),
                              prop.dot_opacity, prop.hit)
                    extra = {"dark": dark}
                    if faces == "back":
                        # a back face shows through its own front face (the next pass)
                        pending[id(a)] = (pixels, flat, extra)
                    elif actor is None and cover:
                        # every translucent surface in front of an opaque one covers it
                        collector.add_pixels(*pixels, np.prod(
                            [1.0 - opacity * m[flat] for m, opacity in cover.values()], axis=0),
                            **extra)
                    else:
                        collector.add_pixels(*pixels, **extra)
                if faces == "front" and id(actor) in pending:
                    pixels, flat, extra = pending.pop(id(actor))
                    m, opacity = cover[(id(actor), "front")]
                    collector.add_pixels(*pixels, 1.0 - opacity * m[flat], **extra)
                if bar is not None:
                    bar.update()
    finally:
        if bar is not None:
            bar.close()
        target.framebuffer.delete()
    names = [a.name for a in renderer.actors if a.visible and uses_texture(a.property.style)]
    jobs = [(a.name, a.property.lines, samples) for a, _, _, samples in lined]

    def paths():
        return [entry for entry in (collect(*job) for job in jobs) if len(entry)]

    lines = line_worker().submit(paths).result if OVERLAP_LINES else paths
    dots = collector.dots(list(dict.fromkeys(names)))  # while the worker joins the lines
    return Stipples(width, height, renderer.background, dots, underlay, dict(metadata or {}),
                    physical_size_mm, lines(), origin)


def _depth_pass(window, renderer, target, tile, occluders, states, lined, depth, paper):
    """Draw ``occluders`` for their depth only and test the lines that use it."""
    window.context.make_current()
    target.framebuffer.bind()
    with gl_call_errors():
        _draw_layer(renderer, window.resources, tile, occluders, None, None, states,
                    colour=False)
    check_gl_errors("depth pass")
    _test_lines(lined, depth, target.read_depth(tile), tile, paper)


def _test_lines(lined, depth, tile_depth, tile, paper):
    for _, kind, tinted, samples in lined:
        if kind == depth:
            for s in samples:
                s.test(tile_depth, tile.left, tile.top, paper if tinted else ())
