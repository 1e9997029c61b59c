"""render.projection.to_pixels against GL itself: the surface point the attribute pass
shows at a pixel projects into that pixel, perspective and orthographic, far from the
origin too; behind the eye is NaN."""

import numpy as np
import pytest

from pystipple.render.actor import Actor
from pystipple.render.camera import Camera
from pystipple.render.projection import to_pixels
from pystipple.render.renderer import Renderer


@pytest.mark.parametrize("orthographic, offset", [(False, 0.0), (True, 0.0), (False, 3e4)])
def test_a_seen_surface_point_projects_into_its_own_pixel(window, torus, orthographic, offset):
    from pystipple.geometry.mesh import Mesh

    mesh = Mesh(torus.vertices + offset, torus.faces, torus.normals, name="torus")
    r = Renderer()
    actor = r.add_actor(Actor(mesh, style="stipple"))
    r.camera.orthographic = orthographic
    r.reset_camera()
    r.camera.elevation(35.0).azimuth(20.0)
    seen = window.render_attributes(r)
    rows, cols = np.nonzero(seen["mask"])
    assert len(rows) > 2000
    world = seen["position"][rows, cols].astype(np.float64) + actor.mapper.anchor
    cam = r.camera
    xyz = to_pixels(cam.projection_matrix(window.width / window.height) @ cam.view_matrix(),
                    world, window.width, window.height)
    # float32 positions in GL: within a tenth of a pixel of the pixel's centre, or so
    assert np.abs(xyz[:, 0] - (cols + 0.5)).max() < 0.6
    assert np.abs(xyz[:, 1] - (rows + 0.5)).max() < 0.6
    assert np.median(np.abs(xyz[:, 1] - (rows + 0.5))) < 0.1
    assert ((xyz[:, 2] > 0.0) & (xyz[:, 2] < 1.0)).all()


def test_points_at_or_behind_the_eye_are_nan():
    cam = Camera(position=(0.0, 0.0, 5.0), focal_point=(0.0, 0.0, 0.0))
    cam.near, cam.far = 0.1, 100.0
    m = cam.projection_matrix(1.0) @ cam.view_matrix()
    out = to_pixels(m, [[0.0, 0.0, 0.0], [0.0, 0.0, 5.0], [0.0, 0.0, 9.0]], 10, 10)
    np.testing.assert_allclose(out[0], [5.0, 5.0, out[0, 2]])
    assert np.isnan(out[1:]).all()
