import math

import numpy as np
import pytest

from pystipple.render.camera import Camera
from pystipple.render.cube_size import CubeLevels
from pystipple.errors import InputError


def project(camera, point, width, height):
    p = np.append(point, 1.0)
    clip = camera.projection_matrix(width / height) @ camera.view_matrix() @ p
    ndc = clip[:3] / clip[3]
    return np.array([(ndc[0] + 1) * width / 2, (ndc[1] + 1) * height / 2])


@pytest.mark.parametrize("ortho", [False, True])
def test_world_per_pixel_is_the_inverse_of_projection(ortho):
    cam = Camera(position=(3, 2, 10), focal_point=(0, 0, 0), orthographic=ortho)
    cam.reset(np.array([[-1, -1, -1], [1, 1, 1]]))
    cam.azimuth(30).elevation(20)
    point = np.array([0.2, -0.1, 0.3])
    wpp = cam.world_per_pixel(point, 200)
    # A segment of one wpp, perpendicular to the view, projects to one pixel.
    right = np.cross(cam.direction_of_projection, cam.view_up)
    a, b = project(cam, point, 300, 200), project(cam, point + wpp * right, 300, 200)
    assert np.linalg.norm(b - a) == pytest.approx(1.0, rel=2e-3)


def test_azimuth_full_turn_and_elevation_keep_distance():
    cam = Camera(position=(0, 0, 5))
    start = cam.position.copy()
    for _ in range(12):
        cam.azimuth(30)
    assert np.allclose(cam.position, start)
    cam.elevation(89.0)
    assert cam.distance == pytest.approx(5.0)
    assert abs(cam.view_up @ cam.direction_of_projection) < 1e-9


def test_behind_camera_point_uses_the_near_plane():
    cam = Camera(position=(0, 0, 5))
    cam.near = 0.5
    wpp = cam.world_per_pixel((0, 0, 10), 100)
    assert math.isfinite(wpp) and wpp > 0
    assert wpp == pytest.approx(cam.world_per_pixel((0, 0, 4.5), 100))


def test_first_frame_uses_inverse_mapping():
    levels = CubeLevels(texture_screen_size=16)
    state = levels.update(0.01)
    assert state.cube_size == pytest.approx(0.16)
    assert state.level == 0 and state.ratio == pytest.approx(1.0)


def zoom_sequence(levels, factors, base_wpp=0.01):
    return [levels.update(base_wpp / f) for f in factors]


def test_split_past_one_and_a_half_and_merge_at_half():
    levels = CubeLevels(texture_screen_size=16)
    levels.update(0.01)
    s = levels.update(0.01 / 1.49)
    assert s.level == 0
    s = levels.update(0.01 / 1.51)
    assert s.level == 1 and s.cube_size == pytest.approx(0.08)
    # back out: stays split until the extent falls to half of T_s
    s = levels.update(0.01 / 1.2)
    assert s.level == 1
    s = levels.update(0.01 / 0.99)
    assert s.level == 0


def test_no_flicker_around_a_threshold():
    levels = CubeLevels(texture_screen_size=16)
    jitter = [1.0] + [1.5 + 0.01 * (-1) ** k for k in range(40)]
    states = zoom_sequence(levels, jitter)
    changes = sum(a.level != b.level for a, b in zip(states, states[1:]))
    assert changes == 1


def test_blending_is_continuous_through_switches_both_ways():
    levels = CubeLevels(texture_screen_size=16)
    levels.update(0.01)
    factors = list(np.geomspace(1, 40, 400)) + list(np.geomspace(40, 1 / 40, 800))
    states = zoom_sequence(levels, factors)

    def shown(state):  # effective log2 cube size on screen
        return (1 - state.blend_weight) * math.log2(state.cube_size) + \
            state.blend_weight * math.log2(state.blend_cube_size)

    values = [shown(s) for s in states]
    assert max(abs(a - b) for a, b in zip(values, values[1:])) < 0.1
    assert len({s.level for s in states}) > 8
    for s in states:
        assert 0.5 < s.ratio <= 1.5 and 0.0 <= s.blend_weight <= 1.0


def test_extreme_zoom_stays_finite():
    levels = CubeLevels(texture_screen_size=16)
    levels.update(1.0)
    for wpp in (1e-300, 1e300, float("nan"), float("inf"), 0.0, -1.0, 1e-12):
        s = levels.update(wpp)
        assert math.isfinite(s.cube_size) and s.cube_size > 0
        assert math.isfinite(s.blend_cube_size) and s.blend_cube_size > 0


def test_fixed_cube_size_never_changes():
    levels = CubeLevels(fixed_cube_size=0.3)
    assert {levels.update(w).cube_size for w in (1e-3, 1.0, 1e3)} == {0.3}


