"""The options that choose and dress a command's input, and the renderer they make.

Shared by ``render`` and ``animate``: INPUT is a mesh file or a scene file;
style, colour, texture, cube size and the camera's start are the same for both.
"""

from pathlib import Path

from ..render.gl.context import PLATFORMS
from ..render.styles import DEFAULT_DOT_SHAPE, DEFAULT_HIT, DOT_SHAPES, HITS, STYLES
from . import arguments


def add_input_options(p, default_size, positional=True, sequence=False):
    if positional:  # ``batch`` takes many inputs and names its own positional
        p.add_argument("input", metavar="INPUT",
                       help="mesh file (.stl .ply .obj .off; .vtk .vtp with the vtk extra), "
                            "scene (.toml), or a segmentation (mask folder, .seg.nrrd, label "
                            ".nii/.nii.gz/.nrrd) drawn with its starter scene")
    p.add_argument("--size", nargs="+", type=arguments.positive_int, default=[default_size],
                   metavar="PX", help=f"image size: one value for a square, or W H "
                                      f"(default {default_size})")
    p.add_argument("--style", choices=STYLES,
                   help="style for every structure (default: stipple for a mesh, "
                        "the scene's own styles for a scene)")
    p.add_argument("--color", type=arguments.rgb, metavar="R,G,B",
                   help="surface colour, three values in [0, 1] (mesh input)")
    p.add_argument("--opacity", type=arguments.unit_interval, metavar="A",
                   help="surface opacity in [0, 1] (mesh input; default 1)")
    p.add_argument("--texture", metavar="IMAGE",
                   help="tone texture: a square grey image (8- or 16-bit; PNG, TIFF, ...), "
                        "default: the shipped one")
    from ..analysis.animation import SEQUENCE_TEXEL_PX

    default_ts = (f"{SEQUENCE_TEXEL_PX:g} px per texel, so that dots stay put from frame to "
                  f"frame" if sequence else "the texture's size, one texel per pixel")
    p.add_argument("--texture-screen-size", type=arguments.positive_float, metavar="PX",
                   help=f"screen size T_s of one texture tile in pixels on the first frame "
                        f"(default: {default_ts})")
    p.add_argument("--cube-size", type=arguments.positive_float, metavar="S",
                   help="fixed cube edge in object units (turns the automatic choice, "
                        "splitting and merging off)")
    p.add_argument("--hit", choices=HITS, default=None,
                   help=f"how the texel is found on the cube side: wrap (default "
                        f"{DEFAULT_HIT!r}; the paper's ray, wrapped into the side: no bars or "
                        f"blotches), clamp (the paper's rule, to reproduce its figures: bars "
                        f"and black squares where a surface tilts towards 45 degrees) or "
                        f"bisector (wrapped, along the bisector of the normal and the side's "
                        f"axis: texels keep their size on tilted surfaces)")
    p.add_argument("--dots", choices=DOT_SHAPES, default=None,
                   help=f"dot shape once a texel spans 2 px or more (--texture-screen-size of "
                        f"2 x the texture's size and up): round (default {DEFAULT_DOT_SHAPE!r}; "
                        f"a disc with the texel's area, so the tone keeps its ink) or square "
                        f"(the texel itself). Below 2 px every dot is one texel")
    p.add_argument("--lines", type=arguments.line_kinds, metavar="KINDS",
                   help="feature lines for every structure, comma-separated: silhouette, crease, "
                        "suggestive (suggestive contours), or none (default: none for a mesh, "
                        "the scene's own lines for a scene)")
    p.add_argument("--crease-angle", type=arguments.positive_float, metavar="DEG",
                   help="dihedral angle above which an edge is a crease (default 60)")
    p.add_argument("--line-width", type=arguments.positive_float, metavar="PX",
                   help="line width in pixels (default 1.5)")
    p.add_argument("--line-color", type=arguments.rgb, metavar="R,G,B",
                   help="line colour, three values in [0, 1] (default black)")
    from ..render.tone import DEFAULT_WEIGHTS

    defaults = ", ".join(f"{k} {v:g}" for k, v in DEFAULT_WEIGHTS.items())
    p.add_argument("--tone", type=arguments.tone_terms, metavar="TERMS",
                   help=f"tone from shape for every structure, comma-separated: ao (ambient "
                        f"occlusion darkens what nearby surface hides), curvature (concave "
                        f"darker, convex lighter), depth (farther parts lighter), each with an "
                        f"optional weight in [0, 1] (ao=0.5,depth=0.3; default {defaults}); "
                        f"none turns it off (default: none for a mesh, the scene's own tone "
                        f"for a scene)")
    p.add_argument("--azimuth", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="rotate the camera about the view-up axis")
    p.add_argument("--elevation", type=arguments.finite_float, default=0.0, metavar="DEG",
                   help="rotate the camera up or down")
    p.add_argument("--ortho", action="store_true", help="orthographic instead of perspective camera")
    p.add_argument("--platform", choices=PLATFORMS,
                   help="GL platform (default: $PYSTIPPLE_GL or osmesa)")


