"""Raster outputs through Pillow: the file name's extension names the format (GL-free).

Which extensions name which format is ``files.formats.OUTPUT_FORMATS``; this
module only knows how Pillow writes each one.  ``check_image_output``
refuses a name it cannot write before any work is done; ``write_image``
writes an (H, W, 3 or 4) uint8 array in that format, all or nothing.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..files.atomic import atomic_output, check_output_path
from ..files.formats import output_format

# Registry format name -> (Pillow format, save options).  Lossless where the format
# allows: single-pixel dots must survive; JPEG is lossy by definition, so at high quality.
PILLOW: dict[str, tuple[str, dict[str, Any]]] = {
    "PNG": ("PNG", {}),
    "JPEG": ("JPEG", {"quality": 95, "subsampling": 0}),
    "TIFF": ("TIFF", {"compression": "tiff_deflate"}),
    "WebP": ("WEBP", {"lossless": True}),
    "BMP": ("BMP", {}),
    "GIF animation": ("GIF", {"optimize": False}),
    "WebP animation": ("WEBP", {"lossless": True}),
    "APNG animation": ("PNG", {}),
}
STILL_KINDS = ("streamed image", "image")


def pillow_format(path: str | os.PathLike[str],
                  kinds: tuple[str, ...] = STILL_KINDS) -> tuple[str, dict[str, Any]]:
    """(Pillow format, save options) of the format ``path``'s extension names among
    ``kinds``; a one-line error if none can be written, or this Pillow cannot."""
    from PIL import Image, features  # start-up: PIL only when used

    fmt = output_format(path, kinds)
    if fmt.name not in PILLOW:
        raise InputError(f"{fmt.name} is not written from an image array", path)
    name, options = PILLOW[fmt.name]
    Image.init()
    if name not in Image.SAVE or (name == "WEBP" and not features.check("webp")):
        raise InputError(f"this Pillow build cannot write {name} ({Path(path).suffix}); "
                         "use .png", path)
    return name, options


def check_image_output(path: str | os.PathLike[str], kinds: tuple[str, ...] = STILL_KINDS) -> Path:
    """Validate an image output before rendering: a writable place, a known format."""
    checked: Path = check_output_path(path)
    fmt = output_format(checked, kinds + ("vector",))
    if fmt.kind != "vector":
        pillow_format(checked, kinds)
    return checked


def _rgb(image: npt.ArrayLike) -> np.ndarray:
    array = np.asarray(image)
    if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] not in (3, 4):
        raise ValueError(f"expected an (H, W, 3 or 4) uint8 image, got {array.dtype} "
                         f"{array.shape}")
    return np.ascontiguousarray(array[..., :3])


def write_image(path: str | os.PathLike[str], image: npt.ArrayLike) -> Path:
    """Write an RGB(A) uint8 image as RGB in the format the name says, atomically.

    Parameters
    ----------
    path : str or path
        ``.png``, ``.jpg``/``.jpeg``, ``.tif``/``.tiff``, ``.webp`` (lossless) or ``.bmp``;
        nothing is left behind when writing fails.
    image : array-like, shape (H, W, 3) or (H, W, 4), uint8
        Top row first (what ``OffscreenWindow.render`` and ``pystipple.render`` return);
        alpha is dropped.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> import pystipple as ps
    >>> image = np.zeros((16, 24, 4), dtype=np.uint8)
    >>> written = ps.write_image(Path(tempfile.mkdtemp()) / "black.png", image)
    >>> written.suffix, written.stat().st_size > 0
    ('.png', True)
    """
    from PIL import Image  # start-up: PIL only when used

    path = Path(path)
    name, options = pillow_format(path)
    with atomic_output(path) as tmp:
        Image.fromarray(_rgb(image)).save(tmp, format=name, **options)
    return path


def write_animated_image(path: str | os.PathLike[str], images: Iterable[npt.ArrayLike],
                         fps: float = 15.0) -> Path:
    """Write frames as an animated GIF, WebP or PNG (APNG) as the name says, atomically.

    Pillow stores identical consecutive frames once, with their durations
    added, so the timing holds even where the frame count shrinks.
    """
    from PIL import Image  # start-up: PIL only when used

    path = Path(path)
    name, options = pillow_format(path, ("animation",))
    frames = [Image.fromarray(_rgb(im)) for im in images]
    if not frames:
        raise InputError("no frames to write", path)
    if name == "GIF":
        frames = [f.convert("P", palette=Image.Palette.ADAPTIVE, colors=256) for f in frames]
    with atomic_output(path) as tmp:
        frames[0].save(tmp, format=name, save_all=True, append_images=frames[1:],
                       duration=max(1, round(1000 / fps)), loop=0, **options)
    return path