@pytest.mark.parametrize("kwargs", [dict(texture_screen_size=0), dict(split_ratio=0.9),
                                    dict(blend_band=1.6), dict(fixed_cube_size=-1.0)])
def test_bad_level_parameters(kwargs):
    with pytest.raises(InputError):
        CubeLevels(**kwargs)


# -- named views and fitting a box ------------------------------------------------------
def ndc(camera, points, aspect):
    p = np.c_[points, np.ones(len(points))]
    clip = p @ (camera.projection_matrix(aspect) @ camera.view_matrix()).T
    return clip[:, :3] / clip[:, 3:]


@pytest.mark.parametrize("view", ["anterior", "posterior", "left", "right", "superior",
                                  "inferior"])
def test_look_from_points_the_camera_along_the_named_view(view):
    from pystipple.render.camera import VIEWS

    cam = Camera(position=(5.0, -3.0, 2.0), focal_point=(1.0, 1.0, 1.0))
    distance = cam.distance
    cam.look_from(view)
    direction, up = VIEWS[view]
    assert np.allclose(cam.direction_of_projection, direction, atol=1e-12)
    assert np.allclose(cam.view_up, up, atol=1e-12)
    assert np.allclose(cam.focal_point, (1.0, 1.0, 1.0)) and cam.distance == pytest.approx(distance)
    cam.reset(np.array([[-1e5 - 1, 2.0, 3.0], [-1e5 + 1, 4.0, 9.0]]))   # far from the origin
    assert np.allclose(cam.direction_of_projection, direction, atol=1e-9)


def test_anterior_is_the_default_view_and_puts_the_patients_right_on_the_left():
    """The documented default for scenes and bare meshes: seen from the front, the patient's
    left (+x in LPS) is on the image's right and superior (+z) is up."""
    from pystipple.render.camera import DEFAULT_VIEW

    assert DEFAULT_VIEW == "anterior"
    cam = Camera().look_from()
    cam.reset(np.array([[-10.0, -10.0, -10.0], [10.0, 10.0, 10.0]]))
    left, right, top = ndc(cam, np.array([[8.0, 0, 0], [-8.0, 0, 0], [0, 0, 8.0]]), 1.0)
    assert left[0] > 0.2 and right[0] < -0.2 and top[1] > 0.2


def test_look_from_an_unknown_view_is_a_one_line_error():
    with pytest.raises(InputError, match="unknown view 'front'; use one of anterior"):
        Camera().look_from("front")


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("aspect", [1.0, 0.6, 1.8])
@pytest.mark.parametrize("box", [
    [[-100.0, -60.0, 0.0], [100.0, 60.0, 480.0]],          # a torso: tall
    [[-1e5 - 30.0, 5.0, 1e5], [-1e5 + 30.0, 7.0, 1e5 + 4.0]],   # flat and far from the origin
    [[0.0, 0.0, 0.0], [1e-6, 1e-6, 1e-6]],               # tiny
    [[-5.0, -5.0, -5.0], [5.0, 5.0, 5.0]],               # a cube: corners tie
])
def test_fit_zoom_makes_the_box_fill_the_frame_but_not_more(ortho, aspect, box):
    box = np.array(box)
    cam = Camera(orthographic=ortho).look_from("anterior")
    cam.reset(box)
    before = np.abs(ndc(cam, _corners(box), aspect)[:, :2]).max()
    factor = cam.fit_zoom(box, aspect, margin=0.05)
    cam.zoom(factor)
    after = np.abs(ndc(cam, _corners(box), aspect)[:, :2]).max()
    assert after == pytest.approx(0.95, rel=1e-6)         # the box fills it, 5 % left free
    assert factor == pytest.approx(0.95 / before, rel=1e-6)  # zoom scales the picture


def test_fit_zoom_of_a_flat_box_seen_edge_on_and_bad_arguments():
    cam = Camera().look_from("anterior")
    box = np.array([[-10.0, 0.0, 0.0], [10.0, 0.0, 0.0]])    # a segment along x: no height
    cam.reset(box)
    cam.zoom(cam.fit_zoom(box, 1.0, 0.0))
    assert np.abs(ndc(cam, _corners(box), 1.0)[:, 0]).max() == pytest.approx(1.0, rel=1e-9)
    for kwargs, field in (({"aspect": 0.0}, "aspect"), ({"aspect": float("nan")}, "aspect"),
                          ({"margin": 1.0}, "margin"), ({"margin": -0.1}, "margin")):
        with pytest.raises(InputError) as err:
            cam.fit_zoom(box, **{"aspect": 1.0, **kwargs})
        assert err.value.field == field


def _corners(box):
    from pystipple.render.camera import box_corners

    return box_corners(box)
