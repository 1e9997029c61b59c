"""The options that choose and dress a command's input (``scene.options.RenderOptions``).

Shared by ``render``, ``animate`` and ``batch``: INPUT is a mesh, scene or
segmentation; style, colour, texture, cube size and the camera's start are
the same for all.
"""

import argparse

from ..files.formats import INPUT_FORMATS
from ..render.platforms import PLATFORMS
from ..render.styles import DEFAULT_DOT_SHAPE, DEFAULT_HIT, DOT_SHAPES, HITS, STYLES
from . import arguments


def input_help():
    """What INPUT may be, from the input-format registry."""
    def names(kind):
        rows = [f for f in INPUT_FORMATS if f.kind == kind]
        return " ".join(s for f in rows for s in f.suffixes) + "".join(
            f", {f.name.lower()}" for f in rows if f.folder)

    extras = sorted({s for f in INPUT_FORMATS if f.kind == "mesh" and f.extra
                     for s in f.suffixes})
    return (f"mesh file ({names('mesh')}; {' '.join(extras)} with the vtk extra), scene "
            f"({names('scene')}), or a segmentation ({names('segmentation')}) drawn with its "
            "starter scene")


def add_input_options(p, default_size, positional=True, sequence=False):
    if positional:  # ``batch`` takes many inputs and names its own positional
        p.add_argument("input", metavar="INPUT", nargs="?", help=input_help())
        p.add_argument("--example", metavar="NAME",
                       help="a scene that ships with pystipple instead of INPUT (liver, neck, "
                            "head, kidney; 'pystipple examples' lists them and their data)")
    add_reading_options(p)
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
    # start-up: the command line loads this only for its command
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
    p.add_argument("--lod", type=arguments.lod, metavar="PX|off|auto",
                   help="levels of detail: draw, per structure and frame, the coarsest "
                        "simplified level whose measured error projects to at most PX pixels "
                        "(a mesh's levels are built once, about 13 s for 370,000 faces, and "
                        "cached); off draws every face; auto is 0.5 for meshes of 100,000 "
                        "faces or more with 2 or more faces per covered pixel. Default: a "
                        "scene's lod keys, else off for render and batch (one picture never "
                        "recovers the build); animate uses auto when its frames likely "
                        "recover the build (about 400 frames), else off")
    # start-up: the command line loads this only for its command
    from ..render.lines import line_kinds

    kinds = ", ".join(f"{k.name} ({k.doc})" for k in line_kinds())
    p.add_argument("--lines", type=arguments.line_kinds, metavar="KINDS",
                   help=f"feature lines for every structure, comma-separated: {kinds}, or none "
                        "(default: none for a mesh, the scene's own lines for a scene)")
    p.add_argument("--crease-angle", type=arguments.positive_float, metavar="DEG",
                   help="dihedral angle above which an edge is a crease (default 60)")
    p.add_argument("--line-width", type=arguments.positive_float, metavar="PX",
                   help="line width in pixels (default 1.5)")
    p.add_argument("--line-color", type=arguments.rgb, metavar="R,G,B",
                   help="line colour, three values in [0, 1] (default black)")
    # start-up: the command line loads this only for its command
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
    add_label_options(p)


def add_label_options(p):
    """--labels / --no-labels, --label-style and --label-size (render, animate, view)."""
    g = p.add_argument_group("labels")
    g.add_argument("--labels", action=argparse.BooleanOptionalAction, default=None,
                   help="name each visible structure in the margin, with a leader line to a "
                        "visible point on it (default: the scene's 'labels' key; off for a "
                        "mesh). The canvas is widened where the margin is too narrow")
    g.add_argument("--label-style", choices=("names", "numbers"), default="names",
                   help="names (default), or numbers with a key, as atlases do")
    g.add_argument("--label-size", metavar="SIZE", type=arguments.label_size,
                   help="text size: pixels (12, 12px) or points on paper (8pt; with "
                        "--print-size or --dpi). Default 12 px, or 8 pt at print size")


def input_of(args):
    """INPUT, or the path of the shipped scene ``--example`` names (one of the two)."""
    from ..errors import InputError  # start-up: the command line loads this only for its command

    example = getattr(args, "example", None)
    if example is not None and args.input is not None:
        raise InputError(f"give INPUT or --example, not both ({args.input!r}, {example!r})",
                         "--example")
    if example is not None:
        # start-up: the command line loads this only for its command
        from ..scene.examples import example_path

        return str(example_path(example))
    if args.input is None:
        raise InputError("give INPUT (a mesh, scene or segmentation) or --example NAME",
                         "INPUT")
    return args.input


def add_reading_options(p):
    """--spacing and --series: how a segmentation input is read."""
    p.add_argument("--spacing", "--resolution", nargs="+", type=arguments.positive_float,
                   metavar="MM", help="voxel size in mm, one value or three, for a label map "
                   "whose header stores none (MRC); for an RT structure set without its CT "
                   "series, the in-plane grid spacing (default: the contour points' step, "
                   "else 1 mm)")
    p.add_argument("--series", metavar="UID",
                   help="in a DICOM study folder, the SeriesInstanceUID of the RTSTRUCT or SEG "
                        "to draw (default: the first RTSTRUCT, else the first SEG; the choice "
                        "is printed)")


def image_size(values):
    from ..errors import InputError  # start-up: the command line loads this only for its command

    if len(values) in (1, 2):
        return values[0], values[-1]
    raise InputError(f"give one value or two (W H), got {len(values)}", "--size")


def render_options(args, **changes):
    """The RenderOptions the parsed ``args`` say (``changes`` override them)."""
    # start-up: the command line loads this only for its command
    from ..scene.options import OPTION_NAMES, RenderOptions

    values = {name: getattr(args, name) for name in OPTION_NAMES if hasattr(args, name)}
    values["size"] = image_size(args.size)
    values["progress"] = not getattr(args, "no_progress", False)
    values.update(changes)
    return RenderOptions(**values)
