"""The drawing styles and hit rules, and the shader features each one compiles in.

One definition for the whole package: the scene loader, the command line,
``Property`` and the GL programs all read these names.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import InputError

if TYPE_CHECKING:
    from .tone import Tone

STYLES = ("shade", "stipple", "color-stipple")
# Where the line from the folded position meets the cube side, and what a hit
# beyond the side reads: "wrap" (the default: along the normal, wrapped into
# the side), "clamp" (the paper's rule: along the normal, clamped; bars and
# black squares on surfaces tilted towards 45 degrees) or "bisector" (along
# the bisector of the normal and the side's axis, wrapped: texels keep their
# size at any tilt).  bench/hit_rules.py measures them.
HITS = ("wrap", "clamp", "bisector")
DEFAULT_HIT = "wrap"
# How a dark texel prints once a texel spans ROUND_DOT_MIN_PX pixels or more:
# "round" (the default: a disc of the texel's area about its centre, see
# cube_mapping.DOT_RADIUS_SQUARED) or "square" (the texel itself).  Below
# that every dot is a texel: a disc would only alias.
DOT_SHAPES = ("round", "square")
DEFAULT_DOT_SHAPE = "round"
ROUND_DOT_MIN_PX = 2.0
# The measurement pass writes the stipple stage's inputs (tests, analysis).
MEASUREMENT_STYLE = "attributes"
# The vector export's pass: the same targets, with the square-texel dot
# decision of each cube level added to the id (see stipple.frag, DOT_DECISION),
# so the export keys only the dark pixels instead of deciding every pixel again.
DOT_DECISION_STYLE = "dot-decision"
FRAGMENT_SHADER = {"shade": "shade.frag", "stipple": "stipple.frag",
                   "color-stipple": "stipple.frag", "attributes": "attributes.frag",
                   "dot-decision": "stipple.frag"}
VERTEX_SHADER = "surface.vert"


def check_style(style: str, source: str = "property", field: str | None = "style",
                measurement: bool = False) -> str:
    allowed = STYLES + ((MEASUREMENT_STYLE, DOT_DECISION_STYLE) if measurement else ())
    if style not in allowed:
        raise InputError(f"unknown style {style!r}; use one of {', '.join(STYLES)}", source, field)
    return style


def check_hit(hit: str, source: str = "property", field: str | None = "hit") -> str:
    if hit not in HITS:
        raise InputError(f"unknown hit rule {hit!r}; use one of {', '.join(HITS)}", source, field)
    return hit


def check_dot_shape(shape: str, source: str = "property",
                    field: str | None = "dot_shape") -> str:
    if shape not in DOT_SHAPES:
        raise InputError(f"unknown dot shape {shape!r}; use one of {', '.join(DOT_SHAPES)}",
                         source, field)
    return shape


def uses_texture(style: str) -> bool:
    return style in ("stipple", "color-stipple")


def samples_texture(style: str) -> bool:
    """Whether a program of ``style`` reads the tone texture (the stipple styles and the
    vector export's dot decision)."""
    return uses_texture(style) or style == DOT_DECISION_STYLE


def shader_defines(style: str, specular: bool = False, two_sided: bool = True,
                   orthographic: bool = False, blend: bool | str = False, hit: str = DEFAULT_HIT,
                   tone: Tone | None = None, round_dots: bool = False) -> tuple[str, ...]:
    """The sorted ``#define`` names one program of ``style`` needs (GL-free, testable);
    ``tone`` (a ``render.tone.Tone`` or None) adds its own (``tone.shader_defines``)."""
    # circle: it loads pystipple.render, whose __init__ imports this one
    from .tone import shader_defines as tone_defines

    check_style(style, measurement=True)
    check_hit(hit)
    defines = set(tone_defines(tone))
    if style != "shade":
        defines.add("CUBE_MAPPING")
    if style == "color-stipple":
        defines.add("COLOR")
    if blend and samples_texture(style):
        defines.add("LEVEL_BLEND")
    if style == DOT_DECISION_STYLE:
        defines.add("DOT_DECISION")
    if specular:
        defines.add("SPECULAR")
    if two_sided:
        defines.add("TWO_SIDED")
    if orthographic:
        defines.add("ORTHOGRAPHIC")
    if hit != "clamp" and style != "shade":
        defines.add("HIT_" + hit.upper())
    if round_dots and uses_texture(style):
        defines.add("ROUND_DOTS")
    return tuple(sorted(defines))
