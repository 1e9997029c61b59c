"""Frame sequences: a rotation and/or zoom of a renderer's camera, and their files.

The actors' cube-level state carries from frame to frame, so a zoom splits
and merges cubes exactly as an interactive session would.
"""

import copy
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files.atomic import atomic_folder, atomic_output, check_output_path
from ..files.formats import OUTPUT_FORMATS, suffixes
from ..output.images import pillow_format

FORMATS = suffixes(("animation",), OUTPUT_FORMATS)
# What a frame sequence uses where an actor leaves the choice to the renderer,
# so that the paper's coherence claims hold (measured in bench/coherence.py):
# at 2 px per texel 96 % of the dots on light tones persist per degree of turn
# (93-94 % at 1.5 px, 82-85 % at one px per texel), and the octave blend keeps
# the ink-weighted dot density steady over a zoom.
SEQUENCE_TEXEL_PX = 2.0
ZOOM_BLEND = "octave"


def sequence_property(prop, texture_size, zooms):
    """``prop`` with the frame-sequence defaults for what it leaves unset.

    The texture's screen size (None: ``SEQUENCE_TEXEL_PX`` px per texel) and,
    when the sequence ``zooms``, the blend (None: ``ZOOM_BLEND``).  Settings
    the caller made, and a fixed cube size, are kept.
    """
    changes = {}
    if prop.texture_screen_size is None and prop.cube_size is None:
        size = prop.texture.size if prop.texture is not None else texture_size
        changes["texture_screen_size"] = SEQUENCE_TEXEL_PX * size
    if zooms and prop.blend is None and prop.cube_size is None:
        changes["blend"] = ZOOM_BLEND
    return prop.replace(**changes) if changes else prop


def apply_sequence_defaults(renderer, zoom=(1.0, 1.0)):
    """Give every actor the frame-sequence defaults; return the properties it had."""
    saved = [a.property for a in renderer.actors]
    zooms = zoom[0] != zoom[1]
    for actor in renderer.actors:
        actor.property = sequence_property(actor.property, renderer.texture.size, zooms)
    return saved


def camera_path(camera, frames, rotate=0.0, zoom=(1.0, 1.0)):
    """Yield one camera per frame: azimuth from 0 to ``rotate`` degrees, zoom geometric."""
    if frames < 1:
        raise InputError(f"must be at least 1, got {frames}", "animation", "frames")
    z0, z1 = zoom
    for name, value in (("zoom from", z0), ("zoom to", z1)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"must be a positive number, got {value}", "animation", name)
    for k in range(frames):
        t = k / (frames - 1) if frames > 1 else 0.0
        cam = copy.deepcopy(camera)
        cam.azimuth(rotate * t)
        cam.zoom(z0 * (z1 / z0) ** t)
        yield cam


def render_sequence(renderer, window, frames, rotate=0.0, zoom=(1.0, 1.0), progress=False,
                    attributes=False, defaults=True):
    """Yield (image, frame record) for each frame; with ``attributes`` also the attribute pass.

    With ``defaults``, actors draw with the frame-sequence defaults
    (``sequence_property``) for the sequence's length; their properties are
    restored afterwards.
    """
    base = renderer.camera
    cameras = camera_path(base, frames, rotate, zoom)
    saved = apply_sequence_defaults(renderer, zoom) if defaults else \
        [a.property for a in renderer.actors]
    if progress:
        from ..files.progress import progress_bar

        cameras = progress_bar(cameras, total=frames, desc="frames", unit="frame")
    try:
        for cam in cameras:
            renderer.camera = cam
            image = window.render(renderer)
            record = {"camera": cam, "states": [a.last_state for a in renderer.actors]}
            if attributes:
                record["attributes"] = window.render_attributes(renderer)
            yield image, record
    finally:
        renderer.camera = base
        for actor, prop in zip(renderer.actors, saved):
            actor.property = prop


def check_animation_output(path):
    """Validate an output: a .gif/.webp/.png (APNG)/.mp4 file, or a folder for PNG frames."""
    path = Path(path)
    if path.suffix.lower() in FORMATS:
        check_output_path(path)
        if path.suffix.lower() != ".mp4":
            pillow_format(path, ("animation",))  # this Pillow can write it
        elif shutil.which("ffmpeg") is None:
            raise InputError("MP4 needs the ffmpeg encoder, which is not installed "
                             "(apt-get install -y ffmpeg), or write a .gif or a frames/ folder",
                             path)
        return path
    if path.suffix:
        raise InputError(f"unsupported animation format {path.suffix!r}; use "
                         f"{', '.join(FORMATS)} or a folder name", path)
    check_output_path(path.parent / "probe")  # the parent folder must be writable
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise InputError("exists and is not an empty folder", path)
    return path


def write_animation(path, images, fps=15):
    """Write frames to a GIF, WebP, APNG, an MP4 (ffmpeg) or a folder of PNGs; all or nothing."""
    path = check_animation_output(path)
    images = [np.ascontiguousarray(im[..., :3]) for im in images]
    if not images:
        raise InputError("no frames to write", path)
    if path.suffix:
        from ..files.formats import output_format

        output_format(path, ("animation",)).load()(path, images, fps=fps)
    else:
        from PIL import Image  # start-up: PIL only when used

        with atomic_folder(path) as staging:
            for k, im in enumerate(images):
                Image.fromarray(im).save(staging / f"frame_{k:04d}.png")
    return path


def write_mp4(path, images, fps=15):
    """Write frames as an H.264 MP4 through ffmpeg, atomically."""
    path = Path(path)
    images = [np.ascontiguousarray(im[..., :3]) for im in images]
    h, w = images[0].shape[:2]
    with atomic_output(path) as tmp:
        cmd = ["ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
               "-s", f"{w}x{h}", "-r", str(fps), "-i", "-", "-pix_fmt", "yuv420p",
               "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-f", "mp4", str(tmp)]
        run = subprocess.run(cmd, input=b"".join(im.tobytes() for im in images),
                             capture_output=True)
        if run.returncode != 0:
            raise InputError(f"ffmpeg failed: {run.stderr.decode(errors='replace').strip()}", path)
    return path
