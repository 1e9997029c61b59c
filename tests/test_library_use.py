"""Pystipple's program inside a GL program the caller wrote (immediate mode)."""

import numpy as np
import pytest

from pystipple.render import cube_mapping as cm
from pystipple.render.gl.context import create_context
from pystipple.render.lighting import Light, Material
from pystipple.render.gl.stipple_program import StippleProgram
from pystipple.texture.tone_texture import bayer_texture

from conftest import caller_view


def test_immediate_mode_quad_is_the_tiled_texture():
    size = 64
    with create_context():
        from OpenGL import GL

        caller_view(GL, size, (0.5, 0.5, 0.5, 1), 4, 4)  # 4 units over 64 px: cube edge 1 = 16 px
        texture = bayer_texture()
        program = StippleProgram("stipple", texture)
        with program:
            program.set_object_uniforms(cube_size=1.0, light=Light((0, 0, 1)),
                                        material=Material(diffuse=0.6))
            GL.glBegin(GL.GL_QUADS)
            GL.glNormal3f(0, 0, 1)
            for x, y in ((0, 0), (4, 0), (4, 4), (0, 4)):
                GL.glVertex3f(x, y, 0)
            GL.glEnd()
        pixels = GL.glReadPixels(0, 0, size, size, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE)
        image = np.frombuffer(pixels, np.uint8).reshape(size, size, 4)  # bottom row first
    dark = image[..., 0] < 128
    expected = np.tile(texture.grey / 255.0 >= 0.6 - cm.TONE_TOLERANCE, (4, 4))
    assert np.array_equal(dark, expected)


def test_programs_are_compiled_once_per_context_and_freed_with_it():
    from OpenGL import GL

    with create_context() as first:
        res = first.resources
        texture = bayer_texture()
        a = StippleProgram("stipple", texture, resources=res)
        b = StippleProgram("stipple", texture, resources=res)
        c = StippleProgram("color-stipple", texture, resources=res)
        assert a.program is b.program and a.program is not c.program
        assert res.compiles == 2 and res.counts()["textures"] == 1
        StippleProgram("stipple", bayer_texture(), resources=res)  # new content: one more upload
        assert res.compiles == 2 and res.counts()["textures"] == 2
        handle = a.program.handle
        with create_context() as second:
            d = StippleProgram("stipple", bayer_texture(), resources=second.resources)
            assert d.program is not a.program and second.resources.compiles == 1
        assert second.resources.released
        first.make_current()
        assert GL.glIsProgram(handle)
    assert first.resources.released and res.counts() == dict.fromkeys(res.counts(), 0)


def test_a_program_of_its_own_is_freed_by_release():
    from OpenGL import GL

    with create_context():
        program = StippleProgram("stipple", bayer_texture())
        handle, texture = program.program.handle, program._texture_name
        assert GL.glIsProgram(handle) and GL.glIsTexture(texture)
        program.release()
        assert not GL.glIsProgram(handle) and not GL.glIsTexture(texture)


def test_unknown_uniform_is_an_error():
    from pystipple.errors import ShaderError

    with create_context():
        program = StippleProgram("stipple", bayer_texture())
        program.bind()
        with pytest.raises(ShaderError, match="cube_sise"):
            program.program.set_uniforms(cube_sise=1.0)
        # declared but compiled out (no LEVEL_BLEND): skipped, not an error
        program.program.set_uniforms(blend_weight=0.5)


def test_a_program_with_its_own_osmesa_context_uses_the_library():
    """A caller that set up PyOpenGL and OSMesa itself, before importing pystipple."""
    import subprocess
    import sys

    from conftest import subprocess_env

    code = """
import os
os.environ["PYOPENGL_PLATFORM"] = "osmesa"
from OpenGL import GL, arrays, osmesa
ctx = osmesa.OSMesaCreateContextAttribs(arrays.GLintArray.asArray([
    osmesa.OSMESA_FORMAT, osmesa.OSMESA_RGBA, osmesa.OSMESA_PROFILE, osmesa.OSMESA_COMPAT_PROFILE, 0]), None)
buf = arrays.GLubyteArray.zeros((32, 32, 4))
assert osmesa.OSMesaMakeCurrent(ctx, buf, GL.GL_UNSIGNED_BYTE, 32, 32)
from pystipple.render.gl.stipple_program import StippleProgram
from pystipple.texture.tone_texture import bayer_texture
from pystipple.render.lighting import Light, Material
GL.glMatrixMode(GL.GL_PROJECTION); GL.glLoadIdentity(); GL.glOrtho(0, 2, 0, 2, -1, 1)
GL.glMatrixMode(GL.GL_MODELVIEW); GL.glLoadIdentity()
GL.glClearColor(0.5, 0.5, 0.5, 1); GL.glClear(GL.GL_COLOR_BUFFER_BIT)
program = StippleProgram("stipple", bayer_texture())
with program:
    program.set_object_uniforms(cube_size=1.0, light=Light((0, 0, 1)), material=Material(diffuse=0.6))
    GL.glBegin(GL.GL_TRIANGLES)
    GL.glNormal3f(0, 0, 1)
    for x, y in ((0, 0), (2, 0), (2, 2), (0, 0), (2, 2), (0, 2)):
        GL.glVertex3f(x, y, 0)
    GL.glEnd()
GL.glFinish()
import numpy as np
from pystipple.render.cube_mapping import TONE_TOLERANCE
dark = np.asarray(buf)[..., 0] < 128  # bottom row first, like the texture's t axis
expected = np.tile(bayer_texture().grey / 255.0 >= 0.6 - TONE_TOLERANCE, (2, 2))
print(bool(np.array_equal(dark, expected)), int(dark.sum()))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env())
    assert out.returncode == 0, out.stderr
    same, dots = out.stdout.split()
    assert same == "True" and int(dots) > 0  # the tone texture, tiled at the cube size
