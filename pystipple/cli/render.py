"""``pystipple render``: one picture of a mesh or scene file."""

import argparse
import json
import sys
import time
from pathlib import Path

from . import arguments

DESCRIPTION = """\
Render INPUT (a mesh file: STL, PLY, OBJ, OFF; or a scene file: .toml) to a PNG with
texture-based stippling, offscreen. The cube edge follows from --texture-screen-size by
inverse mapping at the object's bounding-box centre unless --cube-size fixes it."""


def register(sub):
    p = sub.add_parser("render", help="render a mesh or scene to a PNG",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", metavar="INPUT", help="mesh file (.stl .ply .obj .off) or scene (.toml)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png", help="PNG file to write")
    p.add_argument("--size", nargs="+", type=arguments.positive_int, default=[512], metavar="PX",
                   help="image size: one value for a square, or W H (default 512)")
    p.add_argument("--style", choices=("shade", "stipple", "color-stipple"),
                   help="style for every structure (default: stipple for a mesh, "
                        "the scene's own styles for a scene)")
    p.add_argument("--color", type=arguments.rgb, metavar="R,G,B",
                   help="surface colour, three values in [0, 1] (mesh input)")
    p.add_argument("--opacity", type=arguments.unit_interval, metavar="A",
                   help="surface opacity in [0, 1] (mesh input; default 1)")
    p.add_argument("--texture", metavar="PNG", help="tone texture PNG (default: the shipped one)")
    p.add_argument("--texture-screen-size", type=arguments.positive_float, metavar="PX",
                   help="screen size T_s of one texture tile in pixels (default: the texture's "
                        "size, one texel per pixel)")
    p.add_argument("--cube-size", type=arguments.positive_float, metavar="S",
                   help="fixed cube edge in object units (turns the automatic choice off)")
    p.add_argument("--azimuth", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="rotate the camera about the view-up axis")
    p.add_argument("--elevation", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="rotate the camera up or down")
    p.add_argument("--zoom", type=arguments.positive_float, default=1.0, metavar="F",
                   help="magnify by F after fitting the object in view")
    p.add_argument("--ortho", action="store_true", help="orthographic instead of perspective camera")
    p.add_argument("--platform", choices=("osmesa", "egl"),
                   help="GL platform (default: $PYSTIPPLE_GL or osmesa)")
    p.add_argument("--json", action="store_true", help="print one JSON object describing the render")
    p.set_defaults(run=run)
    return p


def image_size(values, parser_name="--size"):
    from ..errors import InputError

    if len(values) == 1:
        return values[0], values[0]
    if len(values) == 2:
        return values[0], values[1]
    raise InputError(f"give one value or two (W H), got {len(values)}", parser_name)


def build_renderer(args):
    """A Renderer for the command's INPUT and options (shared with other commands)."""
    from ..errors import InputError
    from ..renderer import Renderer
    from ..tone_texture import ToneTexture

    texture = ToneTexture.load(args.texture) if args.texture else None
    path = Path(args.input)
    if path.suffix.lower() == ".toml":
        from ..scene import build_scene, load_scene
        from ..scene_renderer import scene_to_renderer

        if args.color is not None or args.opacity is not None:
            raise InputError("--color and --opacity apply to a mesh; a scene sets them per "
                             "structure", path)
        scene = build_scene(load_scene(path))
        if args.style:
            scene = scene.with_style(args.style)
        renderer = scene_to_renderer(scene)
        if texture is not None:
            renderer.texture = texture
        for actor in renderer.actors:
            _override(actor.property, args)
        return renderer
    from ..actor import Actor, Property
    from ..mesh_source import read_mesh

    mesh = read_mesh(path)
    prop = Property(style=args.style or "stipple",
                    color=args.color or (1.0, 1.0, 1.0),
                    opacity=1.0 if args.opacity is None else args.opacity,
                    texture_screen_size=args.texture_screen_size,
                    cube_size=args.cube_size)
    renderer = Renderer(texture=texture)
    renderer.add_actor(Actor(mesh, prop, name=path.stem))
    renderer.camera.orthographic = args.ortho
    renderer.reset_camera()
    _orient(renderer.camera, args)
    return renderer


def _override(prop, args):
    if args.texture_screen_size:
        prop.texture_screen_size = args.texture_screen_size
    if args.cube_size:
        prop.cube_size = args.cube_size


def _orient(camera, args):
    camera.azimuth(args.azimuth)
    camera.elevation(args.elevation)
    camera.zoom(args.zoom)


def run(args):
    from ..atomic_file import check_output_path
    from ..window import OffscreenWindow

    width, height = image_size(args.size)
    out = check_output_path(args.output)
    renderer = build_renderer(args)
    if Path(args.input).suffix.lower() == ".toml":
        renderer.camera.orthographic = renderer.camera.orthographic or args.ortho
        _orient(renderer.camera, args)
    with OffscreenWindow(width, height, platform=args.platform) as window:
        start = time.perf_counter()
        image = window.render(renderer)
        render_ms = 1000.0 * (time.perf_counter() - start)
        window.write_png(out, image)
        from OpenGL import GL

        gl_renderer = GL.glGetString(GL.GL_RENDERER).decode()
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
