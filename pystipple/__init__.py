"""pystipple: frame-coherent stippling of medical surfaces, rendered offscreen.

One call draws an input: ``pystipple.render("kidney.stl", size=512, output="kidney.png")``
returns the picture as an (H, W, 3) uint8 array and writes the file.  Underneath, the
pipeline reads like VTK's: source (mesh file, arrays, label volume, scene) -> mapper ->
actor -> renderer -> window.  Names below load on first use, so ``import pystipple``
neither imports OpenGL nor picks a GL platform.
"""

from __future__ import annotations

import importlib
import inspect
import sys
import types
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0.dev0"

_EXPORTS = {
    "Mesh": "geometry.mesh", "read_mesh": "geometry.mesh_files", "as_mesh": "geometry.mesh_files",
    "ToneTexture": "texture.tone_texture", "default_texture": "texture.tone_texture",
    "Camera": "render.camera", "Light": "render.lighting", "Material": "render.lighting",
    "CubeLevels": "render.cube_size", "StippleMapper": "render.mapper", "Actor": "render.actor",
    "Property": "render.property", "Renderer": "render.renderer", "Lines": "render.lines",
    "Tone": "render.tone",
    "OffscreenWindow": "render.gl.window", "StippleProgram": "render.gl.stipple_program",
    "create_context": "render.gl.context", "write_image": "output.images",
    "RenderOptions": "scene.options", "build_renderer": "scene.pipeline",
    "Scene": "scene.model", "Structure": "scene.model", "load_scene": "scene.loader",
    "render": "output.picture",
    "example_mesh": "scene.examples",
    "Label": "render.labels.placement", "label_layout": "output.labels", "label_data": "output.labels",
}

__all__ = sorted(_EXPORTS)

if TYPE_CHECKING:  # what type checkers and editors see; at run time names load on first use
    from .geometry.mesh import Mesh
    from .geometry.mesh_files import as_mesh, read_mesh
    from .output.images import write_image
    from .output.labels import label_data, label_layout
    from .output.picture import render
    from .render.actor import Actor
    from .render.camera import Camera
    from .render.labels.placement import Label
    from .render.cube_size import CubeLevels
    from .render.gl.context import create_context
    from .render.gl.stipple_program import StippleProgram
    from .render.gl.window import OffscreenWindow
    from .render.lighting import Light, Material
    from .render.lines import Lines
    from .render.mapper import StippleMapper
    from .render.property import Property
    from .render.renderer import Renderer
    from .render.tone import Tone
    from .scene.loader import load_scene
    from .scene.model import Scene, Structure
    from .scene.examples import example_mesh
    from .scene.options import RenderOptions
    from .scene.pipeline import build_renderer
    from .texture.tone_texture import ToneTexture, default_texture


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'pystipple' has no attribute {name!r}")


class _RenderCall:
    """``pystipple.render``: the one call (``output.picture.render``) that is also the
    ``pystipple.render`` package.

    The package front's name ``render`` is taken twice: by the one call and by the
    subpackage of the render model, which Python sets on this module whenever one of its
    modules loads.  This object answers both: calling it renders, and its attributes are
    the subpackage's (``pystipple.render.camera``), so dotted names still resolve.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return _one_call()(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:
        return getattr(importlib.import_module(".render", __name__), name)

    def __setattr__(self, name: str, value: Any) -> None:  # e.g. a test's monkeypatch
        setattr(importlib.import_module(".render", __name__), name, value)

    def __delattr__(self, name: str) -> None:
        delattr(importlib.import_module(".render", __name__), name)

    def __dir__(self) -> list[str]:
        return dir(importlib.import_module(".render", __name__))

    def __repr__(self) -> str:
        return "<pystipple.render: the one call, and the render package>"

    @property
    def __doc__(self) -> str | None:  # type: ignore[override]
        return _one_call().__doc__

    @property
    def __signature__(self) -> Any:
        return inspect.signature(_one_call())

    @property
    def __wrapped__(self) -> Any:  # doctest, inspect and help find the function's own text
        return _one_call()


def _one_call() -> Any:
    return importlib.import_module(".output.picture", __name__).render


_RENDER = _RenderCall()


class _Front(types.ModuleType):
    """This module's class: ``render`` always reads as the one call."""

    @property
    def render(self) -> _RenderCall:
        return _RENDER

    @render.setter
    def render(self, package: types.ModuleType) -> None:
        pass  # the import system recording the subpackage: _RenderCall reaches it by name


sys.modules[__name__].__class__ = _Front
