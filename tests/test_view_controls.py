"""The viewer without a browser or GL: turntable math, the message protocol, the scene-file
writer and reader for saved views, and cube levels that start from a given edge."""

import json
import math
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pystipple.errors import InputError
from pystipple.render.cube_size import CubeLevels
from pystipple.scene.loader import camera_settings
from pystipple.scene.model import VIEWS
from pystipple.scene.writer import scene_text
from pystipple.view import protocol
from pystipple.view.controls import DEGREES_PER_PIXEL, ZOOM_RANGE, OrbitCamera
from pystipple.view.protocol import ProtocolError

BOX = ((-1.0, -2.0, -3.0), (3.0, 2.0, 1.0))
FAR = ((1e5 - 1.0, 1e5 - 1.0, -1e5 - 1.0), (1e5 + 1.0, 1e5 + 1.0, -1e5 + 1.0))


def anterior(fit=BOX):
    return OrbitCamera(direction=VIEWS["anterior"][0], view_up=VIEWS["anterior"][1], fit=fit)


def image_axes(cam):
    d = cam.direction_of_projection
    right = np.cross(d, cam.view_up)
    return d, right / np.linalg.norm(right), cam.view_up


# -- the turntable -------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(VIEWS))
def test_named_views_are_radiological(name):
    d, right, up = image_axes(anterior().viewed(name).camera())
    direction, view_up = VIEWS[name]
    assert np.allclose(d, direction, atol=1e-12) and np.allclose(up, view_up, atol=1e-12)
    # The image's right, in the patient frame (x left, y posterior, z superior):
    expected_right = {"anterior": (1, 0, 0), "posterior": (-1, 0, 0), "left": (0, 1, 0),
                      "right": (0, -1, 0), "superior": (-1, 0, 0), "inferior": (1, 0, 0)}[name]
    assert np.allclose(right, expected_right, atol=1e-12)


def test_a_drag_to_the_right_turns_the_front_to_the_right():
    start = anterior()
    turned = start.orbited(50, 0)
    assert turned.azimuth == pytest.approx(-50 * DEGREES_PER_PIXEL)
    cam = turned.camera()
    center = np.mean(BOX, axis=0)
    # The camera went round to the patient's right (-x), so the front (-y) faces image right.
    assert (cam.position - center)[0] < 0
    d, right, up = image_axes(cam)
    assert right @ np.array([0.0, -1.0, 0.0]) > 0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-2000, 2000), st.floats(-2000, 2000)), min_size=1,
                max_size=12))
def test_orbiting_keeps_the_view_up_and_the_distance(drags):
    view = anterior(FAR)
    base = view.camera()
    for dx, dy in drags:
        view = view.orbited(dx, dy)
        assert -90.0 <= view.elevation <= 90.0 and -180.0 <= view.azimuth < 180.0
    cam = view.camera()
    d, right, up = image_axes(cam)
    # No roll: the image's horizontal stays level with the base view's up (superior).
    assert abs(right @ np.array(VIEWS["anterior"][1])) < 1e-9
    assert cam.distance == pytest.approx(base.distance, rel=0, abs=1e-9)  # coordinates near 1e5
    assert np.allclose(cam.focal_point, np.mean(FAR, axis=0), rtol=0, atol=1e-9)


def test_elevation_stops_at_the_poles_and_azimuth_wraps():
    view = anterior().orbited(0, 10_000)
    assert view.elevation == 90.0
    d, right, up = image_axes(view.camera())
    assert np.allclose(d, (0.0, 0.0, -1.0), atol=1e-12)  # looking down from above
    assert anterior().orbited(0, -10_000).elevation == -90.0
    assert anterior().orbited(-900 / DEGREES_PER_PIXEL, 0).azimuth == pytest.approx(-180.0)


def test_wheel_zooms_by_octaves_within_range():
    view = anterior()
    assert view.wheeled(-400).zoom == pytest.approx(2.0)
    assert view.wheeled(400).zoom == pytest.approx(0.5)
    assert view.wheeled(-1e6).zoom == ZOOM_RANGE[1]
    assert view.wheeled(1e6).zoom == ZOOM_RANGE[0]
    with pytest.raises(InputError):
        view.zoomed(float("nan"))


