"""Binary STL and PLY read with NumPy alone: the arrays trimesh (the reference reader) and the
files VTK's and trimesh's writers make give; everything else left to trimesh."""

import numpy as np
import pytest
import trimesh

from pystipple.errors import InputError
from pystipple.geometry.binary_meshes import read_binary_mesh
from pystipple.geometry.mesh_files import read_mesh


def reference(path):
    loaded = trimesh.load(str(path), force="mesh", process=False)
    return np.asarray(loaded.vertices, np.float64), np.asarray(loaded.faces, np.int64)


def same_as_trimesh(path):
    got = read_binary_mesh(path)
    assert got is not None, f"{path.name} was left to trimesh"
    want = reference(path)
    return np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


@pytest.mark.parametrize("ext", ["ply", "stl"])
def test_trimesh_written_files_far_from_the_origin_and_tiny(tmp_path, ext):
    for name, mesh in [("sphere", trimesh.creation.icosphere(4)),
                       ("far", trimesh.creation.icosphere(2).apply_translation([1e5, -3e4, 7])),
                       ("tiny", trimesh.creation.box().apply_scale(1e-6))]:
        path = tmp_path / f"{name}.{ext}"
        mesh.export(path)
        assert same_as_trimesh(path)


def test_ply_with_normals_and_colours_and_vtk_writers(tmp_path):
    vtk = pytest.importorskip("vtkmodules.vtkIOPLY")
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkIOGeometry import vtkSTLWriter

    mesh = trimesh.creation.icosphere(3)
    mesh.visual.vertex_colors = np.tile([200, 10, 30, 255], (len(mesh.vertices), 1))
    coloured = tmp_path / "coloured.ply"
    mesh.export(coloured, vertex_normal=True)
    assert b"property uchar red" in coloured.read_bytes()[:600]
    assert same_as_trimesh(coloured)
    sphere = vtkSphereSource()
    sphere.SetThetaResolution(30)
    sphere.SetPhiResolution(20)
    sphere.Update()
    for writer, name in ((vtk.vtkPLYWriter(), "vtk.ply"), (vtkSTLWriter(), "vtk.stl")):
        writer.SetFileName(str(tmp_path / name))
        writer.SetInputData(sphere.GetOutput())
        writer.SetFileTypeToBinary()
        writer.Write()
        assert same_as_trimesh(tmp_path / name)


def test_other_files_are_left_to_trimesh_and_read_as_before(tmp_path):
    mesh = trimesh.creation.icosphere(2)
    ascii_ply, ascii_stl = tmp_path / "a.ply", tmp_path / "a.stl"
    mesh.export(ascii_ply, encoding="ascii")
    ascii_stl.write_text(trimesh.exchange.stl.export_stl_ascii(mesh))
    quads = tmp_path / "quad.ply"
    quads.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                      b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
                      b"property list uchar int vertex_indices\nend_header\n"
                      + np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "<f4").tobytes()
                      + bytes([4]) + np.arange(4, dtype="<i4").tobytes())
    for path in (ascii_ply, ascii_stl, quads):
        assert read_binary_mesh(path) is None
    for path in (ascii_ply, ascii_stl):
        got = read_mesh(path)
        want = reference(path)
        assert np.array_equal(got.vertices, want[0]) and np.array_equal(got.faces, want[1])
    assert read_mesh(quads).face_count == 2  # trimesh splits the quad


def test_cut_and_empty_files_say_so_on_one_line(tmp_path):
    mesh = trimesh.creation.icosphere(2)
    for ext in ("ply", "stl"):
        whole = tmp_path / f"whole.{ext}"
        mesh.export(whole)
        cut = tmp_path / f"cut.{ext}"
        cut.write_bytes(whole.read_bytes()[:-7])
        assert read_binary_mesh(cut) is None  # sizes disagree: trimesh decides
        with pytest.raises(InputError) as err:
            read_mesh(cut)
        assert str(cut) in str(err.value) and "\n" not in str(err.value)
    empty = tmp_path / "empty.ply"
    empty.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                      b"property float y\nproperty float z\nelement face 0\n"
                      b"property list uchar int vertex_indices\nend_header\n")
    with pytest.raises(InputError) as err:
        read_mesh(empty)
    assert str(empty) in str(err.value)


def test_a_batch_worker_reads_its_meshes_without_trimesh(tmp_path):
    import subprocess
    import sys

    path = tmp_path / "s.ply"
    trimesh.creation.icosphere(3).export(path)
    code = ("import sys; import pystipple.batch.preload\n"
            "from pystipple.geometry.mesh_files import read_mesh\n"
            f"m = read_mesh({str(path)!r}); print(m.face_count, 'trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["1280", "False"]
