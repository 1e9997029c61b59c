"""StippleProgram: one configured surface program and its tone texture, ready to bind.

This is also the entry point for programs that draw with their own GL code
(immediate mode, client arrays, VBOs or display lists): make a context,
create a ``StippleProgram``, ``bind()`` it, call ``set_object_uniforms``
for each object, draw, ``unbind()``, and ``release()`` it before the
context goes.  Pass ``resources`` (a ``GLResources`` of that context) to
share compiled programs between many StipplePrograms.

Tone from shape (``tone=Tone(...)``, see ``render.tone``): with an ``ao``
or ``curvature`` weight the program reads the per-vertex float attribute
``tone_shape`` (``render.tone.ATTRIBUTE``; its location is
``tone_location()``), the factor ``render.tone.shape_factor`` gives, e.g.
``mapper.tone_shape(tone)`` for a StippleMapper's vertices.  Feed it with
``glVertexAttribPointer`` / ``glEnableVertexAttribArray``; unfed, it
reads 1 (no change).  A ``depth`` weight needs ``depth_range`` in
``set_object_uniforms``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ...errors import InputError
from ...texture.tone_texture import ToneTexture, default_texture
from ..cube_mapping import MIN_INTENSITY, TONE_TOLERANCE, cube_offset
from ..lighting import Light, Material
from ..styles import DEFAULT_HIT, DOT_DECISION_STYLE, check_style, samples_texture, shader_defines
from ..tone import ATTRIBUTE as TONE_ATTRIBUTE, Tone, depth_scale

if TYPE_CHECKING:
    from .program import ShaderProgram
    from .resources import GLResources


class StippleProgram:
    """A style plus the features it compiles in, in one GL context: for drawing stippled
    geometry inside your own OpenGL program.

    Features not asked for are compiled out.  Bind it (``with program:``), set the
    per-object uniforms, draw with legacy GL built-ins (``gl_Vertex``, ``gl_Normal``), and
    release it before your context goes.

    Parameters
    ----------
    style : str, optional
        ``"stipple"`` (black dots on white paper), ``"color-stipple"`` (black dots on the
        object's colour and opacity) or ``"shade"`` (plain lit colour); ``"attributes"``
        and ``"dot-decision"`` write the mapping's inputs for measurement.
    texture : ToneTexture, optional
        Default the shipped texture.
    specular : bool, optional
        Compile the specular term in.
    two_sided : bool, optional
        Two-sided lighting.
    orthographic : bool, optional
        For a parallel projection.
    blend : bool or str, optional
        Compile level blending in (True or ``"octave"``).
    hit : str, optional
        ``"wrap"``, ``"clamp"`` or ``"bisector"``.
    resources : GLResources, optional
        The context's resources to share compiled programs with; default new ones for the
        current context.
    material : Material, optional
        Decides ``specular`` and ``two_sided`` itself.
    tone : Tone, dict or bool, optional
        Tone from shape terms to compile in.
    round_dots : bool, optional
        Print each dark texel as a disc (meant for 2 pixels per texel and more).

    Examples
    --------
    >>> import pystipple as ps
    >>> context = ps.create_context()  # or your own, current
    >>> program = ps.StippleProgram("stipple")
    >>> with program:
    ...     program.set_object_uniforms(cube_size=0.5, light=ps.Light((0.0, 0.0, 1.0)))
    ...     # your glBegin(GL_TRIANGLES) ... glEnd() here
    >>> program.release()
    >>> context.close()
    """

    def __init__(self, style: str = "stipple", texture: ToneTexture | None = None,
                 specular: bool = False, two_sided: bool = True, orthographic: bool = False,
                 blend: bool | str = False, hit: str = DEFAULT_HIT,
                 resources: GLResources | None = None, material: Material | None = None,
                 tone: Tone | dict[str, float] | bool | None = None,
                 round_dots: bool = False) -> None:
        check_style(style, measurement=True)
        if material is not None:  # a material decides its own lighting features
            if not isinstance(material, Material):
                raise InputError("expected a Material", "stipple program", "material")
            specular, two_sided = material.specular > 0.0, material.two_sided
        texture = texture if texture is not None else default_texture()
        if not isinstance(texture, ToneTexture):
            raise InputError("expected a ToneTexture", "property", "texture")
        defines = shader_defines(style, specular=specular, two_sided=two_sided,
                                 orthographic=orthographic, blend=blend, hit=hit,
                                 tone=Tone.of(tone), round_dots=round_dots)
        self._owned: GLResources | None = None
        if resources is None:
            from .resources import GLResources

            resources = self._owned = GLResources()  # adopts the caller's current context
        self._setup(resources, style, texture, defines)

    @classmethod
    def _made(cls, resources: GLResources, style: str, texture: ToneTexture,
              defines: tuple[str, ...]) -> StippleProgram:
        """Built by GLResources, which caches one per configuration."""
        self = cls.__new__(cls)
        self._owned = None
        self._setup(resources, style, texture, defines)
        return self

    def _setup(self, resources: GLResources, style: str, texture: ToneTexture,
               defines: tuple[str, ...]) -> None:
        self.resources = resources
        self.style = style
        self.texture = texture
        self.defines = defines
        self.program: ShaderProgram = resources.shader_for(style, defines)
        self._texture_unit = 0
        self._texture_name = resources.texture(texture) if samples_texture(style) else None

    def bind(self, texture_unit: int = 0) -> StippleProgram:
        self._texture_unit = texture_unit
        self.program.use()
        self._set_texture_uniforms()
        self._neutral_tone()
        return self

    def tone_location(self) -> int:
        """Location of the ``tone_shape`` attribute, or -1 when tone from shape is compiled out."""
        if "TONE_SHAPE" not in self.defines:
            return -1
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        return int(GL.glGetAttribLocation(self.program.handle, TONE_ATTRIBUTE))

    def _neutral_tone(self) -> None:
        """An unfed ``tone_shape`` reads 1, not GL's default 0 (which would be black)."""
        location = self.tone_location()
        if location >= 0:
            from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

            GL.glVertexAttrib1f(location, 1.0)

    def _set_texture_uniforms(self) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        texture_unit = self._texture_unit
        if self._texture_name is not None:
            GL.glActiveTexture(GL.GL_TEXTURE0 + texture_unit)
            GL.glBindTexture(GL.GL_TEXTURE_2D, self._texture_name)
            self.program.set_uniforms(tone_texture=texture_unit,
                                      texture_size=float(self.texture.size),
                                      min_intensity=MIN_INTENSITY,
                                      tone_tolerance=TONE_TOLERANCE)

    def _match_material(self, material: Material) -> None:
        """Switch to the program variant ``material`` needs (specular, two-sided), bound."""
        features = set(self.defines) - {"SPECULAR", "TWO_SIDED"}
        if material.specular > 0.0:
            features.add("SPECULAR")
        if material.two_sided:
            features.add("TWO_SIDED")
        wanted = tuple(sorted(features))
        if wanted != self.defines:
            self.defines = wanted
            self.program = self.resources.shader_for(self.style, wanted)
            self.program.use()
            self._set_texture_uniforms()
            self._neutral_tone()

    def unbind(self) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        GL.glUseProgram(0)

    def release(self) -> None:
        """Free what this program made for itself (nothing when it shares ``resources``)."""
        if self._owned is not None:
            self._owned.release()

    def __enter__(self) -> StippleProgram:
        return self.bind()

    def __exit__(self, *exc: object) -> None:
        self.unbind()

    def set_object_uniforms(self, cube_size: float = 1.0,
                            anchor: npt.ArrayLike = (0.0, 0.0, 0.0),
                            grid_origin: npt.ArrayLike | None = None,
                            color: Sequence[float] = (1.0, 1.0, 1.0), opacity: float = 1.0,
                            dot_opacity: float = 1.0, light: Light | None = None,
                            material: Material | None = None,
                            blend_cube_size: float | None = None, blend_weight: float = 0.0,
                            attribute_id: int = 1,
                            tone: Tone | dict[str, float] | bool | None = None,
                            depth_range: tuple[float, float] | None = None) -> None:
        """Everything one object needs, in one call (the program must be bound).

        ``anchor`` is the point the vertex positions are relative to (zero for
        geometry drawn in its own coordinates).  The cube grid starts at
        ``grid_origin`` (default: the anchor), so a mesh moved anywhere keeps
        its pattern and float32 never sees large coordinates.
        ``tone`` with a ``depth`` weight fades towards the paper across
        ``depth_range`` (nearest, farthest eye-space distance:
        ``render.tone.depth_range`` of the scene's bounds).
        """
        origin = anchor if grid_origin is None else grid_origin
        shift = np.asarray(anchor, dtype=np.float64) - np.asarray(origin, dtype=np.float64)
        light = light or Light()
        if material is None:
            material = Material()
        else:  # honoured even when it differs from what the program was made with
            if not isinstance(material, Material):
                raise InputError("expected a Material", "stipple program", "material")
            self._match_material(material)
        values: dict[str, Any] = dict(light_direction=tuple(light.unit_direction()),
                                      ambient=material.ambient, diffuse=material.diffuse)
        if "SPECULAR" in self.defines:
            values.update(specular=material.specular, shininess=material.shininess)
        if "DEPTH_CUE" in self.defines:
            cue = Tone.of(tone)
            if cue is None or depth_range is None:
                raise InputError("a program with depth cueing needs tone and depth_range",
                                 "stipple program", "depth_range")
            values.update(depth_near=float(depth_range[0]), depth_scale=depth_scale(depth_range),
                          depth_weight=cue.depth)
        if self.style == "shade":
            values["surface_color"] = (*color, opacity)
        elif self.style == "attributes":
            values["attribute_id"] = float(attribute_id)
        else:
            if not (np.isfinite(cube_size) and cube_size > 0):
                raise InputError(f"must be a positive finite number, got {cube_size}",
                                 "stipple program", "cube_size")
            values.update(cube_size=cube_size, cube_offset=tuple(cube_offset(shift, cube_size)),
                          dot_opacity=dot_opacity)
            if self.style == "color-stipple":
                values["paper_color"] = (*color, opacity)
            elif self.style == DOT_DECISION_STYLE:
                values["attribute_id"] = float(attribute_id)
            else:
                values["paper_opacity"] = opacity
            if "LEVEL_BLEND" in self.defines:
                other = blend_cube_size if blend_cube_size else cube_size
                values.update(blend_cube_size=other,
                              blend_cube_offset=tuple(cube_offset(shift, other)),
                              blend_weight=float(blend_weight))
        self.program.set_uniforms(**values)


def configured_program(resources: GLResources, style: str, texture: ToneTexture,
                       defines: Sequence[str]) -> StippleProgram:
    """The StippleProgram for ``style``, ``texture`` and shader ``defines`` in the context of
    ``resources``, made once per configuration and kept with the resources."""
    key = ("stipple program", style, tuple(defines), texture.uid)
    return resources.shared(key, lambda: StippleProgram._made(resources, style, texture,
                                                              tuple(defines)))
