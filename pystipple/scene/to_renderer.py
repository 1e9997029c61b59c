"""Turn a built Scene into a Renderer: one actor per visible structure, camera and light."""

from pathlib import Path

import numpy as np


def scene_to_renderer(scene):
    """A ``Renderer`` for ``scene`` (after ``build_scene``); the GL modules load only here."""
    from ..render.actor import Actor
    from ..render.lighting import Light
    from ..render.renderer import Renderer

    renderer = Renderer(background=tuple(scene.background))
    renderer.title = scene.title or Path(scene.path).stem
    for s in scene.built:
        if s.visible:
            renderer.add_actor(Actor(s.mesh, s.property, s.name))
    c, cam = scene.camera, renderer.camera
    bounds = scene.bounds()
    center = 0.5 * (bounds[0] + bounds[1])
    cam.focal_point = center
    cam.position = center - np.asarray(c.direction)  # the loader made direction and up orthonormal
    cam.view_up = np.asarray(c.view_up)
    cam.view_angle = c.view_angle
    cam.orthographic = c.orthographic
    cam.reset(bounds)
    cam.azimuth(c.azimuth)
    cam.elevation(c.elevation)
    cam.zoom(c.zoom)
    cam.reset_clipping_range(bounds)
    renderer.light = Light(direction=tuple(scene.light.direction))
    return renderer
