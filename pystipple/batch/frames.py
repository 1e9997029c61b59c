"""Exact parallel animations: replay the cube levels along the camera path first.

Cube splitting has hysteresis, so a frame's levels depend on every frame
before it.  The levels only need the camera and the actors' centres, not
GL: ``level_schedule`` runs ``Renderer.advance_levels`` over the whole
path, as ``Renderer.draw`` does, and records each actor's state before
each frame.  A worker restores that state and draws the frame, so frames
drawn anywhere, in any order, equal a serial render pixel for pixel.
"""

from ..analysis.animation import camera_path
from ..errors import moved_names


def sequence_cameras(renderer, count, rotate=0.0, zoom=(1.0, 1.0)):
    return list(camera_path(renderer.camera, count, rotate, tuple(zoom)))


def _visible_levels(renderer):
    for actor in renderer.actors:
        if actor.visible:
            texture = actor.property.texture or renderer.texture
            yield actor.levels(texture.size)


def save_levels(renderer):
    return [(levels.base_size, levels.level) for levels in _visible_levels(renderer)]


def restore_levels(renderer, saved):
    for levels, (base_size, level) in zip(_visible_levels(renderer), saved, strict=True):
        levels.base_size, levels.level = base_size, level


def level_schedule(renderer, height, count, rotate=0.0, zoom=(1.0, 1.0)):
    """Each visible actor's ``(base_size, level)`` before each frame of the path, and after
    the last (``count + 1`` entries).  Leaves the renderer's levels as they were.
    """
    start, base = save_levels(renderer), renderer.camera
    schedule = []
    try:
        for cam in sequence_cameras(renderer, count, rotate, zoom):
            schedule.append(save_levels(renderer))
            renderer.camera = cam
            renderer.advance_levels(height)  # exactly what draw does before each frame
        schedule.append(save_levels(renderer))
    finally:
        renderer.camera = base
        restore_levels(renderer, start)
    return schedule


def chunks(count, pieces):
    """Split frame indices 0..count-1 into at most ``pieces`` contiguous runs."""
    pieces = max(1, min(pieces, count))
    bounds = [round(k * count / pieces) for k in range(pieces + 1)]
    return [list(range(a, b)) for a, b in zip(bounds, bounds[1:]) if b > a]


# render_animation moved to batch/animate.py (from here it imported tasks, which import frames)
__getattr__ = moved_names(__name__, {"render_animation": "pystipple.batch.animate"})
