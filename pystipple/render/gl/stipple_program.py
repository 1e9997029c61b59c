"""Pystipple's shading programs and tone texture, bound in the current GL context.

This is also the entry point for programs that draw with their own GL code
(immediate mode, client arrays, VBOs or display lists): make a context,
create a ``StippleProgram``, ``bind()`` it, call ``set_object_uniforms``
for each object, draw, and ``unbind()``.  Programs and textures are cached
per context, so creating many ``StippleProgram`` objects compiles once.
"""

import numpy as np

from . import context as gl_context
from ...errors import InputError
from ..lighting import Light, Material
from .program import ShaderProgram
from ...texture.tone_texture import ToneTexture, default_texture
from ..cube_mapping import HITS, MIN_INTENSITY, TONE_TOLERANCE

STYLES = ("shade", "stipple", "color-stipple")
_FRAGMENT = {"shade": "shade.frag", "stipple": "stipple.frag", "color-stipple": "stipple.frag",
             "attributes": "attributes.frag"}

_programs = {}  # context key -> {(style, defines): ShaderProgram}
_textures = {}  # context key -> {texture bytes: GL texture name}


def cube_offset(shift, cube_size):
    """mod(shift, cube_size) in float64: where the anchor sits in its cube."""
    a = np.asarray(shift, dtype=np.float64)
    return a - cube_size * np.floor(a / cube_size)


def _forget(key):
    from OpenGL import GL

    for program in _programs.pop(key, {}).values():
        program.delete()
    names = list(_textures.pop(key, {}).values())
    if names:
        GL.glDeleteTextures(names)


def _context_cache(store):
    key = gl_context.current_context_key()
    if key not in _programs and key not in _textures:
        gl_context.on_close(key, lambda: _forget(key))
    return store.setdefault(key, {})


def program(style, defines):
    """The compiled program for a style and feature set in the current context."""
    cache = _context_cache(_programs)
    cache_key = (style, tuple(sorted(defines)))
    if cache_key not in cache:
        cache[cache_key] = ShaderProgram("surface.vert", _FRAGMENT[style], dict.fromkeys(defines))
    return cache[cache_key]


def gl_texture(texture):
    """The GL texture holding ``texture``'s grey levels in the current context."""
    from OpenGL import GL

    cache = _context_cache(_textures)
    key = (texture.size, texture.grey.tobytes())
    name = cache.get(key)
    if name is None:
        name = int(GL.glGenTextures(1))
        GL.glBindTexture(GL.GL_TEXTURE_2D, name)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST)
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST)
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE)
        GL.glTexParameteri(GL.GL_TEXTURE_2D, GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_LUMINANCE8, texture.size, texture.size, 0,
                        GL.GL_LUMINANCE, GL.GL_UNSIGNED_BYTE, np.ascontiguousarray(texture.grey))
        cache[key] = name
    return name


class StippleProgram:
    """One configured surface program: a style plus the features it compiles in.

    ``style`` is ``stipple`` (black dots on white paper), ``color-stipple``
    (black dots on the object's colour and opacity) or ``shade`` (plain
    lit colour); ``attributes`` writes the mapping's inputs for measurement.
    Features not asked for are compiled out.
    """

    def __init__(self, style="stipple", texture=None, specular=False, two_sided=True,
                 orthographic=False, blend=False, hit="clamp"):
        if style not in STYLES + ("attributes",):
            raise InputError(f"unknown style {style!r}; use one of {', '.join(STYLES)}",
                             "property", "style")
        self.style = style
        self.texture = texture if texture is not None else default_texture()
        if not isinstance(self.texture, ToneTexture):
            raise InputError("expected a ToneTexture", "property", "texture")
        defines = []
        if style != "shade":
            defines.append("CUBE_MAPPING")
        if style == "color-stipple":
            defines.append("COLOR")
        if blend and style in ("stipple", "color-stipple"):
            defines.append("LEVEL_BLEND")
        if specular:
            defines.append("SPECULAR")
        if two_sided:
            defines.append("TWO_SIDED")
        if orthographic:
            defines.append("ORTHOGRAPHIC")
        if hit not in HITS:
            raise InputError(f"unknown hit rule {hit!r}; use one of {', '.join(HITS)}",
                             "property", "hit")
        if hit == "wrap" and style != "shade":
            defines.append("HIT_WRAP")
        self.defines = tuple(defines)
        self.program = program(style, self.defines)
        self._texture_name = gl_texture(self.texture) if style in ("stipple", "color-stipple") else None

    def bind(self, texture_unit=0):
        from OpenGL import GL

        self.program.use()
        if self._texture_name is not None:
            GL.glActiveTexture(GL.GL_TEXTURE0 + texture_unit)
            GL.glBindTexture(GL.GL_TEXTURE_2D, self._texture_name)
            self.program.set_uniforms(tone_texture=texture_unit,
                                      texture_size=float(self.texture.size),
                                      min_intensity=MIN_INTENSITY,
                                      tone_tolerance=TONE_TOLERANCE)
        return self

    def unbind(self):
        from OpenGL import GL

        GL.glUseProgram(0)

    def __enter__(self):
        return self.bind()

    def __exit__(self, *exc):
        self.unbind()

    def set_object_uniforms(self, cube_size=1.0, anchor=(0.0, 0.0, 0.0), grid_origin=None,
                            color=(1.0, 1.0, 1.0), opacity=1.0, dot_opacity=1.0, light=None,
                            material=None, blend_cube_size=None, blend_weight=0.0,
                            attribute_id=1):
        """Everything one object needs, in one call (the program must be bound).

        ``anchor`` is the point the vertex positions are relative to (zero for
        geometry drawn in its own coordinates).  The cube grid starts at
        ``grid_origin`` (default: the anchor), so a mesh moved anywhere keeps
        its pattern and float32 never sees large coordinates.
        """
        origin = anchor if grid_origin is None else grid_origin
        shift = np.asarray(anchor, dtype=np.float64) - np.asarray(origin, dtype=np.float64)
        light = light or Light()
        material = material or Material()
        values = dict(light_direction=tuple(light.unit_direction()),
                      ambient=material.ambient, diffuse=material.diffuse)
        if "SPECULAR" in self.defines:
            values.update(specular=material.specular, shininess=material.shininess)
        if self.style == "shade":
            values["surface_color"] = (*color, opacity)
        elif self.style == "attributes":
            values["attribute_id"] = float(attribute_id)
        elif self.style != "attributes":
            if not (np.isfinite(cube_size) and cube_size > 0):
                raise InputError(f"must be a positive finite number, got {cube_size}",
                                 "stipple program", "cube_size")
            values.update(cube_size=cube_size, cube_offset=tuple(cube_offset(shift, cube_size)),
                          dot_opacity=dot_opacity)
            if self.style == "color-stipple":
                values["paper_color"] = (*color, opacity)
            else:
                values["paper_opacity"] = opacity
            if "LEVEL_BLEND" in self.defines:
                other = blend_cube_size if blend_cube_size else cube_size
                values.update(blend_cube_size=other,
                              blend_cube_offset=tuple(cube_offset(shift, other)),
                              blend_weight=float(blend_weight))
        self.program.set_uniforms(**values)
