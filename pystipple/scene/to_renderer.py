"""Turn a built Scene into a Renderer: one actor per visible structure, camera and light."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..render.level_service import LevelService
    from ..texture.tone_texture import ToneTexture
    from .options import CameraOptions
    from ..render.camera import Camera
    from ..render.renderer import Renderer
    from .model import CameraSettings, Scene


def scene_to_renderer(scene: Scene, texture: ToneTexture | None = None,
                      levels: LevelService | None = None,
                      camera: CameraOptions | None = None, hidden: bool = False) -> Renderer:
    """A ``Renderer`` for ``scene`` (after ``build_scene``): one actor per visible
    structure (with ``hidden``, per built structure, the hidden ones hidden), the tone
    ``texture`` (None: the shipped one), the ``levels`` service, and the scene's camera
    turned by ``camera`` once placed."""
    # start-up: on the path of every command
    from ..render.actor import Actor
    from ..render.lighting import Light
    from ..render.mapper import StippleMapper
    from ..render.renderer import Renderer

    renderer = Renderer(background=tuple(scene.background), texture=texture, levels=levels)
    renderer.title = scene.title or Path(scene.path).stem
    renderer.labels = scene.labels
    for s in scene.built:
        if s.visible or (hidden and s.mesh is not None):
            assert s.mesh is not None  # every visible structure is built
            mapper = StippleMapper(s.mesh, prepared=s.prepared, terms=s.terms)  # kept, if any
            actor = renderer.add_actor(Actor(mapper, s.property, s.name))
            actor.caption, actor.role = s.spec.label_text, s.role
            actor.visible = s.visible
    place_camera(renderer.camera, scene.camera, scene.bounds())
    renderer.light = Light(direction=scene.light.direction)  # Light makes it a tuple
    if camera is not None:
        camera.turn(renderer.camera)
    return renderer


def place_camera(cam: Camera, c: CameraSettings, bounds: np.ndarray) -> Camera:
    """Set ``cam`` from the scene's CameraSettings ``c``: fitted to ``c.fit`` (or
    ``bounds``, the visible structures' box), turned, zoomed, then panned."""
    if c.fit is not None:
        bounds = np.asarray(c.fit, dtype=np.float64)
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
    if any(c.pan):  # along the image's right and up, in world units
        right = np.cross(cam.direction_of_projection, cam.view_up)
        shift = c.pan[0] * right / np.linalg.norm(right) + c.pan[1] * cam.view_up
        cam.position = cam.position + shift
        cam.focal_point = cam.focal_point + shift
    cam.reset_clipping_range(bounds)
    return cam