def test_pan_follows_the_pointer_and_survives_orbiting():
    view = anterior(FAR)
    cam = view.camera()
    step = cam.world_per_pixel(cam.focal_point, 200)
    panned = view.panned(10, -4, 200)
    moved = panned.camera()
    d, right, up = image_axes(cam)
    shift = moved.focal_point - cam.focal_point
    # The scene moves with the pointer (10 px right, 4 px up): the camera goes the other way.
    assert np.allclose(shift, -10 * step * right - 4 * step * up, rtol=0, atol=1e-9)
    assert np.allclose(moved.position - cam.position, shift, rtol=0, atol=1e-9)
    turned = panned.orbited(100, 30).camera()
    d2, right2, up2 = image_axes(turned)
    center = np.mean(FAR, axis=0)
    # The pan is in the image: the scene centre keeps its offset from the view's axis.
    offset = center - turned.focal_point
    assert offset @ right2 == pytest.approx(10 * step, rel=1e-9)
    assert offset @ up2 == pytest.approx(4 * step, rel=1e-9)


def test_a_saved_camera_loads_to_the_same_numbers():
    view = anterior(FAR).orbited(123.4567, -31.1).wheeled(-77.7).panned(3.3, 1.1, 512)
    text = scene_text({"camera": view.table()})
    loaded = camera_settings(tomllib.loads(text)["camera"])
    assert loaded == view.settings()
    again = OrbitCamera.from_settings(loaded, None).camera()
    live = view.camera()
    for name in ("position", "focal_point", "view_up"):
        assert np.array_equal(getattr(again, name), getattr(live, name))
    assert again.view_angle == live.view_angle
    assert np.array_equal(again.projection_matrix(1.0), live.projection_matrix(1.0))


def test_bad_camera_values_are_refused():
    with pytest.raises(InputError):
        OrbitCamera(direction=(0, 0, 0), view_up=(0, 0, 1), fit=BOX)
    with pytest.raises(InputError):
        OrbitCamera(direction=(0, 0, 1), view_up=(0, 0, 1), fit=BOX)  # up along the view
    with pytest.raises(InputError):
        anterior().viewed("sideways")


# -- messages ------------------------------------------------------------------------------
def test_valid_messages_are_read():
    m = protocol.parse('{"type": "orbit", "dx": 3, "dy": -2.5, "seq": 7}')
    assert (m.type, m["dx"], m["dy"], m["seq"]) == ("orbit", 3.0, -2.5, 7)
    m = protocol.parse(json.dumps({"type": "structure", "name": "liver", "opacity": 0.25,
                                   "style": "stipple"}))
    assert m["changes"] == {"opacity": 0.25, "style": "stipple"}
    assert protocol.parse('{"type": "ack", "frame": 12}')["frame"] == 12
    assert protocol.parse('{"type": "view", "name": "inferior"}')["name"] == "inferior"


@pytest.mark.parametrize("text", [
    b"\x00\x01", "not json", "[1, 2]", '{"dx": 1}', '{"type": "explode"}',
    '{"type": "orbit", "dx": 1}', '{"type": "orbit", "dx": NaN, "dy": 0}',
    '{"type": "orbit", "dx": 1e300, "dy": 0}', '{"type": "orbit", "dx": true, "dy": 0}',
    '{"type": "orbit", "dx": 1, "dy": 0, "path": "/etc/passwd"}',
    '{"type": "save", "path": "/tmp/x.toml"}', '{"type": "view", "name": "sideways"}',
    '{"type": "structure", "name": "liver"}', '{"type": "structure", "name": 3, "tone": true}',
    '{"type": "structure", "name": "a", "opacity": 2}', '{"type": "texture", "size": 0}',
    '{"type": "ack", "frame": -1}', '{"type": "orbit", "dx": 1, "dy": 1, "seq": 1.5}',
    "[" * 100_000, '{"type": "end", "pad": "' + "x" * 70_000 + '"}',
])
def test_malformed_messages_are_refused(text):
    with pytest.raises(ProtocolError):
        protocol.parse(text)


