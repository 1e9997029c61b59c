"""The mapper's preparation, made once and kept: the same arrays as the mapper made before."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.cluster_culling import CLUSTER_SIZE, Clusters
from pystipple.geometry.draw_preparation import DrawPreparation, prepare_for_drawing
from pystipple.geometry.mesh import Mesh
from pystipple.render.mapper import StippleMapper

from conftest import plane_mesh


def locality_order_before(vertices, faces):
    """``geometry.vertex_order.locality_order`` before issue 23 (its code, inline)."""
    from pystipple.geometry.vertex_order import _spread_bits

    faces = np.asarray(faces, dtype=np.int64)
    centroids = np.asarray(vertices, dtype=np.float64)[faces].mean(axis=1)
    low, high = centroids.min(axis=0), centroids.max(axis=0)
    scale = (2 ** 10 - 1) / np.maximum(high - low, 1e-300)
    cells = ((centroids - low) * scale).astype(np.int64)
    code = _spread_bits(cells[:, 0]) | (_spread_bits(cells[:, 1]) << np.uint64(1)) \
        | (_spread_bits(cells[:, 2]) << np.uint64(2))
    ordered = faces[np.argsort(code, kind="stable")]
    n = len(vertices)
    first_use = np.full(n, faces.size, dtype=np.int64)
    used, first = np.unique(ordered.reshape(-1), return_index=True)
    first_use[used] = first
    vertex_order = np.argsort(first_use, kind="stable")
    new_index = np.empty(n, dtype=np.int64)
    new_index[vertex_order] = np.arange(n)
    return vertex_order, new_index[ordered]


def clusters_before(vertices, faces, size=CLUSTER_SIZE):
    """``Clusters.of`` before issue 23 (its code, inline)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    count = len(f)
    k = -(-count // size)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    length = np.linalg.norm(n, axis=1)
    degenerate = length < 1e-300
    n = n / np.where(degenerate, 1.0, length)[:, None]
    index = np.minimum(np.arange(k * size), count - 1).reshape(k, size)
    corners = v[f[index.ravel()]].reshape(k, size * 3, 3)
    low, high = corners.min(axis=1), corners.max(axis=1)
    centre = 0.5 * (low + high)
    normals = n[index]
    mean = normals.sum(axis=1)
    axis = mean / np.maximum(np.linalg.norm(mean, axis=1), 1e-300)[:, None]
    cos = np.einsum("kti,ki->kt", normals, axis)
    half = np.arccos(np.clip(cos.min(axis=1), -1.0, 1.0))
    half[degenerate[index].any(axis=1)] = np.pi
    offset = np.einsum("kti,kti->kt", v[f[index, 0]] - centre[:, None, :], normals).min(axis=1)
    return Clusters(centre, axis, half, offset, size, count)


def mapper_arrays_before(mesh):
    """What ``StippleMapper.__init__`` computed before issue 23 (its code, inline)."""
    bounds = mesh.bounds
    anchor = 0.5 * (bounds[0] + bounds[1])
    closed = mesh.is_closed()
    faces = mesh.faces
    if closed and mesh.volume() < 0.0:
        faces = faces[:, ::-1]
    normals = mesh.normals
    t = (mesh.vertices - anchor)[faces]
    face_normals = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    agreement = np.einsum("ij,ij->", face_normals, normals[faces].sum(axis=1))
    if agreement < 0.0:
        if closed:
            normals = -normals
        else:
            faces = faces[:, ::-1]
    vertex_order, faces = locality_order_before(mesh.vertices, faces)
    local = (mesh.vertices[vertex_order] - anchor).astype(np.float32)
    vertex_data = np.ascontiguousarray(
        np.hstack([local, normals[vertex_order].astype(np.float32)]), dtype=np.float32)
    index_type = np.uint16 if len(mesh.vertices) < 65536 else np.uint32  # (as before)
    index_data = np.ascontiguousarray(faces.reshape(-1), dtype=index_type)
    clusters = clusters_before(local, faces) if closed and len(faces) >= 4 * CLUSTER_SIZE \
        else None
    return dict(closed=closed, anchor=anchor, vertex_order=vertex_order, vertex_data=vertex_data,
                index_data=index_data, clusters=clusters, lit=normals)


def identical(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def meshes():
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh

    sphere = from_trimesh(trimesh.creation.icosphere(4), name="sphere")
    big = from_trimesh(trimesh.creation.icosphere(7), name="big")  # 327,680 faces, uint32
    inward = Mesh(sphere.vertices, sphere.faces[:, ::-1], name="inward")
    flipped = Mesh(sphere.vertices, sphere.faces, -sphere.normals, name="normals inward")
    plane = plane_mesh()
    back = Mesh(plane.vertices, plane.faces, -plane.normals, name="plane, normals behind")
    far = Mesh(sphere.vertices * 1e-3 + (1e5, -1e5, 1e5), sphere.faces, name="far and tiny")
    sliver = Mesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 1e-9], [0, 1, 0.0]]),
                  np.array([[0, 1, 2], [0, 1, 3]]), name="sliver")
    # unused vertices (drawn last, in their order) and faces sharing a centroid (ties)
    extra = Mesh(np.vstack([sphere.vertices, [[9.0, 9.0, 9.0], [8.0, 8.0, 8.0]]]),
                 np.vstack([sphere.faces, sphere.faces[:40, [1, 2, 0]]]), name="unused and ties")
    return [sphere, big, inward, flipped, plane, back, far, sliver, extra]


