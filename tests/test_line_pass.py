"""The GL line pass against its float64 twin and the analytic picture (small renders)."""

import math

import numpy as np
import pytest
import trimesh

from pystipple.errors import InputError
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.render.actor import Actor
from pystipple.render.renderer import Renderer
from pystipple.render.lighting import Material
from pystipple.render.lines import line_bias
from pystipple.render.lines import Lines, frame_segments, project
from pystipple.render.property import Property

from conftest import unit_cube_edges

FLAT = Material(ambient=1.0, diffuse=0.0)  # white surfaces on white paper: only lines are dark


def white(lines=None, **fields):
    return Property(style="shade", color=(1.0, 1.0, 1.0), material=FLAT, lines=lines, **fields)


def dark(image):
    return image[..., :3].astype(int).sum(axis=2) < 200


def render(window, renderer):
    return window.render(renderer)


def sphere_scene(center=(0.0, 0.0, 0.0), lines=Lines(width=1.0)):
    tm = trimesh.creation.icosphere(5)
    tm.apply_translation(center)
    r = Renderer()
    r.add_actor(Actor(from_trimesh(tm), white(lines)))
    r.reset_camera()
    return r


def ring_radius(image):
    h, w = image.shape[:2]
    y, x = np.nonzero(dark(image))
    return np.hypot(x - (w - 1) / 2, y - (h - 1) / 2)


def analytic_radius(renderer, height):
    d = renderer.camera.distance
    half = math.radians(renderer.camera.view_angle) / 2
    return math.tan(math.asin(1.0 / d)) / math.tan(half) * height / 2


def test_sphere_silhouette_is_a_ring_at_the_analytic_radius(window):
    r = sphere_scene()
    image = render(window, r)
    radius = ring_radius(image)
    expect = analytic_radius(r, window.height)
    assert len(radius) > 2 * math.pi * expect * 0.9  # a closed ring, no gaps
    assert np.all(np.abs(radius - expect) < 1.0 + 0.5)  # within 1 px (plus half the line)
    # Every dark pixel is one the twin projects a contour point near, and back.
    actor = r.actors[0]
    segs = frame_segments(actor.mapper.features(), actor.property.lines, r.camera,
                          actor.mapper.anchor, window.height)["silhouette"]
    xy, _ = project(segs, r.camera.view_matrix() @ actor.model_matrix(),
                    r.camera.projection_matrix(window.width / window.height),
                    line_bias(actor, r.camera, window.height), False, window.width,
                    window.height, r.camera.near)
    y, x = np.nonzero(dark(image))
    gaps = np.hypot(x[:, None] - xy[None, :, 0], y[:, None] - xy[None, :, 1]).min(axis=1)
    assert gaps.max() < 1.5


def test_far_from_the_origin_draws_the_same_ring(window):
    near = ring_radius(render(window, sphere_scene()))
    far = ring_radius(render(window, sphere_scene(center=(1e5, -1e5, 1e5))))
    assert abs(np.median(near) - np.median(far)) < 0.5 and abs(len(near) - len(far)) < 0.05 * len(near)


def test_line_width_and_colour(window):
    thin = dark(render(window, sphere_scene(lines=Lines(width=1.0)))).sum()
    wide_scene = sphere_scene(lines=Lines(width=3.0, color=(1.0, 0.0, 0.0)))
    image = render(window, wide_scene)
    red = (image[..., 0] > 200) & (image[..., 1] < 60) & (image[..., 2] < 60)
    assert 2.2 * thin < red.sum() < 3.8 * thin


def cube_view():
    r = Renderer()
    r.add_actor(Actor(from_trimesh(trimesh.creation.box()), white(Lines(silhouette=False,
                                                                        crease_angle=60.0, width=1.0))))
    r.camera.position = np.array([2.0, 1.5, 3.0])
    r.reset_camera()
    return r


def test_cube_shows_its_visible_creases_and_not_the_hidden_ones(window):
    r = cube_view()
    mask = dark(render(window, r))
    cam = r.camera
    mv = cam.view_matrix() @ r.actors[0].model_matrix()
    pr = cam.projection_matrix(window.width / window.height)
    corners, hidden, edges = unit_cube_edges(cam.position)
    t = np.linspace(0.1, 0.9, 17)[:, None]

    def samples(i, j):
        xy, _ = project(corners[i] + t * (corners[j] - corners[i]), mv, pr, 0.0, False,
                        window.width, window.height, cam.near)
        return xy

    def inked(x, y):
        x, y = int(round(x)), int(round(y))
        return mask[max(y - 1, 0):y + 2, max(x - 1, 0):x + 2].any()

    visible = [e for e in edges if hidden not in e]
    hidden_edges = [e for e in edges if hidden in e]
    assert len(visible) == 9 and len(hidden_edges) == 3
    drawn = np.concatenate([samples(*e) for e in visible])
    for e in visible:
        assert all(inked(x, y) for x, y in samples(*e)), e
    # Hidden edges: checked where they project at least 3 px from every visible one.
    checked = 0
    for e in hidden_edges:
        for x, y in samples(*e):
            if np.hypot(drawn[:, 0] - x, drawn[:, 1] - y).min() > 3.0:
                checked += 1
                assert not inked(x, y), e
    assert checked >= 10


