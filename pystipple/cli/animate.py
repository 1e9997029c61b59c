"""``pystipple animate``: a rotation and/or zoom of a mesh or scene, as GIF, MP4 or PNG frames."""

import argparse
import json
import sys
import time
from pathlib import Path

from . import arguments

DESCRIPTION = """\
Render a rotation (--rotate, degrees about the view-up axis) and/or a zoom (--zoom FROM TO,
geometric steps) of INPUT (a mesh file: STL, PLY, OBJ, OFF; or a scene file: .toml) with
texture-based stippling, offscreen. Each structure keeps its cube level from frame to frame,
so cubes split and merge during a zoom as in an interactive session. OUT is a .gif
(Pillow), an .mp4 (needs ffmpeg) or a folder that receives frame_0000.png, ..."""


def register(sub):
    p = sub.add_parser("animate", help="render a rotation or zoom sequence to a GIF, MP4 or frames",
                       description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", metavar="INPUT", help="mesh file (.stl .ply .obj .off) or scene (.toml)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="out.gif, out.mp4 or a folder name for numbered PNG frames")
    p.add_argument("--rotate", type=arguments.finite_float, metavar="DEG",
                   help="total azimuth over the sequence (default 360 without --zoom, else 0)")
    p.add_argument("--zoom", nargs=2, type=arguments.positive_float, metavar=("FROM", "TO"),
                   help="magnification at the first and the last frame (default 1 1)")
    p.add_argument("--frames", type=arguments.positive_int, default=36, metavar="N",
                   help="number of frames (default 36)")
    p.add_argument("--fps", type=arguments.positive_float, default=15.0, metavar="F",
                   help="frames per second of the GIF or MP4 (default 15)")
    p.add_argument("--size", nargs="+", type=arguments.positive_int, default=[256], metavar="PX",
                   help="frame size: one value for a square, or W H (default 256)")
    p.add_argument("--style", choices=("shade", "stipple", "color-stipple"),
                   help="style for every structure (default: stipple for a mesh, "
                        "the scene's own styles for a scene)")
    p.add_argument("--color", type=arguments.rgb, metavar="R,G,B",
                   help="surface colour, three values in [0, 1] (mesh input)")
    p.add_argument("--opacity", type=arguments.unit_interval, metavar="A",
                   help="surface opacity in [0, 1] (mesh input; default 1)")
    p.add_argument("--texture", metavar="PNG", help="tone texture PNG (default: the shipped one)")
    p.add_argument("--texture-screen-size", type=arguments.positive_float, metavar="PX",
                   help="screen size T_s of one texture tile in pixels at the first frame "
                        "(default: the texture's size, one texel per pixel)")
    p.add_argument("--cube-size", type=arguments.positive_float, metavar="S",
                   help="fixed cube edge in object units (no splitting or merging)")
    p.add_argument("--azimuth", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="start azimuth of the camera")
    p.add_argument("--elevation", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="start elevation of the camera")
    p.add_argument("--ortho", action="store_true", help="orthographic instead of perspective camera")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--platform", choices=("osmesa", "egl"),
                   help="GL platform (default: $PYSTIPPLE_GL or osmesa)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: output, frames, and each frame's cube level")
    p.set_defaults(run=run)
    return p


def run(args):
    from ..animation import check_animation_output, render_sequence, write_animation
    from ..window import OffscreenWindow
    from .render import _orient, build_renderer, image_size

    width, height = image_size(args.size)
    out = check_animation_output(args.output)  # before any work: no partial output
    zoom = tuple(args.zoom) if args.zoom else (1.0, 1.0)
    rotate = args.rotate if args.rotate is not None else (0.0 if args.zoom else 360.0)
    if args.rotate is None and not args.zoom:
        # A full turn repeats the first frame at the end; stop one step short for a seamless loop.
        rotate = 360.0 * (args.frames - 1) / args.frames
    # build_renderer applies a single --zoom; the sequence's zoom is applied per frame.
    setup = argparse.Namespace(**{**vars(args), "zoom": 1.0})
    renderer = build_renderer(setup)
    if Path(args.input).suffix.lower() == ".toml":
        renderer.camera.orthographic = renderer.camera.orthographic or args.ortho
        _orient(renderer.camera, setup)
    start = time.perf_counter()
    images, levels = [], []
    with OffscreenWindow(width, height, platform=args.platform) as window:
        for image, record in render_sequence(renderer, window, args.frames, rotate, zoom,
                                             progress=not args.no_progress):
            images.append(image)
            levels.append([None if s is None else s.level for s in record["states"]])
    seconds = time.perf_counter() - start
    write_animation(out, images, fps=args.fps)
    if args.json:
        print(json.dumps({"output": str(out), "frames": len(images), "width": width,
                          "height": height, "rotate": rotate, "zoom": list(zoom),
                          "seconds": round(seconds, 3), "levels": levels}))
    else:
        print(f"wrote {out} ({len(images)} frames, {width}x{height}, {seconds:.1f} s)",
              file=sys.stderr)
    return 0
