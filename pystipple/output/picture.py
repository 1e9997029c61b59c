"""One call from an input to a picture: ``pystipple.render``.

It takes the command line's road (``scene.pipeline.build_renderer``, then
``output.write.render_to_file`` when a file is asked for), so a picture made here
equals ``pystipple render``'s with the same options, byte for byte.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import InputError
from ..geometry.mesh import Mesh
from ..geometry.mesh_files import as_mesh
from ..render.camera import VIEWS, Camera
from ..render.gl.tiled import DEFAULT_TILE
from ..render.lines import Lines
from ..render.tone import Tone
from ..scene.model import Scene
from ..scene.options import OPTION_NAMES, PARSERS, RenderOptions
from ..scene.pipeline import build_renderer
from ..suggestions import did_you_mean
from .metadata import describe
from .print_size import PrintLayout
from .write import render_image, render_to_file

SOURCE = "render"
# set by render's own keywords, not by **options
_OWN = ("size", "progress")
# turn the fitted camera; a given Camera is used as it is
_TURNS = ("azimuth", "elevation", "zoom")


def render(input: str | os.PathLike[str] | Mesh | Scene | Any, *,
           size: int | Sequence[int] = 512, camera: Camera | str | None = None,
           output: str | os.PathLike[str] | None = None, tile: int = DEFAULT_TILE,
           **options: Any) -> np.ndarray:
    """Draw ``input`` offscreen and return the picture; write it too when given ``output``.

    Parameters
    ----------
    input : str, path, Mesh, Scene or mesh-like
        A mesh file (STL, PLY, OBJ, OFF), a scene file (``.toml``) or a segmentation (a
        label map or a mask folder), a ``Mesh``, a built ``Scene``, or anything
        ``as_mesh`` takes (a ``trimesh.Trimesh``, a ``(vertices, faces)`` pair of arrays of
        shapes (V, 3) and (F, 3), a VTK or pyvista data set).
    size : int or (int, int), optional
        The picture's width and height in pixels (one number: a square); default 512.
    camera : Camera or str, optional
        A ``Camera`` to look through (copied; it is used as given, so ``azimuth``,
        ``elevation`` and ``zoom`` may not be given with it), or a named view
        (``"anterior"``, ``"posterior"``, ``"left"``, ``"right"``, ``"superior"``,
        ``"inferior"``, radiological) fitted to the input.  Default: the input's own
        (a scene's camera; the anterior view for a mesh).
    output : str or path, optional
        A file to write as well; its extension names the format (``.png``, ``.svg``,
        ``.pdf``, ``.jpg``, ``.tif``, ``.webp``, ``.bmp``).  Written atomically.
    tile : int, optional
        Side in pixels of the tiles the picture is drawn in (bounds the GL memory).
    **options
        The command line's render options (see ``RenderOptions``): ``style``
        (``"stipple"``, ``"color-stipple"``, ``"shade"``), ``color`` (RGB in [0, 1]) and
        ``opacity`` (in [0, 1]) of a bare mesh, ``texture`` (a tone texture image file),
        ``texture_screen_size`` (pixels), ``cube_size`` (world units, mm for scenes),
        ``hit``, ``dots``, ``lines`` (a ``Lines``, line kinds such as
        ``("silhouette", "crease")`` or ``"silhouette,crease"``, or ``"none"``),
        ``crease_angle`` (degrees), ``line_width`` (pixels), ``line_color``, ``tone`` (a
        ``Tone``, ``"ao,curvature=0.3"``, or ``False`` for none), ``lod`` (pixels,
        ``"off"`` or ``"auto"``), ``azimuth`` and ``elevation`` (degrees), ``zoom``
        (a factor), ``ortho`` (bool), ``platform`` (``"osmesa"`` or ``"egl"``).

    Returns
    -------
    numpy.ndarray
        The picture, shape (height, width, 3), dtype uint8, RGB, top row first: the pixels
        a PNG ``output`` holds.

    Raises
    ------
    pystipple.errors.InputError
        An unknown option, a value out of range, or an input that cannot be read; the
        message names the file or option and the field.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> ball = trimesh.creation.icosphere(subdivisions=2)
    >>> image = ps.render(ball, size=(48, 32), style="color-stipple", color=(0.8, 0.5, 0.4))
    >>> image.shape, image.dtype.name
    ((32, 48, 3), 'uint8')
    >>> bool((image < 128).any())  # dots
    True
    """
    width, height = _size(size)
    if camera is not None and any(name in options for name in _TURNS):
        raise InputError("give a Camera, or azimuth, elevation and zoom to turn the fitted one, "
                         "not both", SOURCE, "camera")
    settings = RenderOptions(size=(width, height), progress=False, **_options(options))
    if not isinstance(input, (str, os.PathLike, Mesh, Scene)):
        input = as_mesh(input)  # arrays, trimesh, VTK: a Mesh, which the pipeline takes
    renderer, _ = build_renderer(input, settings)
    if isinstance(camera, Camera):
        renderer.camera = copy.deepcopy(camera)
    elif camera is not None:
        if camera not in VIEWS:
            raise InputError(f"unknown view {camera!r}; use a Camera or one of "
                             f"{', '.join(VIEWS)}", SOURCE, "camera")
        renderer.camera.look_from(camera)
        renderer.reset_camera()
    layout = PrintLayout(width, height)
    if output is None:
        return render_image(renderer, layout, tile, settings.platform)
    done = render_to_file(renderer, output, layout, tile, metadata=describe(
        renderer.title, "pystipple.render"), platform=settings.platform, keep_image=True)
    image: np.ndarray = done["image"]
    return image


def _size(size: int | Sequence[int]) -> tuple[int, int]:
    values = [size] if isinstance(size, int) else list(size)
    if len(values) not in (1, 2) or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in values):
        raise InputError(f"expected a positive number of pixels or (width, height), got "
                         f"{size!r}", SOURCE, "size")
    return (values[0], values[-1])


def _options(given: dict[str, Any]) -> dict[str, Any]:
    """``**options`` as RenderOptions fields: names checked, text parsed as the command line
    parses it, a Lines spelled as its kinds, width, colour and crease angle."""
    out: dict[str, Any] = {}
    for name, value in given.items():
        if name not in OPTION_NAMES or name in _OWN:
            known = [n for n in OPTION_NAMES if n not in _OWN]
            raise InputError(f"unknown option{did_you_mean(name, known)}; known: "
                             f"{', '.join(known)}", SOURCE, name)
        if name == "lines" and isinstance(value, Lines):
            out.update(lines=value.kinds, line_width=value.width, line_color=value.color)
            if value.crease_angle is not None:
                out["crease_angle"] = value.crease_angle
            continue
        if name == "tone" and isinstance(value, dict):
            value = Tone.of(value) or False
        elif isinstance(value, str) and name in PARSERS and PARSERS[name] is not str:
            try:
                value = PARSERS[name](value)
            except ValueError as exc:
                raise InputError(str(exc), SOURCE, name) from None
        out[name] = value
    return out
