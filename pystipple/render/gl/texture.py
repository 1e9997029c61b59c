"""Tone textures in GL: 8-bit luminance, nearest texel, clamped at the edges."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ...texture.tone_texture import ToneTexture


def upload_tone_texture(tone_texture: ToneTexture) -> int:
    """A new texture name holding ``tone_texture.grey`` (the caller owns it)."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    name = int(GL.glGenTextures(1))
    GL.glBindTexture(GL.GL_TEXTURE_2D, name)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    for parameter, value in ((GL.GL_TEXTURE_MIN_FILTER, GL.GL_NEAREST),
                             (GL.GL_TEXTURE_MAG_FILTER, GL.GL_NEAREST),
                             (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE),
                             (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, parameter, value)
    size = tone_texture.size
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_LUMINANCE8, size, size, 0, GL.GL_LUMINANCE,
                    GL.GL_UNSIGNED_BYTE, np.ascontiguousarray(tone_texture.grey))
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return name
