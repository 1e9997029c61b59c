"""pystipple: frame-coherent stippling of medical surfaces, rendered offscreen.

The pipeline: source (mesh file, arrays, label volume) -> filters -> mapper
-> actor -> renderer -> window.  Names below load on first use, so
``import pystipple`` neither imports OpenGL nor picks a GL platform.
"""

__version__ = "0.1.0"

_EXPORTS = {
    "Mesh": "geometry.mesh", "read_mesh": "geometry.mesh_files", "as_mesh": "geometry.mesh_files",
    "ToneTexture": "texture.tone_texture", "default_texture": "texture.tone_texture",
    "Camera": "render.camera", "Light": "render.lighting", "Material": "render.lighting",
    "CubeLevels": "render.cube_size", "StippleMapper": "render.mapper", "Actor": "render.actor",
    "Property": "render.actor", "Renderer": "render.renderer",
    "OffscreenWindow": "render.gl.window", "StippleProgram": "render.gl.stipple_program",
    "create_context": "render.gl.context", "write_image": "output.images",
    "RenderOptions": "scene.options", "build_renderer": "scene.pipeline",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'pystipple' has no attribute {name!r}")
