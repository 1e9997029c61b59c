"""What an output will cost, known before it is drawn: its format's size limit, bytes, seconds.

**Limits.** The largest side of each output format is in ``files.formats``:
PNG is drawn in tiles and streamed, any size; the other raster formats are
written by Pillow from one image in memory, at most 16384 x 16384 pixels
(0.8 GB; WebP stops at its own 16383); animation frames and batch cases are
drawn in one window of at most 16384 x 16384.  SVG has no limit; a PDF page
is at most 14400 x 14400 points (PDF's implementation limit, 200 inches).
A refusal names the format, the limit and the way out.

**Estimate.** A small linear model, calibrated by ``python -m bench.budget``
(renders of spheres of 1280 to 327680 triangles at 64 to 8192 px in every
format, the 64 px run of each subtracted, the coefficients fitted by least
squares; numbers and machine in ``bench/results/budget.json``):

    seconds = pixels x (per pixel of the format: draw, read back, encode)
              + faces x tiles x (per face and tile)          [x passes for SVG/PDF]
              + dots x (per dot)                             [SVG/PDF]
    bytes   = pixels x (the most bytes per pixel measured for the format and style);
              BMP exactly; SVG/PDF: dots x bytes per dot, dots = pixels x density / texel_px^0.75

It covers drawing and writing, not reading the input (done by then).  A
render estimated at over a minute, or at more bytes than its folder has free,
is refused unless the user says ``--yes``.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..files.formats import OUTPUT_FORMATS, output_format

ONE_IMAGE_MAX = 16384  # render.gl.window.MAX_SIZE; also one in-memory image (0.8 GB RGB)
PDF_MAX_PAGE_PT = 14400  # PDF 1.7, Annex C: the largest page, 200 inches
PDF_PX_PER_INCH = 72.0  # output.pdf: one point per pixel when no print size is given
TILE = 2048  # --tile's default
LIMIT_S = 60.0  # "more than about a minute"
TILED = "use .png (drawn in tiles, any size)"
STILL_KINDS = ("streamed image", "image", "vector", "page")
PAGE_SUFFIXES = tuple(x for f in OUTPUT_FORMATS if f.kind == "page" for x in f.suffixes)


@dataclass(frozen=True)
class SizeLimit:
    """The most pixels per side an output takes, why, and what to do instead."""

    format: str
    side: int | None  # None: any size
    why: str = ""
    way_out: str = ""

    def message(self, width: int, height: int) -> str:
        return f"{self.format} {self.why}, not {width} x {height}; {self.way_out}"


def _one_image(n):
    return f"is written from one image in memory, at most {n} x {n} pixels"


def _window(n):
    return f"frames are drawn in one window of at most {n} x {n} pixels"


def size_limit(path, kinds=STILL_KINDS) -> SizeLimit:
    """The size limit of output ``path`` among the output format ``kinds`` (a name without
    a suffix is a folder of animation frames): ``files.formats``' largest side, and why."""
    path = Path(path)
    if "animation" in kinds and not path.suffix:
        return SizeLimit("Animation", ONE_IMAGE_MAX, _window(ONE_IMAGE_MAX),
                         "give a smaller --size")
    fmt = output_format(path, kinds)
    name, side = fmt.name.split(" ")[0], fmt.max_side
    if side is None:
        return SizeLimit(name, None)
    if fmt.kind == "page":
        return SizeLimit(name, side, f"pages draw in one WebGL canvas of at most {side} x "
                         f"{side} pixels", "give a smaller --size")
    if side < ONE_IMAGE_MAX:
        why = f"images are at most {side} x {side} pixels (the format's own limit)"
    else:
        why = _window(side) if fmt.kind == "animation" else _one_image(side)
    way_out = TILED if fmt.kind == "image" else "give a smaller --size" + (
        ", or use .gif" if side < ONE_IMAGE_MAX else "")
    return SizeLimit(name, side, why, way_out)


BATCH_CASE_LIMIT = SizeLimit(
    "a batch case", ONE_IMAGE_MAX, f"is drawn in one window of at most {ONE_IMAGE_MAX} x "
    f"{ONE_IMAGE_MAX} pixels", "render it alone with pystipple render ... -o NAME.png "
    "(drawn in tiles, any size)")


