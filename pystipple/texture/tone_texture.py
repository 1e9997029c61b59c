"""The tone texture: one grey-level image encoding every tone and every scale.

Encoding (paper section 4.3.1): a fragment is black where the texel's grey
value ``g`` reaches the reflected intensity ``I`` (``g >= I``).  Texel level
``l`` (1 = brightest dark tone, ``tones - 1`` = darkest) is stored as
``g = (tones - l) / tones``; texels that never turn black are 0.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..files.atomic import atomic_output

if TYPE_CHECKING:
    from PIL.Image import Image

NEVER = np.iinfo(np.int32).max
_serial = itertools.count(1)


def level_to_grey(levels: npt.ArrayLike, tones: int) -> np.ndarray:
    """uint8 grey values of a level array (``NEVER`` -> 0)."""
    levels = np.asarray(levels)
    grey = np.zeros(levels.shape, dtype=np.uint8)
    dark = levels < tones
    grey[dark] = np.round(255.0 * (tones - levels[dark]) / tones).astype(np.uint8)
    return grey


def grey_to_level(grey: npt.ArrayLike, tones: int) -> np.ndarray:
    grey = np.asarray(grey)
    levels = np.full(grey.shape, NEVER, dtype=np.int32)
    dark = grey > 0
    levels[dark] = tones - np.round(grey[dark].astype(np.float64) * tones / 255.0).astype(np.int32)
    return np.clip(levels, 1, NEVER)


@dataclass(frozen=True, eq=False)
class ToneTexture:
    """A square, power-of-two tone texture: tone 0 is white, each darker tone adds dots.

    Parameters
    ----------
    grey : numpy.ndarray, shape (N, N)
        Each texel's tone as a grey value (uint8): 0 for a texel that is never a dot,
        else ``255 * (tones - level) / tones`` for the tone level from which it is one;
        N a power of two >= 2; copied, read-only.
    tones : int, optional
        How many tones, in [2, 255]; default 8.
    name : str, optional
        Where it came from (error messages name it).
    restarts : int, optional
        How many restarts its generator needed (generated textures).

    Examples
    --------
    >>> import numpy as np
    >>> import pystipple as ps
    >>> texture = ps.ToneTexture(np.zeros((4, 4), dtype=np.uint8), tones=2, name="blank")
    >>> texture.size, texture.tones
    (4, 2)
    """

    grey: np.ndarray
    tones: int = 8
    name: str = "texture"
    restarts: int = 0  # how many restarts its generator needed (generated textures)
    # Names this content in a context's resources: uploaded once, never re-hashed.
    uid: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        g = np.asarray(self.grey)
        if g.ndim != 2 or g.shape[0] != g.shape[1]:
            raise InputError(f"a tone texture must be square, got {g.shape[1]}x{g.shape[0]}",
                             self.name, "size")
        n = g.shape[0]
        if n < 2 or n & (n - 1):
            raise InputError(f"the size must be a power of two, got {n}", self.name, "size")
        if not 2 <= int(self.tones) <= 255:
            raise InputError(f"tones must lie in [2, 255], got {self.tones}", self.name, "tones")
        grey = np.array(g, dtype=np.uint8)  # a private copy, read-only from here on
        grey.flags.writeable = False
        object.__setattr__(self, "grey", grey)
        object.__setattr__(self, "tones", int(self.tones))
        object.__setattr__(self, "uid", next(_serial))

    @property
    def size(self) -> int:
        return self.grey.shape[0]

    @property
    def levels(self) -> np.ndarray:
        return grey_to_level(self.grey, self.tones)

    def blank(self) -> ToneTexture:
        """This texture's size and tones with no dark texel: the paper alone (a vector
        file's underlay).  Made once per texture, so it is uploaded once per context."""
        made = self.__dict__.get("_blank")
        if made is None:
            made = ToneTexture(np.zeros_like(self.grey), self.tones, f"{self.name} (blank)")
            object.__setattr__(self, "_blank", made)
        return made

    @classmethod
    def from_levels(cls, levels: npt.ArrayLike, tones: int, name: str = "texture") -> ToneTexture:
        return cls(level_to_grey(levels, tones), tones, name)

    def coverage(self) -> np.ndarray:
        """Fraction of black texels at each tone 0..tones-1."""
        lv = self.levels
        return np.array([np.count_nonzero(lv <= t) for t in range(self.tones)]) / lv.size

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write a grey PNG with the tone count (lossless; any other name is refused)."""
        from PIL import Image, PngImagePlugin  # start-up: PIL only when used

        check_texture_output(path)
        info = PngImagePlugin.PngInfo()
        info.add_text("pystipple:tones", str(self.tones))
        info.add_text("pystipple:name", self.name)
        with atomic_output(path) as tmp:
            Image.fromarray(self.grey, mode="L").save(tmp, format="PNG", pnginfo=info)
        return Path(path)

    @classmethod
    def load(cls, path: str | os.PathLike[str], tones: int | None = None) -> ToneTexture:
        from PIL import Image, UnidentifiedImageError  # start-up: PIL only when used

        path = Path(path)
        if not path.is_file():
            raise InputError("no such file", path)
        try:
            with Image.open(path) as img:
                img.load()
                text = dict(getattr(img, "text", {}) or {})
                grey = _grey_of(img, path)
        except (UnidentifiedImageError, OSError, SyntaxError) as exc:
            raise InputError(f"cannot read the image: {exc}", path) from None
        if tones is None:
            tones = _tones_of(text, grey, path)
        try:
            texture = cls(grey, tones, name=str(path))
        except InputError as exc:
            raise InputError(exc.reason, path, exc.field) from None
        if not grey.any():
            raise InputError("every grey value is 0, so no texel turns black at any tone: "
                             "nothing would be stippled", path, "grey")
        return texture


def check_texture_output(path: str | os.PathLike[str]) -> str | os.PathLike[str]:
    if Path(path).suffix.lower() != ".png":
        raise InputError(f"a tone texture is written as PNG (lossless, with its tone count); "
                         f"name it .png, not {Path(path).suffix or '(no extension)'!r}", path)
    return path


LOSSY_FORMATS = ("JPEG", "MPO", "JPEG2000")


def _grey_of(img: Image, path: Path) -> np.ndarray:
    """The 8-bit grey encoding of any image Pillow reads, or a one-line refusal.

    16-bit grey is scaled to 8 bits (exact for 8-bit values stored as g * 257,
    PNG's convention, and for g * 256); colour is accepted only when every
    texel is grey (R = G = B), transparency only when every texel is opaque.
    """
    mode = img.mode
    if img.format in LOSSY_FORMATS:
        raise InputError(f"{img.format} is lossy, so the grey values are not the texture's; "
                         "save the texture as PNG", path, "format")
    frames = getattr(img, "n_frames", 1)
    if frames > 1:
        raise InputError(f"the image has {frames} frames; a tone texture is one image",
                         path, "frames")
    if mode in ("1", "L"):
        return np.ascontiguousarray(np.asarray(img.convert("L")), dtype=np.uint8)
    if mode.startswith("I"):  # I;16, I;16B, I;16L, I (32-bit integers)
        return _from_wide(np.asarray(img).astype(np.int64), mode, path)
    if mode == "F":
        raise InputError("floating-point images have no agreed grey range; save the texture "
                         "as an 8- or 16-bit grey PNG", path, "mode")
    if mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
        mode = img.mode
    if mode in ("LA", "La", "PA", "RGBA", "RGBa"):
        alpha = np.asarray(img.getchannel("A"))
        if np.any(alpha != 255):
            raise InputError(f"{np.count_nonzero(alpha != 255)} texels are transparent; a tone "
                             "texture has no alpha", path, "mode")
        if mode in ("LA", "La"):
            return np.ascontiguousarray(np.asarray(img.getchannel("L")), dtype=np.uint8)
    rgb = np.asarray(img.convert("RGB"))
    coloured = (rgb[..., 0] != rgb[..., 1]) | (rgb[..., 0] != rgb[..., 2])
    if coloured.any():
        raise InputError(f"a tone texture must be grey (R = G = B); {np.count_nonzero(coloured)} "
                         f"of {coloured.size} texels are coloured", path, "mode")
    return np.ascontiguousarray(rgb[..., 0], dtype=np.uint8)


def _from_wide(values: np.ndarray, mode: str, path: Path) -> np.ndarray:
    if values.min() < 0 or values.max() > 65535:
        raise InputError(f"grey values {values.min()}..{values.max()} lie outside 16 bits",
                         path, "mode")
    if values.max() <= 255:
        if mode == "I":  # 8-bit data in a 32-bit image
            return values.astype(np.uint8)
        if values.max() > 0:
            raise InputError(f"every 16-bit grey value lies below 256 (largest {values.max()}): "
                             "8-bit values in a 16-bit file? save it as 8-bit grey", path, "mode")
    if np.all(values % 257 == 0):
        return (values // 257).astype(np.uint8)
    if np.all(values % 256 == 0):
        return (values // 256).astype(np.uint8)
    return np.round(values * (255.0 / 65535.0)).astype(np.uint8)


def _tones_of(text: dict[str, str], grey: np.ndarray, path: Path) -> int:
    if "pystipple:tones" in text:
        try:
            return int(text["pystipple:tones"])
        except ValueError:
            raise InputError("the tones field is not an integer", path, "pystipple:tones") from None
    # Without the field, each distinct non-zero grey is one dark tone.
    return max(2, len(np.unique(grey[grey > 0])) + 1)


def bayer_matrix(size: int) -> np.ndarray:
    """Ordered-dither ranks 0..size*size-1; recursive, so exactly self-similar."""
    if size < 1 or size & (size - 1):
        raise InputError(f"the size must be a power of two, got {size}", "bayer", "size")
    m = np.zeros((1, 1), dtype=np.int64)
    while m.shape[0] < size:
        m = np.block([[4 * m, 4 * m + 2], [4 * m + 3, 4 * m + 1]])
    return m


def linear_ramp(tones: int, max_coverage: float = 0.5) -> np.ndarray:
    """Target black coverage per tone: 0 for white, rising linearly to ``max_coverage``."""
    return max_coverage * np.arange(tones) / (tones - 1)


def levels_from_ranks(ranks: np.ndarray, ramp: Sequence[float] | np.ndarray) -> np.ndarray:
    """Give each texel the first tone whose coverage target includes its rank."""
    n = ranks.size
    levels = np.full(ranks.shape, NEVER, dtype=np.int32)
    counts = np.round(np.asarray(ramp) * n).astype(int)
    for tone in range(len(ramp) - 1, 0, -1):
        levels[ranks < counts[tone]] = tone
    return levels


def bayer_texture(size: int = 16, tones: int = 8, max_coverage: float = 0.5) -> ToneTexture:
    ramp = linear_ramp(tones, max_coverage)
    return ToneTexture.from_levels(levels_from_ranks(bayer_matrix(size), ramp), tones,
                                   name=f"bayer-{size}")


DEFAULT_TEXTURE = "tone_16x16.png"


def default_texture() -> ToneTexture:
    """The tone texture shipped with pystipple (a Bayer texture when it has not been made).

    Returns
    -------
    ToneTexture
        16 x 16 texels, 8 tones.

    Examples
    --------
    >>> import pystipple as ps
    >>> texture = ps.default_texture()
    >>> texture.size, texture.tones
    (16, 8)
    """
    ref = resources.files("pystipple.data").joinpath(DEFAULT_TEXTURE)
    if ref.is_file():
        with resources.as_file(ref) as path:
            return ToneTexture.load(path)
    return bayer_texture()
