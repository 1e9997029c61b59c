"""Tone textures from any image Pillow reads: converted to 8-bit grey exactly, or refused."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from conftest import subprocess_env
from pystipple.errors import InputError
from pystipple.render.renderer import Renderer
from pystipple.render.lighting import Light
from pystipple.texture.tone_texture import ToneTexture, default_texture


@pytest.fixture(scope="module")
def grey():
    return np.array(default_texture().grey)


def render_with(window, sphere, texture):
    r = Renderer(texture=texture)
    r.add_actor(sphere, style="stipple", texture_screen_size=32.0)
    r.light = Light((0.4, 0.3, 1.0))
    r.reset_camera()
    return window.render(r)


def save_pillow(path, array, mode=None):
    Image.fromarray(array, mode=mode).save(path)
    return path


def copies(tmp_path, grey):
    """The default texture re-encoded as others would write it."""
    import tifffile

    g16 = grey.astype(np.uint16)
    rgb = np.repeat(grey[..., None], 3, axis=-1)
    palette = Image.fromarray(grey).convert("P")  # a grey palette
    palette.save(tmp_path / "palette.png")
    tifffile.imwrite(tmp_path / "tifffile16.tif", g16 * 257)  # an independent writer
    return {
        "16-bit png (g * 257)": save_pillow(tmp_path / "g257.png", g16 * 257),
        "16-bit png (g * 256)": save_pillow(tmp_path / "g256.png", g16 * 256),
        "16-bit tiff (tifffile)": tmp_path / "tifffile16.tif",
        "grey rgb": save_pillow(tmp_path / "rgb.png", rgb),
        "opaque rgba": save_pillow(tmp_path / "rgba.png",
                                   np.dstack([rgb, np.full_like(grey, 255)])),
        "opaque grey + alpha": save_pillow(tmp_path / "la.png",
                                           np.dstack([grey, np.full_like(grey, 255)]), "LA"),
        "grey palette": tmp_path / "palette.png",
        "8-bit tiff": save_pillow(tmp_path / "g8.tif", grey),
    }


def test_sixteen_bit_copy_renders_exactly_as_the_default(tmp_path, window, sphere, grey):
    path = save_pillow(tmp_path / "g16.png", grey.astype(np.uint16) * 257)
    with Image.open(path) as image:
        assert image.mode.startswith("I")  # really 16-bit
    loaded = ToneTexture.load(path)
    assert np.array_equal(loaded.grey, grey) and loaded.tones == default_texture().tones
    expected = render_with(window, sphere, default_texture())
    assert np.count_nonzero(expected[..., 0] < 128) > 500
    assert np.array_equal(render_with(window, sphere, loaded), expected)


def test_every_grey_encoding_loads_as_the_same_texture(tmp_path, grey):
    for what, path in copies(tmp_path, grey).items():
        loaded = ToneTexture.load(path)
        assert np.array_equal(loaded.grey, grey), what
        assert loaded.tones == default_texture().tones, what


def refusal(path):
    with pytest.raises(InputError) as err:
        ToneTexture.load(path)
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path))
    return text


def test_colour_and_transparency_are_refused_with_the_reason(tmp_path, grey):
    rgb = np.repeat(grey[..., None], 3, axis=-1)
    rgb[0, 0] = (200, 10, 10)
    assert "must be grey (R = G = B); 1 of 256 texels are coloured" in refusal(
        save_pillow(tmp_path / "rgb.png", rgb))
    Image.fromarray(rgb).convert("P", palette=Image.Palette.ADAPTIVE).save(tmp_path / "p.png")
    assert "coloured" in refusal(tmp_path / "p.png")
    alpha = np.full_like(grey, 255)
    alpha[3, 4] = 0
    assert "1 texels are transparent" in refusal(
        save_pillow(tmp_path / "rgba.png", np.dstack([np.repeat(grey[..., None], 3, -1), alpha])))


def test_ambiguous_or_lossy_encodings_are_refused(tmp_path, grey):
    assert "lossy" in refusal(save_pillow(tmp_path / "t.jpg", grey))
    assert "floating-point" in refusal(
        save_pillow(tmp_path / "f.tif", grey.astype(np.float32) / 255, "F"))
    small = save_pillow(tmp_path / "small16.png", grey.astype(np.uint16))  # 8-bit values in 16
    assert "every 16-bit grey value lies below 256 (largest 223)" in refusal(small)


def test_an_all_zero_texture_is_refused(tmp_path):
    text = refusal(save_pillow(tmp_path / "zero.png", np.zeros((16, 16), np.uint8)))
    assert "grey: every grey value is 0, so no texel turns black at any tone" in text
    text = refusal(save_pillow(tmp_path / "zero16.png", np.zeros((16, 16), np.uint16)))
    assert "no texel turns black" in text


def test_render_refuses_a_colour_texture_in_one_line(tmp_path):
    import trimesh

    mesh = tmp_path / "ball.stl"
    trimesh.creation.icosphere(2).export(mesh)
    rgb = np.zeros((16, 16, 3), np.uint8)
    rgb[..., 0] = 255
    texture = save_pillow(tmp_path / "red.png", rgb)
    out = tmp_path / "out.png"
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(mesh), "--texture",
                          str(texture), "-o", str(out)], capture_output=True, text=True,
                         env=subprocess_env())
    assert run.returncode == 2 and run.stderr.count("\n") == 1
    assert f"{texture}: mode: a tone texture must be grey" in run.stderr
    assert not out.exists()


def test_texture_output_must_be_png(tmp_path):
    with pytest.raises(InputError, match="a tone texture is written as PNG"):
        default_texture().save(tmp_path / "t.tif")
    assert list(tmp_path.iterdir()) == []
