"""A mesh with no area is an error, not a blank picture; tiny triangles far away still draw."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import subprocess_env
from pystipple.errors import InputError
from pystipple.geometry.mesh import Mesh
from pystipple.render.actor import Actor
from pystipple.render.renderer import Renderer
from pystipple.render.lighting import Light, Material

FAR = np.array([3.0e5, -2.0e5, 1.0e5])

ZERO_AREA = {
    "collinear": np.array([[0, 0, 0], [1, 1, 1], [3, 3, 3], [2, 2, 2]], float),
    "collinear far away": FAR + np.array([[0, 0, 0], [0.1, 0.2, 0.3], [0.3, 0.6, 0.9],
                                          [-0.2, -0.4, -0.6]]),
    "coincident": np.full((4, 3), 5.0),
}


@pytest.mark.parametrize("what", list(ZERO_AREA))
def test_a_zero_area_mesh_is_refused(what):
    mesh = Mesh(ZERO_AREA[what], np.array([[0, 1, 2], [0, 2, 3]]), name=what)
    with pytest.raises(InputError) as err:
        Actor(mesh)
    assert str(err.value) == (f"{what}: faces: all 2 faces have zero area (collinear or "
                              "coincident vertices): nothing to draw")


def test_the_command_names_the_file(tmp_path):
    path = tmp_path / "line.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    out = tmp_path / "out.png"
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(path), "-o", str(out)],
                         capture_output=True, text=True, env=subprocess_env())
    assert run.returncode == 2 and run.stderr.count("\n") == 1
    assert f"{path}: faces: all 1 faces have zero area" in run.stderr
    assert not out.exists()


@pytest.mark.parametrize("edge, centre", [(1e-3, FAR), (1e-6, np.zeros(3)), (2e-2, FAR * 10)])
def test_tiny_triangles_far_from_the_origin_render(window, edge, centre):
    # Two triangles of a square of side `edge` facing +z, plus a degenerate sliver beside them.
    square = centre + edge * np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 2, 0]])
    mesh = Mesh(square, np.array([[0, 1, 2], [0, 2, 3], [0, 2, 4]]), name="tiny")
    r = Renderer(background=(0.0, 0.0, 0.0))
    r.add_actor(mesh, style="shade", material=Material(ambient=0.0, diffuse=0.8))
    r.light = Light((0.0, 0.0, 1.0))
    r.camera.focal_point = centre + edge * np.array([0.5, 0.5, 0.0])
    r.camera.position = r.camera.focal_point + np.array([0.0, 0.0, 3.0 * edge])
    r.camera.view_up = np.array([0.0, 1.0, 0.0])
    image = window.render(r)[..., 0].astype(int)
    covered = image > 0
    # the square spans about 0.5 / tan(15 deg) / 3 of the view height: ~ 0.62 * 128 px
    side = np.sqrt(covered.sum())
    assert 70 < side < 85
    assert np.all(np.abs(image[covered] - 204) <= 1)
