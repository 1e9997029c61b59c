"""pyvista in one call: ``render(mesh_or_multiblock, **options)`` returns the stippled image.

    import pyvista as pv
    from pystipple.pyvista import render
    render(pv.Sphere(), style="stipple", width=320)   # shows itself in Jupyter

The result is a NumPy array (H, W, 4) of uint8, top row first, that
Jupyter displays as a PNG.  A ``MultiBlock`` gives one structure per
(nested) block; ``properties`` styles blocks by name.  ``import pyvista``
here is pyvista itself (imports are absolute).
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .errors import InputError
from .extras import require

FEATURE = "pystipple.pyvista"

if TYPE_CHECKING:
    from .render.camera import Camera
    from .render.lighting import Light
    from .render.property import Property
    from .texture.tone_texture import ToneTexture


class StippleImage(np.ndarray):
    """An (H, W, 4) uint8 image that shows itself in Jupyter and saves itself as PNG."""

    def __new__(cls, pixels: npt.ArrayLike) -> StippleImage:
        return np.asarray(pixels, dtype=np.uint8).view(cls)

    def __array_wrap__(self, array: Any, context: Any = None,
                       return_scalar: bool = False) -> Any:
        # Arithmetic and reductions give plain arrays (or scalars); slices stay images.
        result = np.asarray(array).view(np.ndarray)
        return result[()] if return_scalar else result

    def png_bytes(self) -> bytes:
        from PIL import Image  # start-up: PIL only when used

        pixels = np.ascontiguousarray(np.asarray(self))
        buffer = io.BytesIO()
        Image.fromarray(pixels).save(buffer, format="PNG")
        return buffer.getvalue()

    def _repr_png_(self) -> bytes | None:
        # Slices and reductions stay StippleImage; only pictures show as one.
        if self.dtype != np.uint8 or not (self.ndim == 2 or (self.ndim == 3 and self.shape[2] in (3, 4))):
            return None
        return self.png_bytes()

    def save(self, path: str | os.PathLike[str]) -> str | os.PathLike[str]:
        """Write the image as PNG (the name must end in .png), atomically."""
        from .files.atomic import atomic_output

        if Path(path).suffix.lower() != ".png":
            raise InputError("only PNG is written; use a name ending in .png", path)
        data = self.png_bytes()
        with atomic_output(path) as tmp:
            Path(tmp).write_bytes(data)
        return path


def blocks(data: Any, name: str = "mesh") -> list[tuple[str, Any]]:
    """(name, data set) for every leaf of a MultiBlock (nested ones too), or ``[(name, data)]``."""
    if isinstance(data, (list, tuple)):
        return [item for index, part in enumerate(data) for item in blocks(part, f"{name}{index}")]
    if callable(getattr(data, "IsA", None)) and data.IsA("vtkMultiBlockDataSet"):
        found: list[tuple[str, Any]] = []
        for index in range(data.GetNumberOfBlocks()):
            block = data.GetBlock(index)
            if block is None:
                continue
            meta = data.GetMetaData(index) if data.HasMetaData(index) else None
            key = meta.Get(data.NAME()) if meta is not None and meta.Has(data.NAME()) else None
            found += blocks(block, key or f"block{index}")
        return found
    return [(name, data)]


def camera_from_position(position: Sequence[Sequence[float]], view_angle: float = 30.0) -> Camera:
    """A pystipple Camera from pyvista's ``camera_position`` [position, focal point, view-up]."""
    from .render.camera import Camera

    try:
        eye, focus, up = (tuple(float(c) for c in v) for v in position)
        if not len(eye) == len(focus) == len(up) == 3:
            raise ValueError
    except (TypeError, ValueError):
        raise InputError("expected [position, focal point, view-up], three (x, y, z) each",
                         "render", "camera") from None
    return Camera(position=eye, focal_point=focus, view_up=up, view_angle=view_angle)


def render(mesh: Any, width: int = 256, height: int | None = None, camera: Any = None,
           background: Sequence[float] = (1.0, 1.0, 1.0), property: Property | None = None,
           properties: Mapping[str, Property | dict[str, Any]] | None = None,
           light: Light | None = None, texture: ToneTexture | None = None,
           **property_fields: Any) -> StippleImage:
    """Render a pyvista/VTK data set, a MultiBlock or a list of them; returns a StippleImage.

    ``camera``: a pyvista/VTK camera (``plotter.camera``), pyvista's
    ``camera_position`` ([position, focal point, view-up]), a pystipple
    Camera, or None (fit the meshes, looking along -z).  ``property`` (a
    pystipple Property) or property fields (``style="shade"``,
    ``color=(1, 0, 0)``, ...) apply to every block; ``properties`` maps
    block names to a Property or a dict of fields for that block.
    """
    require("vtkmodules.vtkCommonDataModel", FEATURE)
    from .geometry.vtk_mesh import is_vtk_object, triangle_surface
    from .render.camera import Camera
    from .render.gl.context import preserve_current_context
    from .render.property import Property
    from .vtk import StippleImageFilter

    if property is not None and property_fields:
        raise TypeError("give either a Property or property fields, not both")
    base = property if property is not None else Property(**property_fields)
    parts = blocks(mesh)
    if not parts:
        raise InputError("the MultiBlock holds no data sets", "render", "mesh")
    properties = dict(properties or {})
    unknown = set(properties) - {name for name, _ in parts}
    if unknown:
        raise InputError(f"no block named {', '.join(sorted(map(repr, unknown)))}; blocks: "
                         f"{', '.join(repr(name) for name, _ in parts)}", "render", "properties")
    stipple = StippleImageFilter(width, width if height is None else height)
    for port, (name, data) in enumerate(parts):
        if not is_vtk_object(data):
            raise InputError(f"expected a pyvista or VTK data set, got {type(data).__name__}",
                             "render", f"block {name!r}")
        stipple.SetInputData(port, triangle_surface(data, f"block {name!r}"))
        chosen = properties.get(name, base)
        if isinstance(chosen, dict):
            chosen = base.replace(**chosen)
        stipple.SetProperty(port, chosen)
    if camera is not None and not isinstance(camera, Camera) and not is_vtk_object(camera):
        camera = camera_from_position(camera)
    stipple.SetCamera(camera)
    stipple.SetBackground(*background)
    if light is not None:
        stipple.SetLight(light)
    if texture is not None:
        stipple.SetTexture(texture)
    with preserve_current_context():
        try:
            pixels = stipple.render([stipple.GetInputDataObject(port, 0)
                                     for port in range(len(parts))])
        finally:
            stipple.ReleaseGraphicsResources()
    return StippleImage(pixels)
