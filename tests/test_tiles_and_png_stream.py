"""Tiled renders (off-axis cuts of one projection) and the streamed PNG writer."""

import io

import numpy as np
import pytest
from PIL import Image

from pystipple.errors import InputError
from pystipple.output.png_stream import PNGStream, write_png_bands
from pystipple.render.projection import to_pixels
from pystipple.render.tiles import split
from pystipple.render.camera import Camera
from pystipple.render.renderer import Renderer
from pystipple.render.gl.tiled import render_tiled
from pystipple.render.gl.window import OffscreenWindow
from pystipple.render.lighting import Material


def test_split_covers_the_image_once_with_uneven_edges():
    rows = split(96, 80, 32)
    assert [len(r) for r in rows] == [3, 3, 3]
    assert [r[0].height for r in rows] == [32, 32, 16]
    cover = np.zeros((80, 96), dtype=int)
    for row in rows:
        for t in row:
            cover[t.top:t.top + t.height, t.left:t.left + t.width] += 1
    assert np.all(cover == 1)
    with pytest.raises(InputError, match="tile width"):
        split(10, 10, 0)


@pytest.mark.parametrize("orthographic", [False, True])
def test_each_tile_projects_points_where_the_full_image_does(orthographic):
    # float64 twin of the cut: a point's pixel in a tile plus the tile's corner is its
    # pixel in the full image, far from the origin too.
    cam = Camera(position=(1e5 + 3.0, -2e5, 7.0), focal_point=(1e5, -2e5, 0.0),
                 orthographic=orthographic)
    cam.near, cam.far = 0.5, 50.0
    width, height = 97, 61
    full = cam.projection_matrix(width / height) @ cam.view_matrix()
    points = np.random.default_rng(1).normal([1e5, -2e5, 0.0], 1.5, (500, 3))
    expect = to_pixels(full, points, width, height)
    assert np.isfinite(expect).all()
    for row in split(width, height, 20, 13):
        for t in row:
            cut = t.crop(cam.projection_matrix(width / height)) @ cam.view_matrix()
            got = to_pixels(cut, points, t.width, t.height)
            np.testing.assert_allclose(got[:, 0] + t.left, expect[:, 0], atol=1e-7)
            np.testing.assert_allclose(got[:, 1] + t.top, expect[:, 1], atol=1e-7)
            np.testing.assert_allclose(got[:, 2], expect[:, 2], atol=1e-9)


@pytest.mark.parametrize("orthographic", [False, True])
def test_tiled_render_equals_the_single_render(sphere, torus, orthographic):
    r = Renderer()
    r.add_actor(sphere, style="stipple", material=Material(specular=0.4, shininess=10))
    r.add_actor(torus, style="color-stipple", color=(0.8, 0.3, 0.2), opacity=0.5)
    r.camera.orthographic = orthographic
    r.reset_camera()
    r.camera.elevation(30).azimuth(20).zoom(1.3)
    with OffscreenWindow(96, 80) as w:
        single = w.render(r)[..., :3]
        states = [a.last_state for a in r.actors]
        assert (single < 128).sum() > 500  # dots present
        for side in (32, 17):  # 32 leaves a 16-row last band; 17 leaves odd edges everywhere
            tiled = render_tiled(w, r, 96, 80, side)
            assert np.array_equal(tiled, single)
            assert [a.last_state for a in r.actors] == states


def test_stream_png_reads_back_with_pillow_and_keeps_text(tmp_path):
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (203, 150, 3), dtype=np.uint8)
    out = tmp_path / "big.png"
    text = {"Title": "Leber – Gefäße", "Software": "pystipple 0.1.0"}
    write_png_bands(out, 150, 203, (image[i:i + 64] for i in range(0, 203, 64)), text)
    with Image.open(out) as png:
        png.load()
        assert png.mode == "RGB" and png.size == (150, 203)
        assert np.array_equal(np.asarray(png), image)
        assert png.text == text


def test_stream_png_refuses_missing_and_extra_rows(tmp_path):
    f = io.BytesIO()
    png = PNGStream(f, 4, 3)
    png.write_rows(np.zeros((2, 4, 3), np.uint8))
    with pytest.raises(InputError, match="only 2 of 3 rows"):
        png.close()
    with pytest.raises(InputError, match="exceed"):
        png.write_rows(np.zeros((2, 4, 3), np.uint8))
    out = tmp_path / "never.png"
    with pytest.raises(InputError):
        write_png_bands(out, 4, 3, [np.zeros((1, 4, 3), np.uint8)])
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_tiled_lines_use_the_whole_image_height(sphere, torus):
    # Line lengths (min_length) and depth pulls are in pixels of the image: a tile must not
    # work them out from its own height, or lines change from tile to tile.
    from pystipple.render.lines import Lines

    r = Renderer()
    r.add_actor(sphere, style="stipple", lines=Lines(crease_angle=30.0, min_length=20.0))
    r.add_actor(torus, style="stipple", lines=Lines(min_length=20.0))
    r.reset_camera()
    r.camera.elevation(30).azimuth(20).zoom(1.3)
    with OffscreenWindow(96, 80) as w:
        single = w.render(r)[..., :3]
        tiled = render_tiled(w, r, 96, 80, 17)
    dark = single.max(axis=2) < 60
    differ = np.any(tiled != single, axis=2)
    assert dark.sum() > 300
    # Left: the joint dots (wide GL points) whose centre lies in the next tile, which GL
    # clips whole; with tile heights the lines themselves differ (264 of 952 pixels here).
    assert differ.sum() <= 0.02 * dark.sum(), differ.sum()