def image_size(values):
    from ..errors import InputError

    if len(values) == 1:
        return values[0], values[0]
    if len(values) == 2:
        return values[0], values[1]
    raise InputError(f"give one value or two (W H), got {len(values)}", "--size")


def line_settings(args, current):
    """The Lines a structure gets: --lines replaces ``current``, the other line options
    adjust whatever lines it has."""
    from ..errors import InputError
    from ..render.lines import Lines

    lines = current
    if args.lines is not None:
        lines = Lines.from_kinds(args.lines, crease_angle=args.crease_angle,
                                 through=current.through if current is not None else False)
    elif args.crease_angle is not None and lines is not None:
        lines = lines.replace(crease_angle=args.crease_angle)
    if lines is None:
        if args.lines is None and (args.crease_angle or args.line_width or args.line_color):
            raise InputError("needs --lines (or a scene with lines)",
                             "--crease-angle" if args.crease_angle else
                             "--line-width" if args.line_width else "--line-color")
        return None
    changes = {}
    if args.line_width is not None:
        changes["width"] = args.line_width
    if args.line_color is not None:
        changes["color"] = args.line_color
    return lines.replace(**changes) if changes else lines


def tone_settings(args, current):
    """The Tone a structure gets: --tone replaces ``current``, --tone none removes it."""
    tone = getattr(args, "tone", None)
    if tone is None:
        return current
    return tone or None


def structure_settings(renderer):
    """The line and tone settings each structure was drawn with, for ``--json``."""
    return {"line_settings": {a.name: a.property.lines.describe() if a.property.lines else None
                              for a in renderer.actors},
            "tone_settings": {a.name: a.property.tone.describe() if a.property.tone else None
                              for a in renderer.actors}}


def build_renderer(args, zoom=1.0):
    """A Renderer for INPUT with the options applied, the camera fitted and turned."""
    from ..errors import InputError
    from ..render.gl.renderer import Renderer
    from ..texture.tone_texture import ToneTexture

    texture = ToneTexture.load(args.texture) if args.texture else None
    path = Path(args.input)
    from ..scene.starter import default_scene, is_segmentation

    segmentation = is_segmentation(path)
    if path.suffix.lower() == ".toml" or segmentation:
        from ..scene import build_scene, load_scene, scene_to_renderer

        if args.color is not None or args.opacity is not None:
            raise InputError("--color and --opacity apply to a mesh; a scene sets them per "
                             "structure", path)
        # a segmentation renders its starter scene (see 'pystipple scene init')
        scene = build_scene(default_scene(path) if segmentation else load_scene(path),
                            progress=not getattr(args, "no_progress", False))
        if args.style:
            scene = scene.with_style(args.style)
        renderer = scene_to_renderer(scene)
        if texture is not None:
            renderer.texture = texture
        changes = {name: getattr(args, name) for name in ("hit", "texture_screen_size", "cube_size")
                   if getattr(args, name)}
        if args.dots:
            changes["dot_shape"] = args.dots
        for actor in renderer.actors:
            if changes:
                actor.property = actor.property.replace(**changes)
            actor.property = actor.property.replace(
                lines=line_settings(args, actor.property.lines),
                tone=tone_settings(args, actor.property.tone))
        if args.ortho and not renderer.camera.orthographic:
            renderer.camera.orthographic = True
    else:
        from ..geometry.mesh_files import read_mesh
        from ..render.actor import Actor
        from ..render.property import Property

        mesh = read_mesh(path)
        prop = Property(style=args.style or "stipple",
                        color=args.color or (1.0, 1.0, 1.0),
                        opacity=1.0 if args.opacity is None else args.opacity,
                        texture_screen_size=args.texture_screen_size,
                        cube_size=args.cube_size, hit=args.hit or DEFAULT_HIT,
                        dot_shape=args.dots or DEFAULT_DOT_SHAPE,
                        lines=line_settings(args, None), tone=tone_settings(args, None))
        renderer = Renderer(texture=texture)
        renderer.add_actor(Actor(mesh, prop, name=path.stem))
        renderer.camera.orthographic = args.ortho
        renderer.reset_camera()
    from ..render.tone import precompute

    # a bar on a terminal only, and never with --no-progress
    precompute(renderer.actors, progress=False if getattr(args, "no_progress", False) else None)
    renderer.camera.azimuth(args.azimuth)
    renderer.camera.elevation(args.elevation)
    renderer.camera.zoom(zoom)
    return renderer
