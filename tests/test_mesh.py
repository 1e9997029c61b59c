import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh import Mesh, vertex_normals
from pystipple.geometry.mesh_files import read_mesh

TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_tetrahedron_is_closed_with_positive_volume():
    m = Mesh(TETRA_V, TETRA_F)
    assert m.is_closed()
    assert m.volume() == pytest.approx(1.0 / 6.0)
    assert np.allclose(np.linalg.norm(m.normals, axis=1), 1.0)


def test_open_mesh_is_not_closed():
    assert not Mesh(TETRA_V, TETRA_F[:3]).is_closed()


@pytest.mark.parametrize("vertices, faces, field", [
    (TETRA_V, np.zeros((0, 3), int), "faces"),
    (TETRA_V, TETRA_F + 1, "faces"),
    (TETRA_V, -TETRA_F - 1, "faces"),
    (np.where(TETRA_V == 1, np.nan, TETRA_V), TETRA_F, "vertices"),
    (np.where(TETRA_V == 1, np.inf, TETRA_V), TETRA_F, "vertices"),
    (TETRA_V[:, :2], TETRA_F, "vertices"),
    (TETRA_V, TETRA_F[:, :2], "faces"),
])
def test_bad_meshes_name_the_field(vertices, faces, field):
    with pytest.raises(InputError) as info:
        Mesh(vertices, faces, name="bad")
    assert info.value.field == field
    assert str(info.value).startswith("bad: " + field)


def test_degenerate_normals_get_a_defined_fallback():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], dtype=float)  # zero-area face
    n = vertex_normals(v, np.array([[0, 1, 2]]))
    assert np.all(np.isfinite(n)) and np.allclose(n, [0, 0, 1])
    m = Mesh(v, np.array([[0, 1, 2]]), normals=np.full((3, 3), np.nan))
    assert np.allclose(m.normals, [0, 0, 1])


