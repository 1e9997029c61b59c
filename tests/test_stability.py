"""Stiff and extreme cases of the renderer: each states the result it expects."""

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import plane_mesh, subprocess_env
from pystipple.render import cube_mapping as cm
from pystipple.render.lighting import Light, Material
from pystipple.geometry.mesh import Mesh
from pystipple.render.renderer import Renderer
from pystipple.render.cube_mapping import cube_offset


def view_of(mesh, shift):
    r = Renderer()
    moved = Mesh(mesh.vertices + shift, mesh.faces, mesh.normals)
    r.add_actor(moved, style="stipple", material=Material(specular=0.3))
    cam = r.camera
    cam.position = np.array([1.2, 0.8, 3.5]) + shift
    cam.focal_point = np.array([0.0, 0.0, 0.0]) + shift
    return r


@pytest.mark.parametrize("distance", [1e3, 1e5, 1e6])
def test_far_from_origin_renders_the_same_pattern(window, sphere, distance):
    shift = np.array([distance, -0.7 * distance, 0.3 * distance])
    reference = window.render(view_of(sphere, np.zeros(3)))
    moved = view_of(sphere, shift)
    image = window.render(moved)
    assert (image == reference).all(axis=-1).mean() >= 0.99
    # and the twin agrees far away too
    a = moved.actors[0]
    att = window.render_attributes(moved)
    m = att["mask"]
    twin = cm.stipple_darkness(att["position"][m], att["normal"][m], att["intensity"][m],
                               a.last_state.cube_size, moved.texture.grey,
                               cube_offset(a.grid_shift, a.last_state.cube_size))
    assert ((image[..., 0][m] < 128) == (twin > 0.5)).mean() >= 0.99


def test_extreme_zoom_in_and_out(window, sphere):
    r = Renderer()
    a = r.add_actor(sphere, style="stipple")
    r.reset_camera()
    r.camera.dolly(1e-3)  # the sphere covers a pixel or two
    levels = []
    for factor in [1.0] + [1.6] * 40:  # ends inside the sphere's bounding box
        r.camera.dolly(factor)
        image = window.render(r)
        s = a.last_state
        assert math.isfinite(s.cube_size) and s.cube_size > 0
        assert math.isfinite(s.blend_cube_size) and 0.0 <= s.blend_weight <= 1.0
        assert 0.5 < s.ratio <= 1.5
        levels.append(s.level)
    assert r.camera.distance < 0.5  # inside the unit sphere's box
    assert np.all(np.diff(levels) >= 0)  # zooming in only ever splits
    assert levels[-1] - levels[0] >= 10
    assert image.shape == (window.height, window.width, 4)


def test_camera_inside_and_centre_behind_camera(window, sphere):
    r = Renderer()
    a = r.add_actor(sphere, style="stipple")
    cam = r.camera
    cam.position, cam.focal_point = np.array([0.0, 0.0, 0.2]), np.array([0.0, 0.0, 5.0])
    window.render(r)  # looking away: the bbox centre is behind the camera
    assert cam.near > 0 and math.isfinite(a.last_state.cube_size) and a.last_state.cube_size > 0


def test_tie_normals_give_one_side_and_no_speckle(window):
    r = Renderer()
    a = r.add_actor(plane_mesh((1.0, 1.0, 0.0), half=2.0), style="stipple",
                    material=Material(diffuse=0.7))
    r.camera.position, r.camera.focal_point = np.array([4.0, 4.0, 0.6]), np.zeros(3)
    image = window.render(r)
    att = window.render_attributes(r)
    m = att["mask"]
    assert np.all(cm.major_axis(att["normal"][m]) == 0)
    twin = cm.stipple_darkness(att["position"][m], att["normal"][m], att["intensity"][m],
                               a.last_state.cube_size, r.texture.grey)
    assert ((image[..., 0][m] < 128) == (twin > 0.5)).mean() >= 0.995


def test_degenerate_normals_render_without_nan(window):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    f = np.array([[0, 1, 2], [1, 3, 2]])
    normals = np.array([[0, 0, 0], [np.nan, 0, 1], [np.inf, 0, 0], [0, 0, 1]], float)
    r = Renderer()
    r.add_actor(Mesh(v, f, normals), style="stipple")
    r.reset_camera()
    att = window.render_attributes(r)
    assert np.all(np.isfinite(att["normal"][att["mask"]]))
    assert np.isfinite(window.render(r)).all()


