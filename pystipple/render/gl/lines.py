"""The line pass: silhouettes and feature lines of the actors that ask for them, depth-tested.

The renderer calls it twice.  Before the translucent surfaces
(``through=False``): lines of opaque actors, so translucent context in front
tints them like their surfaces.  After them (``through=True``): lines of
opaque actors whose ``Lines.through`` is set, tested against opaque depth
only, so a focus structure's outline shows through translucent context;
then the translucent actors' depth (no colour) and their own lines, so
their hidden parts stay hidden.
"""

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..lines import depth_bias, frame_segments, frame_view, joint_dots, view_segments

VERTEX = "lines.vert"
FRAGMENT = "lines.frag"

# The segments are worked out on the CPU in a worker thread while the surfaces are
# drawn: llvmpipe's vertex stage keeps one core busy, and NumPy and the GL calls
# release the GIL, so a second core, where one is free, takes them (docs/lines.md,
# "Cost").  False: in the drawing thread.
OVERLAP = True
_worker = None
_worker_lock = threading.Lock()


def line_worker():
    """The one worker thread the line pass (and the vector export's lines) run on."""
    global _worker
    with _worker_lock:
        if _worker is None:
            _worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pystipple-lines")
    return _worker


def start_segments(renderer, height, actors):
    """Start working out the frame's segments of every lined actor in ``actors``;
    returns {id(actor): Future} for ``draw_lines`` (None with OVERLAP off)."""
    if not OVERLAP:
        return None
    worker = line_worker()
    pending = {}
    for actor in actors:
        lines = actor.property.lines
        if lines is not None:
            # Camera and mesh precomputation here, so the worker reads nothing that changes.
            features = actor.mapper.features()
            view, per_pixel = frame_view(lines, renderer.camera, actor.mapper.anchor, height)
            pending[id(actor)] = worker.submit(view_segments, features, lines, view, per_pixel)
    return pending


def draw_lines(renderer, resources, view, height, opaque, translucent, through, pending=None):
    """Draw one half of the line pass (see above); returns {actor name: segment counts}.

    ``pending`` is what ``start_segments`` returned for this frame."""
    from OpenGL import GL

    lined = [a for a in opaque if a.property.lines is not None
             and a.property.lines.through == through]
    lined_translucent = [a for a in translucent if a.property.lines is not None] if through else []
    if not lined and not lined_translucent:
        return {}
    cam = renderer.camera
    defines = ("ORTHOGRAPHIC",) if cam.orthographic else ()
    program = resources.program(FRAGMENT, defines, vertex=VERTEX)
    counts = {}
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glDisable(GL.GL_BLEND)
    GL.glDepthMask(GL.GL_TRUE)
    GL.glDepthFunc(GL.GL_LEQUAL)
    program.use()
    for actor in lined:
        counts[actor.name] = _draw_actor_lines(GL, program, actor, cam, view, height, pending)
    if lined_translucent:
        GL.glColorMask(GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE, GL.GL_FALSE)
        program.set_uniforms(depth_bias=0.0, near_plane=cam.near)
        for actor in translucent:
            GL.glMatrixMode(GL.GL_MODELVIEW)
            GL.glLoadMatrixd((view @ actor.model_matrix()).T)
            resources.mesh(actor.mapper).draw()
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        for actor in lined_translucent:
            counts[actor.name] = _draw_actor_lines(GL, program, actor, cam, view, height, pending)
    GL.glDepthFunc(GL.GL_LESS)
    GL.glLineWidth(1.0)
    GL.glPointSize(1.0)
    GL.glUseProgram(0)
    return counts


def _draw_actor_lines(GL, program, actor, cam, view, height, pending):
    lines = actor.property.lines
    if pending and id(actor) in pending:
        segments = pending.pop(id(actor)).result()
    else:
        segments = frame_segments(actor.mapper.features(), lines, cam, actor.mapper.anchor,
                                  height)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadMatrixd((view @ actor.model_matrix()).T)
    program.set_uniforms(line_color=(*lines.color, 1.0), near_plane=cam.near)
    GL.glLineWidth(lines.width)
    GL.glPointSize(lines.width)
    per_pixel = cam.world_per_pixel(actor.mapper.anchor, height)
    counts = {}
    for kind, segs in segments.items():
        counts[kind] = int(len(segs))
        if len(segs) == 0:
            continue
        program.set_uniforms(depth_bias=line_bias(actor, cam, height, kind))
        data = np.ascontiguousarray(segs.reshape(-1, 3), dtype=np.float32)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, data)
        GL.glDrawArrays(GL.GL_LINES, 0, len(data))
        # Dots fill the gaps where segments shorter than a pixel light none (crease
        # edges) and where a chain of chords turns (joint_dots).  A line one pixel
        # wide steps diagonally; a dot on every joint keeps it 4-connected.
        if kind == "crease":  # each crease vertex once
            dots = actor.mapper.features().crease_joints(lines.crease_angle)
        else:
            dots = joint_dots(segs, per_pixel, lines.width <= 1.0)
        dots = np.ascontiguousarray(dots, dtype=np.float32)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, dots)
        GL.glDrawArrays(GL.GL_POINTS, 0, len(dots))
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
    return counts


def line_bias(actor, camera, height, kind="silhouette", lines=None):
    """The depth pull of ``actor``'s lines of ``kind`` (``lines``: its Lines, by default
    those of its property).

    Creases lie on the mesh's own edges, so a few pixels do; view-dependent
    lines sit where the surface turns away and get the pull for the
    structure's radius (half its bounding diagonal).
    """
    radius = 0.0
    if kind != "crease":
        b = actor.bounds
        radius = 0.5 * float(np.linalg.norm(b[1] - b[0]))
    lines = actor.property.lines if lines is None else lines
    return depth_bias(lines, camera, actor.mapper.anchor, height, radius)
