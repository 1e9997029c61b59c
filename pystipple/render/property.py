"""Property: how an actor looks; frozen and validated when made (``replace()`` for variants)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from ..errors import InputError
from ..texture.tone_texture import ToneTexture
from .color import check_color
from .lighting import Material
from .lines import Lines
from .styles import (DEFAULT_DOT_SHAPE, DEFAULT_HIT, ROUND_DOT_MIN_PX, check_dot_shape,
                     check_hit, check_style, uses_texture)
from .tone import Tone

if TYPE_CHECKING:
    from .cube_size import CubeState

# True, False or "octave" (cube_size.CubeLevels); None: the default for the use
Blend = bool | str | None
# A pixel error (render.lod), "auto", "off" or None (off)
Lod = float | Literal["auto", "off"] | None

BLENDS = (None, True, False, "octave")


def check_lod(value: Any, where: str = "property", field: str = "lod") -> Lod:
    """None (unset: off), "off", "auto", or a positive number of pixels (a float)."""
    if value is None or value == "auto":
        return value
    if value == "off" or value is False:
        return "off"
    # circle: it loads pystipple.render, whose __init__ imports this one
    from .lod import check_epsilon

    return check_epsilon(value, where, field)


@dataclass(frozen=True)
class Property:
    """How an actor is drawn: style, colour and opacities, material, texture, cube size, lines,
    tone and level of detail (frozen and validated; ``replace`` makes a variant).

    Parameters
    ----------
    style : str, optional
        ``"stipple"`` (black dots on white paper), ``"color-stipple"`` (black dots on the
        structure's colour) or ``"shade"`` (plain lit colour).
    color : tuple of 3 float, optional
        RGB in [0, 1]; default white.
    opacity : float, optional
        Opacity of the surface (its paper), in [0, 1].
    dot_opacity : float, optional
        Opacity of its dots, in [0, 1].
    material : Material, optional
        Reflection coefficients; default ``Material()``.
    texture : ToneTexture, optional
        The tone texture; None: the renderer's.
    texture_screen_size : float, optional
        Pixels one texture covers on screen (T_s); None: 1 pixel per texel.
    cube_size : float, optional
        A fixed cube edge in world units (mm for medical data); None: automatic.
    start_cube_size : float, optional
        The automatic edge's first value in world units, instead of T_s mapped back.
    blend : bool or "octave", optional
        Blend cube levels near a split or merge (True), over the whole octave ("octave")
        or not (False); None: True, "octave" in a zooming sequence.
    grid_origin : tuple of 3 float, optional
        Where the cube grid starts, in world units; None: the mesh's anchor.
    hit : str, optional
        Where the view ray meets the cube side: ``"wrap"``, ``"clamp"`` or
        ``"bisector"``.
    lines : Lines, dict or bool, optional
        Silhouettes and feature lines; None: no line pass.
    tone : Tone, dict or bool, optional
        Tone from shape; None: reflection only.
    dot_shape : str, optional
        ``"round"`` or ``"square"`` dots (at 2 pixels per texel and more).
    lod : float, "auto" or "off", optional
        Levels of detail: the largest error in pixels a simplified level may show,
        ``"auto"``, or None / ``"off"`` for every face.

    Examples
    --------
    >>> import pystipple as ps
    >>> glass = ps.Property(style="color-stipple", color=(0.8, 0.5, 0.4), opacity=0.5)
    >>> glass.translucent
    True
    >>> glass.replace(opacity=1.0).translucent, glass.opacity
    (False, 0.5)
    """

    style: str = "stipple"
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    opacity: float = 1.0
    dot_opacity: float = 1.0
    material: Material = field(default_factory=Material)
    texture: ToneTexture | None = None  # None: the renderer's texture
    texture_screen_size: float | None = None  # T_s in px; None: 1 px per texel (sequences: 2)
    cube_size: float | None = None  # fixed cube edge in object units; None: automatic
    # The automatic edge's first value (object units) instead of T_s mapped back on the
    # first frame; levels split and merge from it.  None: inverse mapping.
    start_cube_size: float | None = None
    # Blend levels near a split or merge (True), over the whole octave ("octave",
    # see cube_size), or not (False); None: True, and "octave" in a zooming
    # frame sequence (analysis.animation.sequence_property).
    blend: Blend = None
    # where the cube grid starts; None: the mesh's anchor
    grid_origin: tuple[float, float, float] | None = None
    hit: str = DEFAULT_HIT  # where the line meets the cube side: see styles.HITS
    lines: Lines | None = None  # silhouettes and feature lines; None: no line pass
    # tone from shape (occlusion, curvature, depth); None: reflection only
    tone: Tone | None = None
    dot_shape: str = DEFAULT_DOT_SHAPE  # "round" or "square" at 2 px per texel and more
    # Levels of detail: the largest error in pixels a simplified level may show (see
    # render.lod), "auto" (actor.AUTO_LOD for meshes with many faces per covered pixel:
    # the command line's and scenes' default), or None / "off": every face, as before.
    lod: Lod = None

    def __post_init__(self) -> None:
        check_style(self.style)
        object.__setattr__(self, "lines", Lines.of(self.lines))
        object.__setattr__(self, "tone", Tone.of(self.tone))
        check_hit(self.hit)
        check_dot_shape(self.dot_shape)
        object.__setattr__(self, "lod", check_lod(self.lod))
        object.__setattr__(self, "color", check_color(self.color))
        for name in ("opacity", "dot_opacity"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not 0.0 <= float(value) <= 1.0:
                raise InputError(f"must lie in [0, 1], got {value!r}", "property", name)
            object.__setattr__(self, name, float(value))
        if not isinstance(self.material, Material):
            raise InputError(f"expected a Material, got {type(self.material).__name__}",
                             "property", "material")
        if self.texture is not None and not isinstance(self.texture, ToneTexture):
            raise InputError(f"expected a ToneTexture, got {type(self.texture).__name__}",
                             "property", "texture")
        for name in ("texture_screen_size", "cube_size", "start_cube_size"):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not (math.isfinite(value) and value > 0):
                raise InputError(f"must be a positive number, got {value!r}", "property", name)
            object.__setattr__(self, name, float(value))
        if not any(self.blend is b or (self.blend == b and type(self.blend) is type(b))
                   for b in BLENDS):
            raise InputError(f"must be true, false, 'octave' or None, got {self.blend!r}", "property",
                             "blend")
        if self.grid_origin is not None:
            try:
                origin = tuple(float(c) for c in self.grid_origin)
            except (TypeError, ValueError):
                origin = ()
            if len(origin) != 3 or not all(math.isfinite(c) for c in origin):
                raise InputError(f"expected three finite numbers, got {self.grid_origin!r}",
                                 "property", "grid_origin")
            object.__setattr__(self, "grid_origin", origin)

    def replace(self, **changes: Any) -> Property:
        """A copy with ``changes`` applied (validated like a new one)."""
        return dataclasses.replace(self, **changes)

    @property
    def translucent(self) -> bool:
        if self.style == "shade":
            return self.opacity < 1.0
        return self.opacity < 1.0 or self.dot_opacity < 1.0

    def level_settings(self, texture_size: int
                       ) -> tuple[float, float | None, bool | str, float | None]:
        """What the per-actor cube levels are made from: a change here starts them afresh."""
        blend = True if self.blend is None else self.blend
        return (self.texture_screen_size or float(texture_size), self.cube_size, blend,
                self.start_cube_size)

    def round_dots(self, texture_size: int, state: CubeState) -> bool:
        """Whether this frame's dots are discs: asked for, and a texel spans at least
        ROUND_DOT_MIN_PX pixels by T_s, so that a zoom never flips the shape (a fixed
        cube edge without T_s is measured on ``state``, the frame's CubeState)."""
        if self.dot_shape != "round" or not uses_texture(self.style):
            return False
        screen = self.texture_screen_size
        if screen is None:  # one texel per pixel, or what the fixed edge shows now
            ratio = state.ratio if self.cube_size is not None else 1.0
            screen = texture_size * ratio
        return screen / texture_size >= ROUND_DOT_MIN_PX
