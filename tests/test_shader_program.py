import pytest

from pystipple.errors import ShaderError
from pystipple.render.gl.context import create_context
from pystipple.render.gl.program import ShaderProgram, numbered_excerpt, shader_dir, with_defines


def test_every_shader_is_glsl_120():
    files = sorted(shader_dir().glob("*.vert")) + sorted(shader_dir().glob("*.frag"))
    assert len(files) >= 4
    for path in files:
        first = next(line for line in path.read_text().splitlines()
                     if line.strip() and not line.startswith("//"))
        assert first.strip() == "#version 120", path.name


def test_defines_follow_version_and_keep_line_numbers():
    text = with_defines("#version 120\nvoid main() {}\n", {"COLOR": None, "N": 3})
    lines = text.splitlines()
    assert lines[0] == "#version 120" and "#define COLOR" in lines and "#define N 3" in lines
    assert lines[3] == "#line 1"


def test_defines_change_the_active_uniforms():
    with create_context():
        plain = ShaderProgram("surface.vert", "stipple.frag", {"CUBE_MAPPING": None})
        color = ShaderProgram("surface.vert", "stipple.frag",
                              {"CUBE_MAPPING": None, "COLOR": None, "LEVEL_BLEND": None})
        assert "paper_color" not in plain.uniforms and "paper_color" in color.uniforms
        assert "blend_weight" in color.uniforms and "blend_weight" not in plain.uniforms


def test_compile_error_points_at_the_source_line(tmp_path, monkeypatch):
    bad = "#version 120\nvarying float v_intensity;\nvoid main()\n{\n    gl_FragColor = vec4(undefined_name);\n}\n"
    (tmp_path / "bad.frag").write_text(bad)
    for name in ("surface.vert",):
        (tmp_path / name).write_text((shader_dir() / name).read_text())
    import pystipple.render.gl.program as sp

    monkeypatch.setattr(sp, "shader_dir", lambda: tmp_path)
    sp.shader_source.cache_clear()
    try:
        with create_context():
            with pytest.raises(ShaderError) as info:
                ShaderProgram("surface.vert", "bad.frag", {"SPECULAR": None})
    finally:
        sp.shader_source.cache_clear()
    message = str(info.value)
    assert "fragment shader bad.frag" in message and "SPECULAR" in message
    assert "undefined_name" in message
    assert "   5 |     gl_FragColor = vec4(undefined_name);" in message


def test_numbered_excerpt_reads_mesa_and_nvidia_logs():
    lines = [f"line {k}" for k in range(1, 11)]
    assert "   4 | line 4" in numbered_excerpt(lines, "0:4(12): error: x", context=0)
    assert "   7 | line 7" in numbered_excerpt(lines, "0(7) : error C1008: y", context=0)