@pytest.mark.parametrize("material, expected", [
    (Material(ambient=1.0, diffuse=1.0), "white"),  # lit beyond 1: clamps to white
    (Material(ambient=0.0, diffuse=1.0, specular=3.0, shininess=1.0), "white"),
    (Material(ambient=0.0, diffuse=0.0), "darkest"),
])
def test_intensity_at_the_ends_clamps(window, material, expected):
    r = Renderer()
    r.add_actor(plane_mesh((0, 0, 1), half=3.0), style="stipple", cube_size=0.5, material=material)
    r.light = Light((0, 0, 1))
    r.camera.position, r.camera.focal_point = np.array([0.0, 0.0, 4.0]), np.zeros(3)
    image = window.render(r)[..., 0]
    black = np.count_nonzero(image < 128) / image.size
    if expected == "white":
        assert black == 0.0
    else:
        darkest = r.texture.coverage()[-1]
        assert abs(black - darkest) < 0.03


def test_intensity_exactly_at_a_tone_step_does_not_sparkle(window):
    r = Renderer()
    grey = r.texture.grey
    step = int(np.unique(grey[grey > 0])[len(np.unique(grey[grey > 0])) // 2])
    r.add_actor(plane_mesh((0.2, 0.1, 1), half=3.0), style="stipple", cube_size=0.5,
                    material=Material(ambient=step / 255.0, diffuse=0.0))
    r.camera.position, r.camera.focal_point = np.array([0.3, 0.0, 4.0]), np.zeros(3)
    image = window.render(r)[..., 0]
    att = window.render_attributes(r)
    m = att["mask"]
    g = cm.texel_grey(att["position"][m], att["normal"][m], 0.5, grey)
    black = image[m] < 128
    on_step = np.isclose(g * 255, step)
    assert on_step.sum() > 100
    assert black[on_step].all()  # every pixel of a texel at the step is black
    assert not black[g * 255 < step - 0.5].any()


def test_tiny_and_single_triangles(window):
    r = Renderer()
    tri = Mesh(np.array([[0, 0, 0], [1e-4, 0, 0], [0, 1e-4, 0]], float), np.array([[0, 1, 2]]))
    r.add_actor(tri, style="stipple")
    r.add_actor(Mesh(np.array([[1, 0, 0], [2, 0, 0], [1, 1, 0]], float), np.array([[0, 1, 2]])),
                style="stipple")
    r.reset_camera()
    image = window.render(r)
    assert image.shape[:2] == (window.height, window.width)


def test_five_million_triangles_stay_bounded():
    code = """
import resource, sys, trimesh
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.render.renderer import Renderer
from pystipple.render.gl.window import OffscreenWindow
tm = trimesh.creation.icosphere(9)
mesh = from_trimesh(tm); del tm
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
r = Renderer(); r.add_actor(mesh, style="stipple"); r.reset_camera()
with OffscreenWindow(64) as w:
    image = w.render(r)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(mesh.face_count, (after - before) // 1024, int((image[..., 0] < 128).sum()))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env(), timeout=300)
    assert out.returncode == 0, out.stderr
    faces, grown_mib, dots = map(int, out.stdout.split())
    assert faces >= 5_000_000 and dots > 0
    # mesh arrays (~250 MiB) are already counted; GL copies and temporaries stay bounded
    assert grown_mib < 1500, grown_mib


def test_gl_errors_are_raised_with_the_failing_call():
    code = """
from pystipple.render.gl.context import gl_platform
gl_platform()  # binds PyOpenGL (and reads PYSTIPPLE_GL_DEBUG) before OpenGL is imported
from OpenGL import GL
from pystipple.errors import GLError
from pystipple.render.renderer import Renderer
from pystipple.render.gl import window as gl_window
from pystipple.render.gl.window import OffscreenWindow
r = Renderer()
gl_window.draw_frame = lambda frame, resources, overlap_lines, worker=None: GL.glEnable(0x7FFF) or []
with OffscreenWindow(8) as w:
    try:
        w.render(r)
    except GLError as exc:
        print(exc)
"""
    for debug, expected in (("1", "glEnable failed"), ("0", "render: GL_INVALID_ENUM")):
        env = subprocess_env(PYSTIPPLE_GL_DEBUG=debug)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert expected in out.stdout, out.stdout + out.stderr


def test_thousand_frames_and_hundred_contexts_stay_flat(sphere):
    from pystipple.render.gl.window import OffscreenWindow

    def resident():
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))

    r = Renderer()
    r.add_actor(sphere, style="stipple")
    r.reset_camera()
    with OffscreenWindow(32) as w:
        for _ in range(100):
            w.render(r)
        start = resident()
        for _ in range(1000):
            r.camera.azimuth(0.5)
            w.render(r)
        frames_growth = resident() - start
    for _ in range(20):
        OffscreenWindow(16).close()
    start = resident()
    for _ in range(100):
        with OffscreenWindow(16) as w:
            w.render(r)
    contexts_growth = resident() - start
    assert frames_growth < 4096 and contexts_growth < 8192, (frames_growth, contexts_growth)