def test_lines_behind_an_opaque_surface_are_hidden(window):
    r = sphere_scene()
    wall = trimesh.creation.box(extents=(6.0, 6.0, 0.1))
    wall.apply_translation((0.0, 0.0, 1.5))  # between the sphere and the camera (+z)
    r.camera.position = np.array([0.0, 0.0, 8.0])
    r.camera.focal_point = np.zeros(3)
    r.add_actor(Actor(from_trimesh(wall), white()))
    assert dark(render(window, r)).sum() == 0
    r.actors[1].visible = False
    assert dark(render(window, r)).sum() > 100


def test_focus_outline_shows_through_translucent_context(window):
    inner = trimesh.creation.icosphere(4, radius=0.5)
    outer = trimesh.creation.icosphere(4, radius=1.0)
    r = Renderer()
    r.add_actor(Actor(from_trimesh(inner), white(Lines(width=1.0, through=True)), name="tumour"))
    context = Property(style="color-stipple", color=(0.8, 0.5, 0.4), opacity=0.5, material=FLAT)
    r.add_actor(Actor(from_trimesh(outer), context, name="liver"))
    r.reset_camera()
    image = render(window, r)
    radius = ring_radius(image)
    expect = analytic_radius(r, window.height) * 0.5  # roughly: the inner sphere is half as big
    assert len(radius) > 2 * math.pi * expect * 0.8
    assert np.all(np.abs(radius - expect) < 2.0)
    # The line is drawn over the context, not dimmed by it.
    assert image[dark(image)][:, :3].max() < 40
    frame = {f["actor"]: f for f in r.last_frame}
    assert frame["tumour"]["lines"]["silhouette"] > 0 and "lines" not in frame["liver"]
    # Without ``through`` the outline lies under the context and takes its tint.
    r.actors[0].property = r.actors[0].property.replace(lines=Lines(width=1.0))
    under = render(window, r)
    ring = np.abs(np.hypot(*np.meshgrid(np.arange(window.width) - (window.width - 1) / 2,
                                        np.arange(window.height) - (window.height - 1) / 2))
                  - expect) < 1.0
    line_pixels = dark(image) & ring
    tinted = under[line_pixels][:, :3].astype(int)
    # half the context colour (0.8, 0.5, 0.4) over black, where stippled paper covers it
    assert np.median(tinted[:, 0]) > 60 and np.median(tinted[:, 0]) > np.median(tinted[:, 2])


def test_translucent_structures_own_hidden_lines_stay_hidden(window):
    r = Renderer()
    shell = white(Lines(silhouette=False, crease_angle=60.0, width=1.0)).replace(opacity=0.5)
    r.add_actor(Actor(from_trimesh(trimesh.creation.box()), shell))
    r.camera.position = np.array([2.0, 1.5, 3.0])
    r.reset_camera()
    translucent = dark(render(window, r))
    opaque = dark(render(window, cube_view()))
    assert np.array_equal(translucent, opaque)


def test_the_line_pass_is_built_only_when_asked_for(window):
    r = sphere_scene(lines=None)
    before = dict(window.resources._programs)
    render(window, r)
    files = {key[1] for key in window.resources._programs}
    assert "lines.frag" not in files or any(k[1] == "lines.frag" for k in before)
    assert r.actors[0].mapper._features is None  # no edges, normals or curvature computed
    r.actors[0].property = r.actors[0].property.replace(lines=Lines())
    render(window, r)
    assert any(key[1] == "lines.frag" for key in window.resources._programs)
    compiles = window.resources.compiles
    render(window, r)
    assert window.resources.compiles == compiles  # compiled once


@pytest.mark.parametrize("fields, field", [
    (dict(width=0.0), "width"), (dict(width=100.0), "width"), (dict(crease_angle=180.0), "crease_angle"),
    (dict(color=(2.0, 0.0, 0.0)), "color"), (dict(silhouette="yes"), "silhouette")])
def test_bad_line_settings_name_the_field(fields, field):
    with pytest.raises(InputError) as err:
        Lines(**fields)
    assert err.value.field == field
    with pytest.raises(InputError):
        Property(lines={"thickness": 2})
    assert Property(lines=True).lines == Lines()
    assert Property(lines={"width": 2}).lines.width == 2.0


def test_orthographic_silhouette_is_the_unit_circle(window):
    r = sphere_scene()
    r.camera.orthographic = True
    r.reset_camera()
    image = render(window, r)
    radius = ring_radius(image)
    expect = window.height / 2 / r.camera.parallel_scale  # the unit sphere's outline, in pixels
    assert len(radius) > 4 * expect and np.all(np.abs(radius - expect) < 1.5)


