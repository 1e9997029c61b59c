"""The line pass: silhouettes and feature lines of a frame's ``LinePass``, depth-tested.

A frame has two (``Renderer.plan``).  Before the translucent surfaces
(``through=False``): lines of opaque actors, so translucent context in front
tints them like their surfaces.  After them (``through=True``): lines of
opaque actors whose ``Lines.through`` is set, tested against opaque depth
only, so a focus structure's outline shows through translucent context;
then the translucent actors' depth (no colour) and their own lines, so
their hidden parts stay hidden.
"""

from __future__ import annotations

from collections.abc import Iterable
from concurrent.futures import Future
from typing import TYPE_CHECKING, Any

import numpy as np

from ..frame import LineDraw, LinePass
from ..lines import joint_dots, line_kind, view_segments

if TYPE_CHECKING:
    from ..workers import LineWorker
    from .program import ShaderProgram
    from .resources import GLResources

# {actor index: the segments being worked out, {kind: (S, 2, 3) array}}
Pending = dict[int, Future[dict[str, np.ndarray]]]

VERTEX = "lines.vert"
FRAGMENT = "lines.frag"


def start_segments(worker: LineWorker, line_draws: Iterable[LineDraw]) -> Pending:
    """Start working out the segments of ``line_draws`` on ``worker`` (the context's);
    returns {index: Future} for ``draw_line_pass``.

    llvmpipe's vertex stage keeps one core busy while the surfaces draw, and
    NumPy and the GL calls release the GIL, so a second core, where one is
    free, takes the segments (docs/lines.md, "Cost").
    """
    pending: Pending = {}
    for d in line_draws:
        # The mesh's precomputation here, so the worker reads nothing that changes.
        features = d.actor.mapper.features()
        pending[d.index] = worker.submit(view_segments, features, d.lines, d.view, d.per_pixel)
    return pending


def draw_line_pass(line_pass: LinePass, resources: GLResources,
                   pending: Pending | None = None) -> dict[int, dict[str, int]]:
    """Draw one line pass; returns {actor index: {kind: segment count}}.

    ``pending`` is what ``start_segments`` returned for this frame (None:
    the segments are worked out here)."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    if not line_pass.lines and not line_pass.lines_after:
        return {}
    defines = ("ORTHOGRAPHIC",) if line_pass.orthographic else ()
    program = resources.program(FRAGMENT, defines, vertex=VERTEX)
    counts: dict[int, dict[str, int]] = {}
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glDisable(GL.GL_BLEND)
    GL.glDepthMask(GL.GL_TRUE)
    GL.glDepthFunc(GL.GL_LEQUAL)
    program.use()
    for d in line_pass.lines:
        counts[d.index] = _draw_lines(GL, program, d, line_pass.near, pending)
    if line_pass.lines_after:
        GL.glColorMask(GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE)
        program.set_uniforms(depth_bias=0.0, near_plane=line_pass.near)
        for actor, modelview in line_pass.depth_first:
            GL.glMatrixMode(GL.GL_MODELVIEW)
            GL.glLoadMatrixd(modelview.T)
            resources.mesh(actor.mapper).draw()
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        for d in line_pass.lines_after:
            counts[d.index] = _draw_lines(GL, program, d, line_pass.near, pending)
    GL.glDepthFunc(GL.GL_LESS)
    GL.glLineWidth(1.0)
    GL.glPointSize(1.0)
    GL.glUseProgram(0)
    return counts


def _draw_lines(GL: Any, program: ShaderProgram, d: LineDraw, near: float,
                pending: Pending | None) -> dict[str, int]:
    lines = d.lines
    if pending and d.index in pending:
        segments = pending.pop(d.index).result()
    else:
        segments = view_segments(d.actor.mapper.features(), lines, d.view, d.per_pixel)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadMatrixd(d.modelview.T)
    program.set_uniforms(line_color=(*lines.color, 1.0), near_plane=near)
    GL.glLineWidth(lines.width)
    GL.glPointSize(lines.width)
    counts: dict[str, int] = {}
    for kind, segs in segments.items():
        counts[kind] = int(len(segs))
        if len(segs) == 0:
            continue
        program.set_uniforms(depth_bias=d.bias[kind])
        data = np.ascontiguousarray(segs.reshape(-1, 3), dtype=np.float32)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, data)
        GL.glDrawArrays(GL.GL_LINES, 0, len(data))
        # Dots fill the gaps where segments shorter than a pixel light none (crease
        # edges) and where a chain of chords turns (joint_dots).  A line one pixel
        # wide steps diagonally; a dot on every joint keeps it 4-connected.
        joints = line_kind(kind).joints
        if joints is not None:  # the kind's own (creases: each crease vertex once)
            dots = joints(d.actor.mapper.features(), lines)
        else:
            dots = joint_dots(segs, d.per_pixel, lines.width <= 1.0)
        dots = np.ascontiguousarray(dots, dtype=np.float32)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, dots)
        GL.glDrawArrays(GL.GL_POINTS, 0, len(dots))
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
    return counts