def check_size(path, width: int, height: int, kinds=STILL_KINDS, page_mm=None) -> None:
    """Refuse ``width`` x ``height`` for the output ``path`` if its format cannot take it.

    ``kinds``: still formats (default) or ``("animation",)``; ``page_mm``: the
    printed size of a PDF page (None: 72 pixels per inch).
    """
    path = Path(path)
    limit = size_limit(path, kinds)
    if limit.side is not None and max(width, height) > limit.side:
        raise InputError(limit.message(width, height), path)
    if path.suffix.lower() == ".pdf":
        check_pdf_page(path, width, height, page_mm)


def check_pdf_page(path, width, height, page_mm=None):
    if page_mm is not None:
        points = [72.0 * v / 25.4 for v in page_mm]
    else:
        points = [72.0 * v / PDF_PX_PER_INCH for v in (width, height)]
    if max(points) > PDF_MAX_PAGE_PT + 0.5:
        raise InputError(
            f"a PDF page is at most {PDF_MAX_PAGE_PT} x {PDF_MAX_PAGE_PT} points (200 inches, "
            f"PDF's implementation limit that readers such as Acrobat keep to), this one would be "
            f"{points[0]:.0f} x {points[1]:.0f}; give --dpi or --print-size (at 300 dpi "
            f"{max(width, height)} pixels make {max(width, height) / 300:.0f} inches), or use "
            f".svg", path)


def check_case_size(where, width: int, height: int) -> None:
    """Refuse a batch case larger than one window (``where`` names the case)."""
    if BATCH_CASE_LIMIT.side is not None and max(width, height) > BATCH_CASE_LIMIT.side:
        raise InputError(BATCH_CASE_LIMIT.message(width, height), where, "size")


# The model's coefficients, fitted by python -m bench.budget on a 2-core AMD EPYC running
# other jobs (load 7-9: about twice an idle machine's times, so the estimates lean long;
# the liver scene, with lines, tone and translucent context, costs 1.5-2x a sphere per
# pixel).  Bytes: the most seen per pixel or dot, rounded up.
TILED_S_PER_PIXEL = 8e-8  # tiled, streamed PNG: draw, read back, zlib
S_PER_FACE_DRAW = 1.5e-7  # one face drawn into one tile (or one window)
IMAGE_S_PER_PIXEL = {  # JPEG, TIFF, WebP, BMP: tiles into one array, then Pillow's encoder
    ".jpg": 1.1e-7, ".jpeg": 1.1e-7, ".tif": 1.2e-7, ".tiff": 1.2e-7, ".webp": 1.7e-7,
    ".bmp": 8e-8}
WINDOW_PNG_S_PER_PIXEL = 1.8e-7  # a batch case: one window, Pillow's PNG, sent back
VECTOR_S_PER_PIXEL = {".svg": 1.6e-7, ".pdf": 2.2e-7}  # underlay, attribute passes, masks
VECTOR_PASSES = 3  # faces drawn per tile: colour, attributes, depth
S_PER_DOT = {".svg": 1.9e-6, ".pdf": 2.0e-6}  # keys, grouping and writing one vector dot
DOTS_PER_PIXEL = 0.07  # at one pixel per texel (sphere 0.039, liver 0.063)
DOT_EXPONENT = 0.75  # dots ~ texel_px ** -0.75 (measured: 0.58x the dots at 2 px per texel)
BYTES_PER_DOT = {".svg": 60.0, ".pdf": 17.0}  # seen 42 and 6 (docs/publication.md: 43-58,
#                                                6.5-16.4 with lines)
BYTES_PER_PIXEL = {  # (stipple, shaded or coloured)
    ".png": (0.06, 0.15), ".jpg": (0.3, 0.3), ".jpeg": (0.3, 0.3), ".tif": (0.06, 0.15),
    ".tiff": (0.06, 0.15), ".webp": (0.03, 0.1)}
# The HTML figure: ordering and coding each face in Python (the head skin's 371,532 faces:
# 34 s with the rest picture; docs/guide/html-figure.md), bytes at most the goal's 4 per
# face (seen 1.3-3.7) and the page itself (script, style, data, rest picture).
PAGE_S_PER_FACE = 1.0e-4
PAGE_BYTES_PER_FACE = 4.0
PAGE_BYTES = 150_000
ANIMATE_S_PER_FRAME_PIXEL = 1.9e-7  # draw, read back, hold and encode one frame's pixel
ANIMATE_S_PER_FRAME_FACE = 7.6e-7
ANIMATE_BYTES_PER_PIXEL = {".gif": 0.05, ".webp": 0.03, ".png": 0.1, ".mp4": 0.05, "": 0.1}


