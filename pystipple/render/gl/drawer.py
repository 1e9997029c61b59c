"""The drawer: carries out a planned ``Frame`` (``render.frame``) in the current context.

VTK's split between vtkRenderer and its OpenGL delegate: what to draw is
decided GL-free by ``Renderer.plan``; this module sets the GL state of each
pass and draws.  The tiled, split and vector outputs and the line pass draw
frames through these same functions (``tiled``, ``split_window``,
``vector``, ``lines``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..frame import DrawRecord, Frame, LinePass, SurfaceDraw, SurfacePass
from .lines import draw_line_pass, start_segments
from .stipple_program import configured_program

if TYPE_CHECKING:
    from ..lighting import Light
    from ..workers import LineWorker
    from .resources import GLResources


def begin_pass(width: int, height: int, clear_color: Sequence[float]) -> None:
    """Viewport, cleared colour and depth, and the fixed state every pass starts from;
    the projection matrix is left current for the caller to load."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    GL.glViewport(0, 0, width, height)
    GL.glClearColor(*clear_color)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDepthFunc(GL.GL_LESS)
    GL.glDisable(GL.GL_BLEND)
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glDepthMask(GL.GL_TRUE)
    GL.glFrontFace(GL.GL_CCW)
    GL.glMatrixMode(GL.GL_PROJECTION)


def draw_frame(frame: Frame, resources: GLResources, overlap_lines: bool = True,
               worker: LineWorker | None = None) -> list[DrawRecord]:
    """Draw ``frame`` into the bound framebuffer; returns what it drew of each actor.

    ``resources`` is the GLResources of the current context (a window's
    ``context.resources``).  ``overlap_lines``: the line segments are worked
    out on ``worker`` (the context's ``line_worker``) while the surfaces draw;
    without a worker they are worked out in the line pass.
    """
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    begin_pass(frame.width, frame.height, frame.clear)
    GL.glLoadMatrixd(frame.projection.T)
    line_draws = frame.line_draws()
    pending = start_segments(worker, line_draws) \
        if overlap_lines and line_draws and worker is not None else None
    records: list[DrawRecord] = []
    counts: dict[int, dict[str, int]] = {}
    for p in frame.passes:
        if isinstance(p, LinePass):
            counts.update(draw_line_pass(p, resources, pending))
        else:
            records += draw_surface_pass(p, resources, frame.light)
    for record in records:
        if record.index in counts:
            record.lines = counts[record.index]
    GL.glUseProgram(0)
    return records


def draw_surface_pass(surface_pass: SurfacePass, resources: GLResources,
                      light: Light | None) -> list[DrawRecord]:
    """Draw a pass's surfaces; returns the records of the draws that report."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    if surface_pass.blend:
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA,
                               GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glDepthMask(GL.GL_FALSE)
    records: list[DrawRecord] = []
    try:
        for draw in surface_pass.draws:
            culled = draw.faces != "all"
            if culled:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glCullFace(GL.GL_BACK if draw.faces == "front" else GL.GL_FRONT)
            if not draw.colour:
                GL.glColorMask(GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE)
            drawn = draw_surface(draw, resources, light)
            if not draw.colour:
                GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
            if culled:
                GL.glDisable(GL.GL_CULL_FACE)
            if draw.record:
                state = draw.state
                records.append(DrawRecord(draw.index, draw.actor.name,
                                          draw.actor.mapper.face_count, drawn, draw.style,
                                          state.cube_size, state.level, state.ratio,
                                          state.blend_weight,
                                          "round" if draw.round_dots else "square",
                                          lod=draw.lod))
    finally:
        if surface_pass.blend:
            GL.glDepthMask(GL.GL_TRUE)
            GL.glDisable(GL.GL_BLEND)
    return records


def draw_surface(draw: SurfaceDraw, resources: GLResources, light: Light | None) -> int:
    """One actor's triangles with its program and uniforms; returns the faces sent."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    prop = draw.property
    state = draw.state
    mapper = draw.drawn_mapper
    program = configured_program(resources, draw.style, draw.texture, draw.defines)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadMatrixd(draw.modelview.T)
    program.bind()
    program.set_object_uniforms(cube_size=state.cube_size, anchor=mapper.anchor,
                                grid_origin=prop.grid_origin, color=prop.color,
                                opacity=prop.opacity, dot_opacity=prop.dot_opacity, light=light,
                                material=prop.material, blend_cube_size=state.blend_cube_size,
                                blend_weight=state.blend_weight, attribute_id=draw.actor_id,
                                tone=prop.tone, depth_range=draw.depth_range)
    buffers = resources.mesh(mapper)
    attribute = None
    tone = prop.tone
    location = program.tone_location() if tone is not None else -1
    if tone is not None and location >= 0:  # tone from shape: its terms made and uploaded once
        attribute = (location, buffers.tone_buffer(tone.shape_key, mapper.tone_shape(tone)))
    return buffers.draw(draw.ranges, attribute)