def test_split_frames_with_lines_equal_the_single_context_frames(sphere, torus):
    from pystipple.geometry.mesh import Mesh
    from pystipple.render.gl.split_window import SplitWindow
    from pystipple.render.gl.window import OffscreenWindow

    def scene():
        r = Renderer()
        r.add_actor(torus, style="stipple", lines=Lines(crease_angle=30.0))
        r.add_actor(Mesh(sphere.vertices * 0.5 + [0.3, 0.0, 0.2], sphere.faces), style="shade",
                    color=(0.9, 0.2, 0.2), lines=Lines(color=(0.0, 0.0, 1.0)))
        r.reset_camera()
        return r

    single, split = scene(), scene()
    with OffscreenWindow(96, 80) as one, SplitWindow(96, 80, parts=2) as two:
        for step in range(3):
            for r in (single, split):
                r.camera.azimuth(23.0)
            expected, got = one.render(single), two.render(split)
            assert dark(expected).sum() > 50
            assert np.array_equal(expected, got), f"frame {step}"
            assert [f.get("lines") for f in split.last_frame] == \
                [f.get("lines") for f in single.last_frame]


def test_segments_worked_out_beside_the_surfaces_give_the_same_frame(window, monkeypatch):
    """The worker thread (Renderer.overlap_lines) changes when the segments are made, not
    what is drawn: an opaque sphere with lines seen through a translucent outlined one, and
    a torus."""
    import threading

    from pystipple.render.gl import lines as gl_lines
    from pystipple.render.lines import view_segments

    def scene():
        r = Renderer()
        inner = trimesh.creation.icosphere(4, radius=0.5)
        outer = trimesh.creation.icosphere(4, radius=1.0)
        torus = trimesh.creation.torus(0.6, 0.2)
        torus.apply_translation((1.6, 0.0, 0.0))
        r.add_actor(Actor(from_trimesh(inner), Property(
            style="stipple", lines=Lines(through=True, width=2.0))))
        r.add_actor(Actor(from_trimesh(outer), Property(
            style="stipple", opacity=0.4, lines=Lines(crease_angle=30.0))))
        r.add_actor(Actor(from_trimesh(torus), Property(
            style="stipple", lines=Lines(crease_angle=20.0, suggestive=True))))
        r.reset_camera()
        r.camera.azimuth(25.0)
        r.camera.elevation(15.0)
        return r

    threads = []

    def recorded(*args):
        threads.append(threading.current_thread().name)
        return view_segments(*args)

    monkeypatch.setattr(gl_lines, "view_segments", recorded)
    frames, counts = {}, {}
    for overlap in (False, True):
        threads.clear()
        r = scene()
        r.overlap_lines = overlap
        frames[overlap] = [render(window, r)]
        r.camera.azimuth(3.0)
        frames[overlap].append(render(window, r))
        counts[overlap] = [e.get("lines") for e in r.last_frame]
        # three lined actors, two frames: each one's segments made once per frame, where asked
        assert len(threads) == 6
        assert all(name.startswith("pystipple-lines") == overlap for name in threads), threads
    assert all(c and sum(c.values()) > 0 for c in counts[True]) and counts[True] == counts[False]
    for a, b in zip(frames[False], frames[True]):
        assert np.array_equal(a, b) and 500 < np.count_nonzero(dark(a)) < a.shape[0] * a.shape[1]


def test_joint_dots_only_where_a_chain_turns_or_a_chord_is_short():
    from pystipple.render.lines import joint_dots

    def closed(points):
        return np.stack([points, np.roll(points, -1, axis=0)], axis=1)

    # A circle of 2 px chords turns 3.6 degrees per joint: no dots.
    angle = np.linspace(0.0, 2 * np.pi, 100, endpoint=False)
    circle = np.stack([32 * np.cos(angle), 32 * np.sin(angle), np.zeros(100)], axis=1) + 1e5
    assert len(joint_dots(closed(circle), per_pixel=1.0)) == 0
    assert len(joint_dots(closed(circle), per_pixel=1.0, every_joint=True)) == 100
    # A square (subdivided): a dot at each corner, none along the sides.
    side = np.linspace(0.0, 8.0, 4, endpoint=False)
    square = np.concatenate([np.stack([side, 0 * side], 1), np.stack([8 + 0 * side, side], 1),
                             np.stack([8 - side, 8 + 0 * side], 1), np.stack([0 * side, 8 - side], 1)])
    dots = joint_dots(closed(np.hstack([square, np.zeros((16, 1))])), per_pixel=1.0)
    assert sorted(map(tuple, dots[:, :2])) == [(0, 0), (0, 8), (8, 0), (8, 8)]
    # An open chain: both ends, and the joints at a chord under a pixel.
    chain = np.array([[0.0, 0, 0], [2, 0, 0], [2.5, 0, 0], [4.5, 0, 0], [6.5, 0, 0]])
    dots = joint_dots(np.stack([chain[:-1], chain[1:]], axis=1), per_pixel=1.0)
    assert sorted(dots[:, 0].tolist()) == [0.0, 2.0, 2.5, 6.5]
    assert joint_dots(np.zeros((0, 2, 3)), 1.0).shape == (0, 3)