@dataclass(frozen=True)
class Estimate:
    """Pixels, bytes and seconds an output is expected to take."""

    width: int
    height: int
    bytes: int
    seconds: float
    frames: int = 1

    @property
    def pixels(self) -> int:
        return self.width * self.height * self.frames

    def describe(self) -> str:
        size = f"{self.width} x {self.height} pixels"
        if self.frames > 1:
            size = f"{self.frames} frames of {size}"
        return (f"{size} ({_count(self.pixels)}), about {format_bytes(self.bytes)} and "
                f"{format_seconds(self.seconds)}")


def tile_count(width: int, height: int, tile: int = TILE) -> int:
    side = min(int(tile), max(width, height))
    return math.ceil(width / side) * math.ceil(height / side)


def estimate(width: int, height: int, suffix: str, faces: int = 0, style: str = "stipple",
             texel_px: float = 1.0, tile: int = TILE, one_window: bool = False) -> Estimate:
    """The cost of one still output: ``faces`` drawn, ``style`` (stipple, shade,
    color-stipple: the most bytes among the structures), ``texel_px`` pixels per texel;
    drawn in tiles of ``tile``, or in ``one_window`` (a batch case, an animation frame)."""
    suffix = suffix.lower()
    pixels = int(width) * int(height)
    tiles = 1 if one_window else tile_count(width, height, tile)
    if suffix in (".svg", ".pdf"):
        dots = pixels * DOTS_PER_PIXEL / max(texel_px, 1.0) ** DOT_EXPONENT
        seconds = (pixels * VECTOR_S_PER_PIXEL[suffix] + dots * S_PER_DOT[suffix]
                   + faces * tiles * VECTOR_PASSES * S_PER_FACE_DRAW)
        size = dots * BYTES_PER_DOT[suffix]
        if style != "stipple":  # an embedded raster underlay
            size += pixels * BYTES_PER_PIXEL[".png"][1] * (4 / 3 if suffix == ".svg" else 1)
        return Estimate(width, height, int(size), seconds)
    if suffix in PAGE_SUFFIXES:  # the page draws in the browser; here its rest picture
        return Estimate(width, height, int(PAGE_BYTES + faces * PAGE_BYTES_PER_FACE),
                        pixels * TILED_S_PER_PIXEL + faces * (tiles * S_PER_FACE_DRAW
                                                              + PAGE_S_PER_FACE))
    if suffix == ".png":
        per_pixel = WINDOW_PNG_S_PER_PIXEL if one_window else TILED_S_PER_PIXEL
    else:
        per_pixel = IMAGE_S_PER_PIXEL.get(suffix, IMAGE_S_PER_PIXEL[".tif"])
    seconds = pixels * per_pixel + faces * tiles * S_PER_FACE_DRAW
    if suffix == ".bmp":
        size = 54 + (3 * width + 3) // 4 * 4 * height
    else:
        plain, shaded = BYTES_PER_PIXEL.get(suffix, BYTES_PER_PIXEL[".png"])
        size = pixels * (plain if style == "stipple" else shaded)
    return Estimate(width, height, int(size), seconds)


def estimate_batch_case(width: int, height: int, faces: int = 0) -> Estimate:
    """A batch case: one window, a PNG made by Pillow in the worker."""
    return estimate(width, height, ".png", faces=faces, one_window=True)


def estimate_animation(width: int, height: int, frames: int, suffix: str, faces: int = 0,
                       vector: str | None = None, **terms) -> Estimate:
    """The cost of ``frames`` frames into ``suffix`` ("" for a frames folder); ``vector``
    (".svg" or ".pdf"): a folder of vector frames, each costing as one ``estimate``."""
    if vector:
        one = estimate(width, height, vector, faces=faces, one_window=True, **terms)
        return Estimate(width, height, one.bytes * int(frames), one.seconds * int(frames),
                        frames=int(frames))
    pixels = int(width) * int(height) * int(frames)
    seconds = (pixels * ANIMATE_S_PER_FRAME_PIXEL
               + int(frames) * faces * ANIMATE_S_PER_FRAME_FACE)
    size = pixels * ANIMATE_BYTES_PER_PIXEL.get(suffix.lower(), ANIMATE_BYTES_PER_PIXEL[""])
    return Estimate(width, height, int(size), seconds, frames=int(frames))


