import numpy as np
import pytest
from PIL import Image

from pystipple.errors import InputError
from pystipple.texture.tone_texture import ToneTexture, bayer_texture, grey_to_level, level_to_grey


def test_bayer_texture_follows_the_paper_layout():
    t = bayer_texture(16, 8)
    assert t.size == 16 and t.tones == 8
    coverage = t.coverage()
    assert coverage[0] == 0.0 and np.all(np.diff(coverage) > 0)  # tone 0 is white
    lv = t.levels
    # darker tones hold every dot of brighter ones: a dot's level is its first black tone
    for tone in range(1, 8):
        assert np.count_nonzero(lv <= tone) == round(coverage[tone] * 256)


def test_grey_encoding_orders_tones():
    levels = np.array([1, 2, 7, np.iinfo(np.int32).max])
    grey = level_to_grey(levels, 8)
    assert grey[0] > grey[1] > grey[2] > 0 and grey[3] == 0
    assert np.array_equal(grey_to_level(grey, 8), levels)


def test_png_round_trip(tmp_path):
    t = bayer_texture(32, 6)
    path = t.save(tmp_path / "t.png")
    back = ToneTexture.load(path)
    assert back.tones == 6 and np.array_equal(back.grey, t.grey)


@pytest.mark.parametrize("shape, message", [((16, 32), "square"), ((12, 12), "power of two")])
def test_bad_texture_png(tmp_path, shape, message):
    path = tmp_path / "bad.png"
    Image.fromarray(np.zeros(shape, np.uint8)).save(path)
    with pytest.raises(InputError) as info:
        ToneTexture.load(path)
    assert str(path) in str(info.value) and message in str(info.value)


def test_colour_and_corrupt_texture_png(tmp_path):
    colour = tmp_path / "colour.png"
    rgb = np.zeros((16, 16, 3), np.uint8)
    rgb[..., 0] = 200
    Image.fromarray(rgb).save(colour)
    with pytest.raises(InputError, match="grey"):
        ToneTexture.load(colour)
    corrupt = tmp_path / "corrupt.png"
    corrupt.write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(InputError, match="cannot read"):
        ToneTexture.load(corrupt)
