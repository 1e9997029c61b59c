"""Exact parallel animations: replay the cube levels along the camera path first.

Cube splitting has hysteresis, so a frame's levels depend on every frame
before it.  The levels only need the camera and the actors' centres, not
GL: ``level_schedule`` runs ``Renderer.advance_levels`` over the whole
path, as ``Renderer.draw`` does, and records each actor's state before
each frame.  A worker restores that state and draws the frame, so frames
drawn anywhere, in any order, equal a serial render pixel for pixel.
"""

from ..analysis.animation import apply_sequence_defaults, camera_path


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


def render_animation(input_path, options, count, rotate, zoom, pool, progress=False,
                     renderer=None):
    """The frames of one animation rendered on ``pool``, in order, and each frame's levels.

    ``options`` are the workers' RenderOptions; ``renderer`` (default: built
    here from ``input_path`` and ``options``) replays the cube levels.  The
    result equals ``analysis.animation.render_sequence`` on one window, pixel
    for pixel.
    """
    from ..errors import PystippleError
    from ..scene.pipeline import build_renderer
    from .tasks import render_frames

    height = options.height
    if renderer is None:
        renderer, _ = build_renderer(input_path, options)
    saved = apply_sequence_defaults(renderer, tuple(zoom))  # as render_sequence draws the frames
    try:
        schedule = level_schedule(renderer, height, count, rotate, zoom)
    finally:
        for actor, prop in zip(renderer.actors, saved):
            actor.property = prop
    after = []  # each frame's level per actor (None for a hidden one), as animate --json says
    for saved in schedule[1:]:
        it = iter(saved)
        after.append([next(it)[1] if a.visible else None for a in renderer.actors])
    path = (count, rotate, tuple(zoom))
    pieces = chunks(count, 2 * getattr(pool, "workers", 2))  # two runs per worker balance the load
    tasks = [(input_path, options, path, idx, [schedule[k] for k in idx]) for idx in pieces]
    images = [None] * count
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=count, desc="frames", unit="frame", leave=False)
    try:
        for _, result in pool.run(render_frames, tasks):
            if result["status"] != "done":
                raise PystippleError(f"{input_path}: {result['message']}")
            for k, image in zip(result["frames"], result["images"]):
                images[k] = image
            if bar is not None:
                bar.update(len(result["frames"]))
    finally:
        if bar is not None:
            bar.close()
    return images, after