def renderer_terms(renderer, dot_px: float | None = None) -> dict:
    """``faces``, ``style`` and ``texel_px`` of a built renderer, for ``estimate``
    (``dot_px``: the pixels of one dot when a print dot size will set them)."""
    actors = [a for a in renderer.actors if a.visible]
    faces = sum(int(a.mesh.face_count) for a in actors)
    styles = {a.property.style for a in actors}
    style = "stipple" if styles <= {"stipple"} else "shade"
    texel = []
    for a in actors:
        texture = a.property.texture or renderer.texture
        size = getattr(texture, "size", None)
        screen = a.property.texture_screen_size
        if size and screen:
            texel.append(screen / size)
    if dot_px:
        texel = [dot_px]
    return {"faces": faces, "style": style, "texel_px": min(texel) if texel else 1.0}


def guard(est: Estimate, output, yes: bool = False, folder=None,
          limit_s: float = LIMIT_S) -> str | None:
    """Refuse an output estimated at over ``limit_s`` or at more bytes than are free.

    Raises InputError naming the output and the estimate unless ``yes``; with
    ``yes`` returns the line to print (None when the output is within budget).
    """
    output = Path(output)
    folder = Path(folder) if folder is not None else (output.parent if str(output.parent) else
                                                      Path("."))
    reasons = []
    if est.seconds > limit_s:
        reasons.append(f"over {format_seconds(limit_s)}")
    free = _free_bytes(folder)
    if free is not None and est.bytes > free:
        reasons.append(f"more than the {format_bytes(free)} free in {str(folder)!r}")
    return _verdict(f"{est.describe()} (estimated)", reasons, output, yes)


def guard_batch(sizes, out_dir, yes: bool = False, limit_s: float = LIMIT_S) -> str | None:
    """``guard`` for a batch of PNG cases of ``sizes`` ((width, height) each), drawn one
    window each: refused when its largest case is over ``limit_s`` (a batch as a whole
    takes what it takes) or all its images together are more bytes than are free."""
    if not sizes:
        return None
    out_dir = Path(out_dir)
    estimates = [estimate_batch_case(w, h) for w, h in sizes]
    largest = max(estimates, key=lambda e: e.seconds)
    total = sum(e.bytes for e in estimates)
    folder = out_dir if out_dir.is_dir() else out_dir.parent
    reasons = []
    if largest.seconds > limit_s:
        reasons.append(f"its largest case, {largest.describe()}, is over "
                       f"{format_seconds(limit_s)}")
    free = _free_bytes(folder)
    if free is not None and total > free:
        reasons.append(f"its {len(sizes)} images, about {format_bytes(total)}, are more than the "
                       f"{format_bytes(free)} free in {str(folder)!r}")
    return _verdict("estimated", reasons, out_dir, yes)


def _free_bytes(folder: Path) -> int | None:
    try:
        return shutil.disk_usage(folder).free
    except OSError:  # a folder not made yet, or unreadable: no disk check
        return None


def _verdict(what: str, reasons: list[str], target, yes: bool) -> str | None:
    """None when there are no ``reasons``; else the refusal (InputError naming ``target``)
    or, with ``yes``, the line to print."""
    if not reasons:
        return None
    text = f"{what}: {' and '.join(reasons)}"
    if not yes:
        raise InputError(f"{text}; give --yes to start it anyway", target)
    return f"{target}: {text}; starting it (--yes)"


def format_bytes(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} bytes"


def format_seconds(s: float) -> str:
    if s >= 5400:
        return f"{s / 3600:.3g} hours"
    if s >= 90:
        return f"{s / 60:.3g} minutes"
    if s == 60:
        return "a minute"
    return f"{s:.2g} s" if s < 10 else f"{s:.0f} s"


def _count(pixels):
    if pixels >= 1e9:
        return f"{pixels / 1e9:.3g} billion pixels"
    if pixels >= 1e6:
        return f"{pixels / 1e6:.3g} million pixels"
    return f"{pixels} pixels"
