"""Image outputs: the file name's extension names the format (GL-free, Pillow only).

``image_format(path)`` refuses an extension it cannot write before any work
is done; ``write_image`` writes an (H, W, 3 or 4) uint8 array in that
format, all or nothing.  Raster formats are Pillow's; the list is the one
place to add others (vector output would register its own writer here).
"""

from pathlib import Path

import numpy as np

from ..files.atomic import atomic_output, check_output_path
from ..errors import InputError

# extension -> (Pillow format name, save options).  Lossless where the format allows:
# single-pixel dots must survive; JPEG is lossy by definition, so at high quality.
STILL_FORMATS = {
    ".png": ("PNG", {}),
    ".jpg": ("JPEG", {"quality": 95, "subsampling": 0}),
    ".jpeg": ("JPEG", {"quality": 95, "subsampling": 0}),
    ".tif": ("TIFF", {"compression": "tiff_deflate"}),
    ".tiff": ("TIFF", {"compression": "tiff_deflate"}),
    ".webp": ("WEBP", {"lossless": True}),
    ".bmp": ("BMP", {}),
}
# Animated raster formats (a frame folder and MP4 are handled by analysis.animation).
ANIMATION_FORMATS = {
    ".gif": ("GIF", {"optimize": False}),
    ".webp": ("WEBP", {"lossless": True}),
    ".png": ("PNG", {}),  # APNG
}


def _suffix_list(formats):
    return ", ".join(formats)


def image_format(path, formats=None, what="image", also=()):
    """The Pillow format ``path``'s extension names; a one-line error if none can be written.

    ``also``: extensions the caller writes itself (vector output), named in the error too.
    """
    formats = STILL_FORMATS if formats is None else formats
    path = Path(path)
    suffix = path.suffix.lower()
    known = _suffix_list(list(formats) + list(also))
    if not suffix:
        raise InputError(f"no file extension to tell the {what} format; use one of {known}", path)
    if suffix not in formats:
        raise InputError(f"unsupported {what} format {path.suffix!r}; use one of {known}", path)
    name = formats[suffix][0]
    from PIL import Image, features

    Image.init()
    if name not in Image.SAVE or (name == "WEBP" and not features.check("webp")):
        raise InputError(f"this Pillow build cannot write {name} ({path.suffix}); use .png",
                         path)
    return name


def check_image_output(path, also=()):
    """Validate an image output before rendering: writable place, known format."""
    path = check_output_path(path)
    image_format(path, also=also)
    return path


def _rgb(image):
    array = np.asarray(image)
    if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] not in (3, 4):
        raise ValueError(f"expected an (H, W, 3 or 4) uint8 image, got {array.dtype} "
                         f"{array.shape}")
    return np.ascontiguousarray(array[..., :3])


def write_image(path, image):
    """Write an RGB(A) uint8 image as RGB in the format the name says, atomically."""
    from PIL import Image

    path = Path(path)
    name = image_format(path)
    options = STILL_FORMATS[path.suffix.lower()][1]
    with atomic_output(path) as tmp:
        Image.fromarray(_rgb(image)).save(tmp, format=name, **options)
    return path


def write_animated_image(path, images, fps=15.0):
    """Write frames as an animated GIF, WebP or PNG (APNG) as the name says, atomically.

    Pillow stores identical consecutive frames once, with their durations
    added, so the timing holds even where the frame count shrinks.
    """
    from PIL import Image

    path = Path(path)
    name = image_format(path, ANIMATION_FORMATS, "animation")
    frames = [Image.fromarray(_rgb(im)) for im in images]
    if not frames:
        raise InputError("no frames to write", path)
    if name == "GIF":
        frames = [f.convert("P", palette=Image.Palette.ADAPTIVE, colors=256) for f in frames]
    options = dict(ANIMATION_FORMATS[path.suffix.lower()][1])
    with atomic_output(path) as tmp:
        frames[0].save(tmp, format=name, save_all=True, append_images=frames[1:],
                       duration=max(1, round(1000 / fps)), loop=0, **options)
    return path