@pytest.mark.parametrize("content, suffix, message", [
    (None, ".stl", "no such file"),
    (b"", ".stl", "empty"),
    (b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0", ".stl", ""),
    (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n", ".ply", ""),
    (b"v 0 0 0\n", ".obj", ""),
    (b"hello", ".xyz", "unsupported mesh format"),
])
def test_unreadable_mesh_files(tmp_path, content, suffix, message):
    path = tmp_path / f"broken{suffix}"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError) as info:
        read_mesh(path)
    assert str(path) in str(info.value)
    assert message in str(info.value)


def test_reads_each_supported_format(tmp_path):
    import trimesh

    tm = trimesh.creation.box()
    for suffix in (".stl", ".ply", ".obj", ".off"):
        path = tmp_path / f"box{suffix}"
        tm.export(path)
        mesh = read_mesh(path)
        assert mesh.face_count == 12
        assert mesh.volume() == pytest.approx(1.0, rel=1e-6)


def test_package_import_loads_no_opengl():
    import subprocess
    import sys

    from conftest import subprocess_env

    code = ("import sys, pystipple; m = pystipple.Mesh; a = pystipple.Actor; "
            "print(any(k.startswith('OpenGL') for k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=subprocess_env())
    assert out.stdout.strip() == "False", out.stderr


def test_volume_far_from_the_origin():
    m = Mesh(TETRA_V + np.array([1e6, -7e5, 3e5]), TETRA_F)
    assert m.volume() == pytest.approx(1.0 / 6.0, rel=1e-6)


def test_binary_stl_truncated(tmp_path):
    import trimesh

    path = tmp_path / "box.stl"
    trimesh.creation.box().export(path)
    path.write_bytes(path.read_bytes()[:200])  # header says 12 triangles, body holds 2
    with pytest.raises(InputError) as info:
        read_mesh(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("text, field", [
    ("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "vertices"),
    ("v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n", "vertices"),
])
def test_non_finite_vertices_in_a_file(tmp_path, text, field):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_mesh(path)
    assert str(path) in str(info.value) and info.value.field == field


def test_out_of_range_face_in_a_file(tmp_path):
    path = tmp_path / "bad.off"
    path.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(InputError) as info:
        read_mesh(path)
    assert str(path) in str(info.value)


def test_unreadable_file_is_reported(tmp_path, monkeypatch):
    import os

    path = tmp_path / "locked.stl"
    path.write_bytes(b"solid x\nendsolid x\n")
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p) == str(path) else
                        real_access(p, mode))  # root reads anything: pretend we may not
    with pytest.raises(InputError, match="not readable"):
        read_mesh(path)


def _closed_by_unique(faces):
    """The closedness test of before: np.unique over the sorted edge rows."""
    edges = np.sort(np.asarray(faces)[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    return bool(np.all(counts == 2))


def test_closedness_of_open_closed_non_manifold_and_degenerate_meshes():
    import trimesh

    from pystipple.geometry.mesh import edges_paired

    sphere = trimesh.creation.icosphere(5)  # 20480 faces
    shifted = np.vstack([TETRA_V, TETRA_V + (5.0, 0.0, 0.0)])
    cases = {
        "tetrahedron": (TETRA_V, TETRA_F, True),
        "two apart": (shifted, np.vstack([TETRA_F, TETRA_F + 4]), True),
        "one face": (TETRA_V, TETRA_F[:1], False),
        "open": (TETRA_V, TETRA_F[:3], False),
        "twice the same": (TETRA_V, np.vstack([TETRA_F, TETRA_F]), False),  # every edge 4 times
        # two tetrahedra sharing one edge (0-1): that edge has four faces
        "shared edge": (np.vstack([TETRA_V, [[0.5, -1, 0], [0.5, 0, -1]]]),
                        np.vstack([TETRA_F, [[0, 1, 4], [0, 5, 1], [0, 4, 5], [1, 5, 4]]]), False),
        # a fin: a third face on edge 0-1
        "fin": (np.vstack([TETRA_V, [[0.5, -1, -1]]]), np.vstack([TETRA_F, [[0, 1, 4]]]), False),
        # a face with a repeated corner: its edges (0, 0) and (0, 2) twice
        "degenerate": (TETRA_V, np.array([[0, 0, 2], [0, 2, 0]]), False),
        "degenerate closed": (TETRA_V, np.array([[0, 1, 2], [0, 2, 1]]), True),
        "sphere": (sphere.vertices, sphere.faces, True),
        "sphere with a hole": (sphere.vertices, sphere.faces[1:], False),
    }
    for name, (vertices, faces, closed) in cases.items():
        assert _closed_by_unique(faces) == closed, name
        assert Mesh(vertices, faces).is_closed() == closed, name
    # vertex numbers near 3e9: the keys still fit 64 bits
    far = TETRA_F.astype(np.int64) + 3_000_000_000
    assert edges_paired(far, 3_000_000_004) and not edges_paired(far[:3], 3_000_000_004)


def test_closedness_agrees_with_unique_on_random_meshes():
    from pystipple.geometry.mesh import edges_paired

    rng = np.random.default_rng(11)
    agreed = {True: 0, False: 0}
    for _ in range(1500):
        n = int(rng.integers(3, 9))
        faces = rng.integers(0, n, size=(int(rng.integers(1, 6)), 3))
        if rng.random() < 0.5:  # a closed-looking one: every face with its reverse
            faces = np.vstack([faces, faces[:, ::-1]])
        expected = _closed_by_unique(faces)
        assert edges_paired(faces, n) == expected
        agreed[expected] += 1
    assert min(agreed.values()) > 20  # both answers were exercised


def test_kept_mesh_takes_its_arrays_as_they_are_and_checks_them():
    m = Mesh(TETRA_V * 1e5, TETRA_F)
    kept = Mesh.kept(m.vertices, m.faces, m.normals, name="k")
    assert kept.vertices is m.vertices and kept.normals is m.normals and kept.name == "k"
    assert kept.is_closed() and kept.volume() == pytest.approx(m.volume())
    bad = [(m.vertices.astype(np.float32), m.faces, m.normals, "vertices"),
           (m.vertices, m.faces.astype(np.int32), m.normals, "faces"),
           (m.vertices, m.faces + 1, m.normals, "faces"),
           (m.vertices, m.faces, m.normals[:2], "normals"),
           (np.where(m.vertices > 0, np.nan, m.vertices), m.faces, m.normals, "vertices"),
           (m.vertices, m.faces[:0], m.normals, "faces")]
    for v, f, n, field in bad:
        with pytest.raises(InputError) as info:
            Mesh.kept(v, f, n, name="bad")
        assert info.value.field == field
