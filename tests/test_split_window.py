"""Sort-last rendering: parts drawn by two contexts on two threads, merged by depth."""

import numpy as np
import pytest

from pystipple.geometry.mesh import Mesh
from pystipple.render.compositing import composite_by_depth
from pystipple.render.renderer import Renderer
from pystipple.render.gl.split_window import SplitWindow
from pystipple.render.gl.window import OffscreenWindow
from pystipple.render.mapper import StippleMapper


def test_composite_takes_the_nearest_part_and_the_first_on_ties():
    a = np.zeros((2, 2, 4), np.uint8)
    b = np.full((2, 2, 4), 9, np.uint8)
    da = np.array([[0.5, 0.2], [1.0, 0.3]], np.float32)
    db = np.array([[0.4, 0.2], [0.9, 1.0]], np.float32)
    image, depth = composite_by_depth([a, b], [da, db])
    assert image[..., 0].tolist() == [[9, 0], [9, 0]]
    assert np.allclose(depth, [[0.4, 0.2], [0.9, 0.3]])


@pytest.mark.parametrize("parts", [2, 3])
def test_part_ranges_cover_every_triangle_once(torus, parts):
    mapper = StippleMapper(torus)
    seen = np.zeros(torus.face_count, int)
    for k in range(parts):
        first, count = mapper.part_ranges(None, k, parts)
        for f, c in zip(first, count):
            seen[f:f + c] += 1
    assert np.all(seen == 1)
    culled = mapper.draw_ranges(cull_eye=np.array([0.0, 0.0, 5.0]))
    total = sum(int(mapper.part_ranges(culled, k, parts)[1].sum()) for k in range(parts))
    assert total == int(culled[1].sum())


def _scene(sphere, torus, style):
    r = Renderer()
    r.add_actor(torus, style=style)
    r.add_actor(Mesh(sphere.vertices * 0.5 + [0.3, 0.0, 0.2], sphere.faces), style="shade",
                color=(0.9, 0.2, 0.2))
    r.reset_camera()
    return r


@pytest.mark.parametrize("style", ["stipple", "color-stipple"])
def test_split_frames_equal_the_single_context_frames(sphere, torus, style):
    single, split = _scene(sphere, torus, style), _scene(sphere, torus, style)
    with OffscreenWindow(96, 80) as one, SplitWindow(96, 80, parts=2) as two:
        assert two.splits(split)
        for step in range(4):  # a zoom: the levels advance once per frame in both
            for r in (single, split):
                r.camera.azimuth(17.0).zoom(1.3)
            expected, got = one.render(single), two.render(split)
            assert np.array_equal(expected, got), f"frame {step}"
            assert [f["level"] for f in split.last_frame] == [f["level"] for f in single.last_frame]
            assert [f["drawn_faces"] for f in split.last_frame] == \
                [f["drawn_faces"] for f in single.last_frame]


def test_translucent_scenes_are_drawn_whole(sphere, torus):
    r = _scene(sphere, torus, "stipple")
    r.actors[0].property = r.actors[0].property.replace(opacity=0.5)
    with OffscreenWindow(64) as one, SplitWindow(64, parts=2) as two:
        assert not two.splits(r)
        expected = one.render(r)
        r.reset_camera()
        assert np.array_equal(two.render(r), expected)
