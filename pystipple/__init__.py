"""pystipple: frame-coherent stippling of medical surfaces, rendered offscreen.

The pipeline: source (mesh file, arrays, label volume) -> filters -> mapper
-> actor -> renderer -> window.  Names below load on first use, so
``import pystipple`` neither imports OpenGL nor picks a GL platform.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_EXPORTS = {
    "Mesh": "geometry.mesh", "read_mesh": "geometry.mesh_files", "as_mesh": "geometry.mesh_files",
    "ToneTexture": "texture.tone_texture", "default_texture": "texture.tone_texture",
    "Camera": "render.camera", "Light": "render.lighting", "Material": "render.lighting",
    "CubeLevels": "render.cube_size", "StippleMapper": "render.mapper", "Actor": "render.actor",
    "Property": "render.property", "Renderer": "render.renderer",
    "OffscreenWindow": "render.gl.window", "StippleProgram": "render.gl.stipple_program",
    "create_context": "render.gl.context", "write_image": "output.images",
    "RenderOptions": "scene.options", "build_renderer": "scene.pipeline",
    "Label": "output.labels", "label_layout": "output.labels", "label_data": "output.labels",
}

__all__ = sorted(_EXPORTS)

if TYPE_CHECKING:  # what type checkers and editors see; at run time names load on first use
    from .geometry.mesh import Mesh
    from .geometry.mesh_files import as_mesh, read_mesh
    from .output.images import write_image
    from .output.labels import Label, label_data, label_layout
    from .render.actor import Actor
    from .render.camera import Camera
    from .render.cube_size import CubeLevels
    from .render.gl.context import create_context
    from .render.gl.stipple_program import StippleProgram
    from .render.gl.window import OffscreenWindow
    from .render.lighting import Light, Material
    from .render.mapper import StippleMapper
    from .render.property import Property
    from .render.renderer import Renderer
    from .scene.options import RenderOptions
    from .scene.pipeline import build_renderer
    from .texture.tone_texture import ToneTexture, default_texture


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'pystipple' has no attribute {name!r}")