@pytest.mark.parametrize("mesh", meshes(), ids=lambda m: m.name)
def test_mapper_arrays_are_byte_identical_to_before(mesh):
    before = mapper_arrays_before(mesh)
    for mapper in (StippleMapper(mesh), StippleMapper(mesh, prepared=prepare_for_drawing(mesh))):
        assert mapper.closed == before["closed"]
        assert np.array_equal(mapper.anchor, before["anchor"])
        for name in ("vertex_order", "vertex_data", "index_data"):
            assert identical(getattr(mapper, name), before[name]), name
        assert identical(mapper._lit_normals, before["lit"])
        if before["clusters"] is None:
            assert mapper.clusters is None
        else:
            for name in ("centre", "axis", "half_angle", "min_offset"):
                assert identical(getattr(mapper.clusters, name),
                                 getattr(before["clusters"], name)), name
            assert (mapper.clusters.size, mapper.clusters.faces) == (
                before["clusters"].size, before["clusters"].faces)


@pytest.mark.parametrize("mesh", meshes()[:5], ids=lambda m: m.name)
def test_stored_preparation_reads_back_the_same(mesh):
    prepared = prepare_for_drawing(mesh)
    arrays = prepared.arrays()
    assert arrays["vertex_order"].dtype == np.int32  # half the bytes on disk
    back = DrawPreparation.from_arrays(arrays)
    a, b = StippleMapper(mesh, prepared=back), StippleMapper(mesh)
    for name in ("vertex_order", "vertex_data", "index_data"):
        assert identical(getattr(a, name), getattr(b, name))
    assert (a.clusters is None) == (b.clusters is None)
    if a.clusters is not None:
        assert identical(a.clusters.min_offset, b.clusters.min_offset)
        assert a.draw_ranges(cull_eye=np.array([0.0, 0.0, 9.0]))[1].sum() == \
            b.draw_ranges(cull_eye=np.array([0.0, 0.0, 9.0]))[1].sum()


def test_stale_or_foreign_preparations_are_refused():
    sphere, plane = meshes()[0], plane_mesh()
    arrays = prepare_for_drawing(sphere).arrays()
    assert DrawPreparation.from_arrays({**arrays, "code": np.array("other code")}) is None
    assert DrawPreparation.from_arrays({**arrays, "format": np.array([99, 1, 0])}) is None
    assert DrawPreparation.from_arrays({k: v for k, v in arrays.items()
                                        if k != "index_data"}) is None
    with pytest.raises(ValueError, match="another mesh"):
        StippleMapper(plane, prepared=prepare_for_drawing(sphere))
    order = np.arange(4, dtype=np.int64)
    with pytest.raises(InputError, match="beyond the 4 vertices"):
        DrawPreparation(False, False, order, np.array([0, 1, 4], np.uint16))
    with pytest.raises(InputError, match="whole triangles"):
        DrawPreparation(False, False, order, np.array([0, 1], np.uint16))
    with pytest.raises(InputError, match="int64"):
        DrawPreparation(False, False, order.astype(np.int32), np.array([0, 1, 2], np.uint16))


def test_zero_area_is_refused_by_the_preparation():
    line = Mesh(np.array([[1e5, 0, 0], [1e5 + 1, 0, 0], [1e5 + 2, 0, 0]]), np.array([[0, 1, 2]]),
                name="line")
    with pytest.raises(InputError, match="zero area"):
        prepare_for_drawing(line)
