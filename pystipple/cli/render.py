"""``pystipple render``: one picture of a mesh or scene file."""

import argparse
import json
import sys
import time

from . import arguments
from .input_options import add_input_options, build_renderer, image_size

DESCRIPTION = """\
Render INPUT (a mesh file: STL, PLY, OBJ, OFF; or a scene file: .toml) to an image with
texture-based stippling, offscreen. The output's extension names its format: .png, .jpg,
.tif, .webp (lossless) or .bmp. The cube edge follows from --texture-screen-size by
inverse mapping at the object's bounding-box centre unless --cube-size fixes it."""


def register(sub):
    p = sub.add_parser("render", help="render a mesh or scene to an image",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p, default_size=512)
    p.add_argument("-o", "--output", required=True, metavar="OUT.png",
                   help="image to write; its extension names the format (.png, .jpg, .jpeg, "
                        ".tif, .tiff, .webp, .bmp)")
    p.add_argument("--zoom", type=arguments.positive_float, default=1.0, metavar="F",
                   help="magnify by F after fitting the object in view")
    p.add_argument("--json", action="store_true", help="print one JSON object describing the render")
    p.set_defaults(run=run)
    return p


def run(args):
    from ..image_files import check_image_output, write_image
    from ..render.gl.window import OffscreenWindow

    width, height = image_size(args.size)
    out = check_image_output(args.output)  # before any work: the format must be writable
    renderer = build_renderer(args, zoom=args.zoom)
    with OffscreenWindow(width, height, platform=args.platform) as window:
        start = time.perf_counter()
        image = window.render(renderer)
        render_ms = 1000.0 * (time.perf_counter() - start)
        write_image(out, image)
        gl_renderer = window.context.renderer_name()
    frame = renderer.last_frame
    if args.json:
        first = frame[0] if frame else {}
        print(json.dumps({
            "output": str(out), "width": width, "height": height,
            "faces": sum(f["faces"] for f in frame),
            "cube_size": first.get("cube_size"), "level": first.get("level"),
            "render_ms": round(render_ms, 3), "gl_renderer": gl_renderer,
            "actors": frame}))
    else:
        print(f"wrote {out} ({width}x{height}, {sum(f['faces'] for f in frame)} faces, "
              f"{render_ms:.1f} ms)", file=sys.stderr)
    return 0
