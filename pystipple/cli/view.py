"""``pystipple view``: turn, zoom and restyle a mesh, scene or segmentation in the browser."""

import argparse

from . import arguments
from .input_options import add_label_options, image_size

DESCRIPTION = """\
Serve an interactive view of INPUT (a mesh file, a scene file or a segmentation, as
'render' takes them) to a web browser. The first line printed is the page's address with
its access token; the browser opens it unless --no-browser is given. Drag to turn about
the scene's centre, the wheel zooms, shift- or right-drag pans, and the keys a p l r s i
select the anterior, posterior, left, right, superior and inferior views. Dots split and
merge with the zoom as in 'animate'. The side panel sets each structure's visibility,
style, opacity, lines and tone, and the dots' screen size. 'save' writes the view as a
new scene file (--save, or NAME-view.toml beside the input; an existing file is never
overwritten) that 'pystipple render SAVED --size W H' draws exactly as the view shows it
at rest; PNG, SVG and PDF exports use render's code. The page draws the stipples itself
with WebGL (the geometry is sent once) where the browser has it, and shows frames drawn
here otherwise or with --server-render. Serves until Ctrl-C or SIGTERM."""


def register(sub):
    p = sub.add_parser("view", help="interactive view in the browser (turn, zoom, restyle, save)",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", metavar="INPUT",
                   help="mesh file, scene (.toml) or segmentation (mask folder, .seg.nrrd, "
                        "label .nii/.nii.gz/.nrrd)")
    p.add_argument("--size", nargs="+", type=arguments.positive_int, default=[512], metavar="PX",
                   help="view size in pixels: one value for a square, or W H (default 512)")
    p.add_argument("--port", type=port_number, default=0, metavar="N",
                   help="TCP port (default 0: any free one)")
    p.add_argument("--host", default="127.0.0.1", metavar="ADDR",
                   help="address to listen on (default 127.0.0.1, this machine only; any "
                        "other is warned about)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--save", metavar="SCENE.toml",
                   help="file the page's save button writes (must not exist; default "
                        "NAME-view.toml beside the input, numbered when taken)")
    p.add_argument("--fast-drag", action=argparse.BooleanOptionalAction, default=True,
                   help="draw moving frames without feature lines (the default: twice the frame "
                        "rate on the liver scene); still frames, saves and exports keep them; "
                        "--no-fast-drag draws the lines in every frame")
    p.add_argument("--server-render", action="store_true",
                   help="draw every frame here and stream it, as without WebGL (default: the "
                        "browser draws with WebGL where it has it)")
    p.add_argument("--lod", type=arguments.lod, metavar="PX|off|auto",
                   help="levels of detail, as pystipple render --lod (default: auto while "
                        "the view moves, the full mesh when it rests, as render draws it; "
                        "levels are built in the background and frames draw the full mesh "
                        "until they are ready)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    # start-up: the command line loads this only for its command
    from ..render.platforms import PLATFORMS

    p.add_argument("--platform", choices=PLATFORMS,
                   help="GL platform (default: $PYSTIPPLE_GL or osmesa)")
    add_label_options(p)
    p.set_defaults(run=run)
    return p


def port_number(text):
    value = int(text) if text.isdigit() else -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number in [0, 65535], got {text!r}")
    return value


def run(args):
    from ..view.app import run_viewer  # start-up: the command line loads this only for its command

    width, height = image_size(args.size)
    return run_viewer(args.input, width, height, host=args.host, port=args.port, save=args.save,
                      open_browser=not args.no_browser, announce=lambda url: print(url, flush=True),
                      platform=args.platform, progress=not args.no_progress,
                      lines_moving=not args.fast_drag, lod=args.lod, labels=args.labels,
                      label_style=args.label_style, label_size=args.label_size,
                      server_render=args.server_render)
