"""``pystipple render``: one picture of a mesh or scene file."""

import argparse
import json
import sys
import time

from . import arguments, publication
from .input_options import add_input_options, build_renderer, image_size, structure_settings

DESCRIPTION = """\
Render INPUT (a mesh file: STL, PLY, OBJ, OFF, VTK, VTP; a scene file: .toml; or a
segmentation, drawn with the scene 'pystipple scene init' would write) to an image with
texture-based stippling, offscreen. The output's extension names its format: .png (drawn
in tiles and streamed: any size in bounded memory), .svg or .pdf (one vector dot per
visible texel, grouped per structure; visible silhouettes and feature lines as paths;
shading and coloured paper as an embedded raster underlay), .jpg, .tif, .webp (lossless) or .bmp. The cube edge follows from
--texture-screen-size by inverse mapping at the object's bounding-box centre unless
--cube-size fixes it. --print-size, --dpi and --dot-size size the picture and its dots
on paper."""


def register(sub):
    p = sub.add_parser("render", help="render a mesh or scene to an image",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p, default_size=512)
    publication.add_print_options(p, default_size=512)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="file to write; its extension names the format (.png, .svg, .pdf, "
                        ".jpg, .jpeg, .tif, .tiff, .webp, .bmp)")
    p.add_argument("--zoom", type=arguments.positive_float, default=1.0, metavar="F",
                   help="magnify by F after fitting the object in view")
    p.add_argument("--json", action="store_true", help="print one JSON object describing the render")
    p.set_defaults(run=run)
    return p


def run(args):
    if publication.handles(args):  # .png .svg .pdf, or print size: tiled, streamed, vector
        return publication.run(args)
    from ..output.images import check_image_output, write_image
    from ..render.gl.window import OffscreenWindow

    width, height = image_size(args.size)
    # Before any work: the format must be writable (.svg and .pdf went to publication).
    out = check_image_output(args.output, also=publication.VECTOR_SUFFIXES)
    renderer = build_renderer(args, zoom=args.zoom)
    with OffscreenWindow(width, height, platform=args.platform) as window:
        start = time.perf_counter()
        image = window.render(renderer)
        render_ms = 1000.0 * (time.perf_counter() - start)
        write_image(out, image)
        gl_renderer = window.context.renderer_name()
    frame = renderer.last_frame
    if args.json:
        print(json.dumps(json_report(out, width, height, renderer, render_ms, gl_renderer)))
    else:
        print(f"wrote {out} ({width}x{height}, {sum(f['faces'] for f in frame)} faces, "
              f"{render_ms:.1f} ms)", file=sys.stderr)
    return 0


def json_report(out, width, height, renderer, render_ms, gl_renderer, **extra):
    """What ``--json`` prints for one render, whatever the output format."""
    frame = renderer.last_frame
    first = frame[0] if frame else {}
    return {"output": str(out), "width": width, "height": height,
            "faces": sum(f["faces"] for f in frame),
            "cube_size": first.get("cube_size"), "level": first.get("level"),
            "render_ms": round(render_ms, 3), "gl_renderer": gl_renderer, **extra,
            "actors": frame, **structure_settings(renderer)}
