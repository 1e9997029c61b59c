"""pystipple: frame-coherent stippling of medical surfaces, rendered offscreen.

The pipeline: source (mesh file, arrays, label volume) -> filters -> mapper
-> actor -> renderer -> window.  Names below load on first use, so
``import pystipple`` neither imports OpenGL nor picks a GL platform.
"""

__version__ = "0.1.0"

_EXPORTS = {
    "Mesh": "mesh", "read_mesh": "mesh_source", "as_mesh": "mesh_source",
    "ToneTexture": "tone_texture", "default_texture": "tone_texture",
    "Camera": "camera", "Light": "lighting", "Material": "lighting",
    "CubeLevels": "cube_size", "StippleMapper": "mapper", "Actor": "actor", "Property": "actor",
    "Renderer": "renderer", "OffscreenWindow": "window", "StippleProgram": "stipple_program",
    "create_context": "gl_context",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'pystipple' has no attribute {name!r}")
