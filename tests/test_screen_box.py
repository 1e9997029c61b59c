"""The rectangle a frame's surfaces can cover, which the vector passes are limited to."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh import Mesh
from pystipple.render.tiles import split
from pystipple.render.renderer import Renderer
from pystipple.output.vector import render_stipples
from pystipple.render.gl.vector import render_underlay
from pystipple.render.screen_box import MARGIN_PX, covered_box


def moved(mesh, offset, scale=1.0, name=None):
    return Mesh(mesh.vertices * scale + np.asarray(offset, dtype=np.float64), mesh.faces,
                mesh.normals, name or mesh.name)


def extent(mask):
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return cols[0], rows[0], cols[-1] + 1, rows[-1] + 1


@pytest.mark.parametrize("orthographic", [False, True])
@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (4.0e4, -3.0e4, 2.0e4)])
def test_box_holds_every_covered_pixel_and_little_more(window, sphere, orthographic, offset):
    r = Renderer()
    r.add_actor(moved(sphere, offset, 0.4), style="stipple", name="small")
    r.add_actor(moved(sphere, np.add(offset, (0.9, 0.3, 0.0)), 0.2), style="shade", name="side")
    r.camera.orthographic = orthographic
    r.reset_camera()
    r.camera.azimuth(25.0)
    mask = window.render_attributes(r)["mask"]
    box = covered_box(r, window.width, window.height)
    left, top, right, bottom = extent(mask)
    assert box[0] <= left and box[1] <= top and box[2] >= right and box[3] >= bottom
    # the vertices' hull of a fine sphere is its outline: a margin and a pixel at most
    slack = MARGIN_PX + 1
    assert left - box[0] <= slack and top - box[1] <= slack
    assert box[2] - right <= slack and box[3] - bottom <= slack


def test_box_is_the_image_when_a_vertex_is_behind_the_eye_and_empty_when_nothing_shows(
        window, sphere):
    r = Renderer()
    r.add_actor(sphere, style="stipple")
    r.reset_camera()
    r.camera.position = r.camera.focal_point.copy() + np.array([0.0, 0.0, 0.3])  # inside
    assert covered_box(r, window.width, window.height) == (0, 0, window.width, window.height)
    r.actors[0].visible = False
    assert covered_box(r, window.width, window.height) == (0, 0, 0, 0)
    assert render_stipples(window, r, window.width, window.height).dot_count == 0
    r.actors[0].visible = True
    r.reset_camera()
    away = r.camera.position - r.camera.focal_point  # looking away from the sphere
    r.camera.focal_point = r.camera.position + away
    assert covered_box(r, window.width, window.height) in [(0, 0, 0, 0),
                                                           (0, 0, window.width, window.height)]


def test_split_over_a_box_tiles_only_the_box():
    rows = split(100, 80, 32, box=(10, 5, 75, 70))
    tiles = [t for row in rows for t in row]
    covered = np.zeros((80, 100), dtype=int)
    for t in tiles:
        covered[t.top:t.top + t.height, t.left:t.left + t.width] += 1
        assert (t.image_width, t.image_height) == (100, 80)
    expected = np.zeros_like(covered)
    expected[5:70, 10:75] = 1
    assert np.array_equal(covered, expected)
    assert split(100, 80, 32, box=(7, 7, 7, 30)) == []
    with pytest.raises(InputError, match="box"):
        split(100, 80, 32, box=(0, 0, 101, 80))


def test_underlay_is_the_blank_render_cropped_to_where_it_is_not_background(window, sphere):
    r = Renderer()
    r.add_actor(moved(sphere, (0.0, 0.0, 0.0), 0.5), style="color-stipple",
                color=(0.8, 0.4, 0.3), opacity=0.5, name="context")
    r.add_actor(moved(sphere, (0.2, 0.1, 0.0), 0.2), style="shade", color=(0.9, 0.8, 0.2),
                name="focus")
    r.reset_camera()
    states = r.advance_levels(window.height)
    (left, top), crop = render_underlay(window, r, window.width, window.height, states=states)
    # the same blank render over the whole image, drawn without the box
    whole = render_underlay(window, r, window.width, window.height, states=states,
                            box=(0, 0, window.width, window.height))
    assert whole[0] == (left, top) and np.array_equal(whole[1], crop)
    background = np.round(255.0 * np.asarray(r.background)).astype(np.uint8)
    differs = np.any(crop != background, axis=-1)
    # tight: every edge row and column of the crop holds a pixel that is not background
    assert differs[0].any() and differs[-1].any() and differs[:, 0].any() and differs[:, -1].any()
    # stippled paper alone: no dot of the tone texture shows in the underlay
    assert len(np.unique(crop.reshape(-1, 3), axis=0)) < 400

