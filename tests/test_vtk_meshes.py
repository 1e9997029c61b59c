"""VTK and pyvista data sets, and .vtk/.vtp files, as pystipple meshes."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh_files import as_mesh, read_mesh
from pystipple.render.actor import Actor
from pystipple.render.renderer import Renderer

from conftest import REPO, subprocess_env

pv = pytest.importorskip("pyvista", reason="the 'vtk' extra is not installed")
import vtk  # noqa: E402  (the real VTK: pyvista needs it)
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402


def render(window, mesh):
    renderer = Renderer()
    renderer.add_actor(Actor(mesh, style="stipple"))
    renderer.reset_camera()
    return window.render(renderer)


def test_pyvista_triangles_arrive_unchanged_with_their_normals():
    sphere = pv.Sphere(theta_resolution=24, phi_resolution=12, center=(1e6, -2e6, 3e5))
    mesh = as_mesh(sphere)
    assert np.array_equal(mesh.vertices, np.asarray(sphere.points, dtype=np.float64))
    assert np.array_equal(mesh.faces, sphere.regular_faces)
    normals = np.asarray(sphere.point_data["Normals"], dtype=np.float64)
    assert np.allclose(mesh.normals, normals / np.linalg.norm(normals, axis=1)[:, None])


def test_quads_strips_and_volume_cells_are_triangulated():
    cube = as_mesh(pv.Cube(x_length=2.0, y_length=3.0, z_length=4.0))  # six quads
    assert cube.face_count == 12 and cube.is_closed()
    assert cube.area() == pytest.approx(2 * (6 + 8 + 12))
    assert abs(cube.volume()) == pytest.approx(24.0)
    # Eight hexahedra (a 2x2x2 block of unit voxels): the outer surface only.
    grid = pv.ImageData(dimensions=(3, 3, 3)).cast_to_unstructured_grid()
    block = as_mesh(grid)
    assert block.face_count == 6 * 4 * 2 and block.is_closed()
    assert abs(block.volume()) == pytest.approx(8.0)
    # A strip of 5 points is 3 triangles; the line and the vertex cell are no surface.
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0]], float)
    strip = pv.PolyData(points, strips=[5, 0, 1, 2, 3, 4], lines=[2, 0, 4], verts=[1, 3])
    mesh = as_mesh(strip)
    assert mesh.face_count == 3 and mesh.area() == pytest.approx(1.5)


def test_a_vtk_algorithm_is_read_through_its_output():
    source = vtk.vtkSphereSource()
    source.SetThetaResolution(10)
    source.SetPhiResolution(6)
    mesh = as_mesh(source)
    assert mesh.face_count == 10 * 2 + 10 * 2 * 3  # caps plus quads split in two
    assert np.allclose(np.linalg.norm(mesh.vertices, axis=1), 0.5)


@pytest.mark.parametrize("bad", ["empty", "multiblock", "image"])
def test_what_is_not_one_surface_is_a_one_line_error(bad):
    obj = {"empty": pv.PolyData(), "multiblock": pv.MultiBlock([pv.Sphere(), pv.Cube()]),
           "image": pv.ImageData(dimensions=(1, 1, 1))}[bad]
    with pytest.raises(InputError) as info:
        as_mesh(obj, name="thing")
    assert str(info.value).startswith("thing: ") and "\n" not in str(info.value)


def test_the_same_mesh_through_vtk_pyvista_and_trimesh_renders_the_same(tmp_path, window):
    import trimesh

    # Coordinates that float32 holds exactly, so every format stores the same numbers.
    tm = trimesh.creation.torus(8.0, 3.0, major_sections=48, minor_sections=24)
    vertices = np.round(tm.vertices * 64) / 64
    tm = trimesh.Trimesh(vertices, tm.faces, process=False)
    tm.export(tmp_path / "torus.ply")
    polydata = pv.PolyData.from_regular_faces(vertices, tm.faces)
    polydata.save(tmp_path / "torus.vtp")
    polydata.save(tmp_path / "torus.vtk")
    own = read_mesh(tmp_path / "torus.ply")
    others = {"vtp": read_mesh(tmp_path / "torus.vtp"), "vtk": read_mesh(tmp_path / "torus.vtk"),
              "pyvista": as_mesh(pv.read(tmp_path / "torus.vtp"))}
    reference = render(window, own)
    for name, mesh in others.items():
        assert np.array_equal(mesh.faces, own.faces), name
        image = render(window, mesh)
        equal = np.all(image == reference, axis=-1).mean()
        assert equal >= 0.999, (name, equal)
    assert (reference[..., 0] < 128).mean() > 0.02  # dots were drawn: the comparison means something


SLICER_TRIANGLE = """\
# vtk DataFile Version 4.2
3D Slicer output. SPACE={space}
ASCII
DATASET POLYDATA
POINTS 3 float
10 20 30 11 20 30 10 21 30
POLYGONS 1 4
3 0 1 2
"""


@pytest.mark.parametrize("space", ["RAS", "LPS", None])
def test_legacy_files_in_slicer_ras_are_turned_into_lps(tmp_path, space):
    text = SLICER_TRIANGLE.format(space=space)
    if space is None:
        text = text.replace("3D Slicer output. SPACE=None", "vtk output")
    (tmp_path / "model.vtk").write_text(text)
    mesh = read_mesh(tmp_path / "model.vtk")
    stated = np.array([[10, 20, 30], [11, 20, 30], [10, 21, 30]], float)
    flip = np.array([-1, -1, 1]) if space == "RAS" else np.ones(3)
    assert np.array_equal(mesh.vertices, stated * flip)
    # Negating x and y is a half turn: the triangle's normal keeps facing +z.
    assert np.allclose(mesh.normals, [0, 0, 1])
    assert mesh.name == "model"


def test_xml_files_state_their_space_in_field_data(tmp_path):
    surface = pv.Sphere(center=(30.0, -40.0, 5.0))
    surface.compute_normals(inplace=True)
    surface.field_data["SPACE"] = ["RAS"]
    surface.save(tmp_path / "ras.vtp")
    mesh = read_mesh(tmp_path / "ras.vtp")
    assert np.allclose(mesh.vertices, np.asarray(surface.points) * [-1, -1, 1])
    normals = np.asarray(surface.point_data["Normals"], float)
    assert np.allclose(mesh.normals, normals * [-1, -1, 1], atol=1e-6)
    assert np.allclose(mesh.center, [-30.0, 40.0, 5.0], atol=0.05)


@pytest.mark.parametrize("suffix, text, message", [
    (".vtp", "<VTKFile garbage", "not a VTK XML PolyData file"),
    (".vtk", "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1\n",
     "cannot parse the file"),
    (".vtk", "# vtk DataFile Version 4.2\nx\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n",
     "not a legacy VTK file of POLYDATA or UNSTRUCTURED_GRID"),
    (".vtk", "", "file is empty"),
])
def test_broken_vtk_files_are_one_line_errors_naming_the_file(tmp_path, suffix, text, message):
    path = tmp_path / f"broken{suffix}"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_mesh(path)
    assert str(info.value).startswith(f"{path}: ") and message in str(info.value)
    assert "\n" not in str(info.value)


def test_a_scene_structure_can_be_a_vtp_file(tmp_path):
    from pystipple.scene import build_scene, load_scene

    pv.Sphere(radius=5.0).save(tmp_path / "ball.vtp")
    (tmp_path / "scene.toml").write_text(textwrap.dedent("""
        [[structure]]
        name = "ball"
        mesh = "ball.vtp"
        style = "shade"
        """))
    scene = build_scene(load_scene(tmp_path / "scene.toml"), progress=False)
    (ball,) = scene.built
    assert ball.mesh.face_count == pv.Sphere().n_cells
    assert np.allclose(np.linalg.norm(ball.mesh.vertices, axis=1), 5.0)


def test_actors_and_renderers_take_pyvista_meshes_directly():
    sphere = pv.Sphere(radius=2.0)
    actor = Actor(sphere, style="shade")
    assert actor.mesh.face_count == sphere.n_cells
    renderer = Renderer()
    assert renderer.add_actor(pv.Cube()).mesh.face_count == 12


@pytest.mark.parametrize("code, feature", [
    ("from pystipple.geometry.mesh_files import read_mesh; read_mesh({vtp!r})", "reading VTK files"),
    ("import pystipple.vtk", "pystipple.vtk"),
    ("from pystipple.pyvista import render; render(None)", "pystipple.pyvista"),
])
def test_without_the_extra_one_line_names_it(tmp_path, code, feature):
    pv.Sphere().save(tmp_path / "ball.vtp")
    code = "import sys; sys.modules['vtkmodules'] = None\n" + code.format(vtp=str(tmp_path / "ball.vtp"))
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         env=subprocess_env())
    assert out.returncode != 0
    last = out.stderr.strip().splitlines()[-1]
    assert last.endswith(f"{feature} needs vtk: pip install 'pystipple[vtk]'"), last