def test_frames_pack_and_unpack():
    data = protocol.pack_frame({"frame": 3, "still": True}, b"\x89PNG...")
    assert protocol.unpack_frame(data) == ({"frame": 3, "still": True}, b"\x89PNG...")
    with pytest.raises(ProtocolError):
        protocol.unpack_frame(data[:6])


# -- scene files written back --------------------------------------------------------------
@settings(max_examples=80, deadline=None)
@given(st.dictionaries(st.text(min_size=1, max_size=8),
                       st.one_of(st.floats(allow_nan=False), st.integers(-2**63, 2**63 - 1),
                                 st.booleans(), st.text(max_size=12),
                                 st.lists(st.floats(allow_nan=False), max_size=3)),
                       max_size=6))
def test_scene_text_reads_back_to_the_same_values(values):
    table = {"title": "t", "camera": dict(values), "volumes": {"a b": {"source": "x"}},
             "structure": [dict(values, name="one"), {"name": "two", "lines": dict(values)}]}
    assert tomllib.loads(scene_text(table, "a header\nof two lines")) == table


def test_the_loader_reads_a_saved_views_keys(tmp_path):
    mesh = tmp_path / "m.stl"
    mesh.write_text("solid m\nendsolid m\n")
    text = scene_text({"camera": {"pan": [1.5, -2.0], "fit": [[0, 0, 0], [1, 2, 3]]},
                       "structure": [{"name": "m", "mesh": "m.stl", "texture_screen_size": 32.0,
                                      "blend": "octave", "start_cube_size": 0.125}]})
    (tmp_path / "s.toml").write_text(text)
    from pystipple.scene import load_scene

    scene = load_scene(tmp_path / "s.toml")
    assert scene.camera.pan == (1.5, -2.0) and scene.camera.fit == ((0, 0, 0), (1, 2, 3))
    prop = scene.structures[0].property
    assert (prop.texture_screen_size, prop.blend, prop.start_cube_size) == (32.0, "octave", 0.125)


@pytest.mark.parametrize("camera, structure, field", [
    ({"pan": [1.0]}, {}, "camera.pan"),
    ({"fit": [[0, 0, 0], [1, 1]]}, {}, "camera.fit"),
    ({"fit": [[1, 0, 0], [0, 1, 1]]}, {}, "camera.fit"),
    ({}, {"blend": "sometimes"}, "blend"),
    ({}, {"start_cube_size": 0.0}, "start_cube_size"),
    ({}, {"texture_screen_size": -3}, "texture_screen_size"),
])
def test_bad_saved_view_keys_name_their_field(tmp_path, camera, structure, field):
    (tmp_path / "m.stl").write_text("solid m\nendsolid m\n")
    text = scene_text({"camera": camera,
                       "structure": [dict({"name": "m", "mesh": "m.stl"}, **structure)]})
    (tmp_path / "s.toml").write_text(text)
    from pystipple.scene import load_scene

    with pytest.raises(InputError) as caught:
        load_scene(tmp_path / "s.toml")
    assert caught.value.field == field


# -- cube levels from a given start edge ---------------------------------------------------
def test_levels_start_from_the_given_edge_and_return_to_it():
    levels = CubeLevels(texture_screen_size=32, blend="octave", start_cube_size=0.75)
    state = levels.update(0.75 / 32)  # the edge spans T_s: ratio 1 at level 0
    assert (state.cube_size, state.level, state.ratio) == (0.75, 0, 1.0)
    state = levels.update(0.75 / 32 / 4)  # zoomed in 4x: two splits
    assert state.cube_size == 0.75 / 4 and state.level == 2
    levels.reset()
    assert levels.update(1.0).cube_size == 0.75 * 2 ** math.ceil(math.log2(32 / 0.75 / 1.5))
    fresh = CubeLevels(texture_screen_size=32, blend="octave")
    assert fresh.update(0.01).cube_size == pytest.approx(0.32)  # inverse mapping as before
    with pytest.raises(InputError):
        CubeLevels(start_cube_size=float("inf"))
