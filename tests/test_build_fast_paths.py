"""The build's fast paths give the arrays the plain formulas give, bit for bit: pictures drawn
from them stay byte-identical."""

import numpy as np
import pytest

from pystipple.geometry.edges import Edges
from pystipple.geometry.feature_lines import ContourCulling, welded
from pystipple.geometry.mesh import may_repeat_rows as _may_repeat
from pystipple.geometry.mesh import Mesh, _normalized, face_cross, vertex_normals


def random_mesh(seed, vertices=400, faces=900, offset=0.0):
    """Random triangles over shared vertices: repeated and non-manifold edges, some unused
    vertices, degenerate faces (a corner twice)."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(vertices, 3)) * 10.0 ** rng.integers(-6, 6) + offset
    f = rng.integers(0, vertices - 5, size=(faces, 3))
    f[:7, 1] = f[:7, 0]
    return v, f


def reference_normals(v, f):
    normals = np.zeros_like(v)
    cross = face_cross(v, f)
    for corner in range(3):
        np.add.at(normals, f[:, corner], cross)
    return _normalized(normals)


def reference_edges(faces, vertex_count):
    m = len(faces)
    pairs = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    key = pairs.min(axis=1) * np.int64(vertex_count) + pairs.max(axis=1)
    unique, inverse = np.unique(key, return_inverse=True)
    count = np.bincount(inverse, minlength=len(unique))
    order = np.argsort(inverse, kind="stable")
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    row_face = np.tile(np.arange(m), 3)
    adjacent = np.full((len(unique), 2), -1, dtype=np.int64)
    adjacent[:, 0] = row_face[order[start]]
    two = count >= 2
    adjacent[two, 1] = row_face[order[start[two] + 1]]
    return (np.stack([unique // vertex_count, unique % vertex_count], axis=1),
            inverse.reshape(3, m).T, adjacent, count)


def same(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("seed", range(6))
def test_vertex_normals_and_edges_are_the_plain_formulas_bit_for_bit(seed):
    v, f = random_mesh(seed, offset=1e5 if seed % 2 else 0.0)
    assert same(vertex_normals(v, f), reference_normals(v, f))
    edges = Edges.of(f, len(v))
    for got, want in zip((edges.vertices, edges.of_face, edges.faces, edges.face_count),
                         reference_edges(f, len(v)), strict=True):
        assert same(got, np.asarray(want)) or (got.tolist() == want.tolist()
                                               and got.dtype == np.int64)


def test_normals_of_unused_vertices_and_a_huge_mesh(sphere):
    v = np.vstack([sphere.vertices, [[5.0, 5.0, 5.0]]])  # a vertex no face uses: +z
    n = vertex_normals(v, sphere.faces)
    assert np.array_equal(n[-1], [0.0, 0.0, 1.0])
    assert same(n, reference_normals(v, sphere.faces))
    grid = 400  # a 320,000-face sheet, ties everywhere (every normal exactly +z)
    x, y = np.meshgrid(np.arange(grid, dtype=float), np.arange(grid, dtype=float))
    verts = np.stack([x.ravel(), y.ravel(), np.zeros(grid * grid)], axis=1)
    i = np.arange(grid * grid).reshape(grid, grid)[:-1, :-1].ravel()
    faces = np.concatenate([np.stack([i, i + 1, i + grid], 1),
                            np.stack([i + 1, i + grid + 1, i + grid], 1)])
    assert same(vertex_normals(verts, faces), reference_normals(verts, faces))


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_culling_groups_are_the_plain_minimum_and_maximum(torus, offset):
    v = torus.vertices + offset
    culling = ContourCulling(v, torus.faces, torus.normals)
    # the plain formulas: np.minimum.at and np.maximum.at per corner of each group
    order = culling.order
    group = np.empty(len(order), dtype=np.int64)
    group[order] = np.arange(len(order)) // ContourCulling.GROUP
    g = np.repeat(group, 3)
    corner = torus.faces.reshape(-1)
    cosine = np.einsum("ij,ij->i", torus.normals[corner], culling.axis[g])
    min_cos = np.full(len(culling.starts), 1.0)
    np.minimum.at(min_cos, g, cosine)
    cone = np.arccos(np.clip(min_cos, -1.0, 1.0))
    radius = np.zeros(len(culling.starts))
    np.maximum.at(radius, g, np.linalg.norm(v[corner] - culling.center[g], axis=1))
    assert same(culling.cone, cone) and same(culling.radius, radius)


def test_a_mesh_without_repeated_vertices_is_not_welded_and_one_with_them_is(sphere):
    assert welded(sphere) is sphere and not _may_repeat(sphere.vertices)
    # -0.0 and 0.0 are the same point, as np.unique has them
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -0.0]])
    assert _may_repeat(v)
    mesh = Mesh(v, np.array([[0, 1, 2], [3, 2, 1]]))
    merged = welded(mesh)
    assert merged is not mesh and len(merged.vertices) == 3
    assert np.array_equal(merged.faces, [[0, 2, 1], [0, 1, 2]])
    assert not _may_repeat(v[:1]) and not _may_repeat(np.zeros((0, 3)))


def test_column_bounds_are_the_axis_reductions():
    from pystipple.geometry.mesh import _largest_magnitude, column_bounds

    rng = np.random.default_rng(9)
    for offset in (0.0, 1e5, -3e7):
        p = rng.normal(size=(50_001, 3)) * 1e-3 + offset
        p[::7, 2] = p[0, 2]  # ties
        assert same(column_bounds(p), np.array([p.min(axis=0), p.max(axis=0)]))
        assert _largest_magnitude(p) == np.abs(p).max()
    one = np.array([[1.0, -2.0, 3.0]])
    assert same(column_bounds(one), np.vstack([one, one]))
    assert _largest_magnitude(-np.ones((3, 3)) * 1e30) == 1e30


@pytest.mark.parametrize("open_mesh", [False, True])
def test_what_smoothing_found_prepares_the_mesh_as_finding_it_again_would(sphere, open_mesh):
    from pystipple.geometry.draw_preparation import prepare_for_drawing
    from pystipple.surfaces.smoothing import smooth_known

    mesh = sphere
    if open_mesh:
        mesh = Mesh(sphere.vertices, sphere.faces[sphere.vertices[sphere.faces][:, 0, 2] < 0.5])
    out, known = smooth_known(mesh, "taubin", 10)
    assert known["closed"] == (not open_mesh) and ("volume" in known) == (not open_mesh)
    if not open_mesh:
        assert known["volume"] == out.volume()
    a, b = prepare_for_drawing(out, **known), prepare_for_drawing(out)
    assert (a.closed, a.flip_normals) == (b.closed, b.flip_normals)
    assert same(a.vertex_order, b.vertex_order) and same(a.index_data, b.index_data)


def test_row_norms_and_smoothed_normals_are_the_plain_formulas(torus):
    from pystipple.geometry.feature_lines import smooth_normals
    from pystipple.geometry.mesh import row_norms

    rng = np.random.default_rng(2)
    for scale in (1e-300, 1e-8, 1.0, 1e150):
        a = rng.normal(size=(20_000, 3)) * scale
        a[:5] = 0.0
        assert same(row_norms(a), np.linalg.norm(a, axis=1))
    edges = Edges.of(torus.faces, len(torus.vertices))
    normals = torus.normals.copy()
    normals[:3] = 0.0  # a zero normal stays zero where its neighbours cancel too
    n = normals
    i, j = edges.vertices[:, 0], edges.vertices[:, 1]
    for _ in range(8):  # the plain formula, on the (N, 3) array
        summed = n.copy()
        for axis in range(3):
            summed[:, axis] += (np.bincount(i, weights=n[j, axis], minlength=len(n))
                                + np.bincount(j, weights=n[i, axis], minlength=len(n)))
        length = np.linalg.norm(summed, axis=1, keepdims=True)
        n = np.where(length > 0, summed / np.where(length > 0, length, 1.0), n)
    assert same(smooth_normals(normals, edges, 8), n)
    assert smooth_normals(normals, edges, 0) is normals


def reference_occupancy(vertices, faces, origin, voxel, shape):
    """Every triangle sampled on its barycentric lattice, cells set by three indices."""
    grid = np.zeros(shape, dtype=bool)
    q = ((np.asarray(vertices, dtype=np.float64) - origin) / voxel).astype(np.float32)
    t = q[faces]
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in
                              (t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], t[:, 0] - t[:, 2])], axis=0))
    steps = np.maximum(1, np.ceil(2.0 * longest)).astype(np.int64)
    for m in np.unique(steps):
        group = t[steps == m]
        i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
        keep = i + j <= m
        u, v = (i[keep] / m).astype(np.float32), (j[keep] / m).astype(np.float32)
        w = 1.0 - u - v
        points = (w[None, :, None] * group[:, None, 0] + u[None, :, None] * group[:, None, 1]
                  + v[None, :, None] * group[:, None, 2]).reshape(-1, 3)
        cell = np.clip(points.astype(np.int32), 0, np.array(shape) - 1)
        grid[cell[:, 0], cell[:, 1], cell[:, 2]] = True
    return grid


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_occupancy_sets_the_cells_the_lattices_set(sphere, offset):
    from pystipple.geometry.occlusion import occupancy

    # small triangles (corners only) and large ones (lattices), some beyond the grid
    v = np.vstack([sphere.vertices * 3.0, [[0.0, 0.0, 0.0], [6.0, 0.5, 0.0], [0.5, 5.0, 4.0],
                                          [40.0, 40.0, 40.0]]]) + offset
    n = len(sphere.vertices)
    f = np.vstack([sphere.faces, [[n, n + 1, n + 2], [n + 1, n + 2, n + 3]]])
    origin = np.full(3, offset - 3.5)
    for voxel, shape in ((1.0, (12, 12, 12)), (0.25, (30, 30, 30)), (0.05, (140, 150, 140))):
        assert np.array_equal(occupancy(v, f, origin, voxel, shape),
                              reference_occupancy(v, f, origin, voxel, shape))


def test_coincident_vertices_are_np_uniques_groups():
    from pystipple.geometry.mesh import coincident_vertices

    rng = np.random.default_rng(4)
    v = rng.integers(-2, 3, size=(400, 3)).astype(np.float64)  # many repeats
    v[rng.random(400) < 0.2, 1] *= -1.0  # -0.0 where the value was 0.0
    first, inverse = coincident_vertices(v)
    unique, index, back = np.unique(v, axis=0, return_index=True, return_inverse=True)
    assert np.array_equal(first, index) and np.array_equal(inverse, back.reshape(-1))
    assert np.array_equal(v[first], unique)
    assert coincident_vertices(np.arange(12.0).reshape(4, 3)) is None
    assert coincident_vertices(np.zeros((1, 3))) is None


def test_edge_pairs_are_the_edges_less_their_degenerate_rows():
    from pystipple.geometry.edges import Edges, edge_pairs, neighbour_sum

    rng = np.random.default_rng(5)
    faces = rng.integers(0, 30, size=(200, 3))
    faces[:10, 1] = faces[:10, 0]  # degenerate faces: one edge joins a vertex to itself
    pairs = edge_pairs(faces, 30)
    every = Edges.of(faces, 30).vertices
    assert np.array_equal(pairs, every[every[:, 0] != every[:, 1]])
    plain = {tuple(sorted(e)) for f in faces.tolist() for e in ((f[0], f[1]), (f[1], f[2]),
                                                                 (f[2], f[0])) if e[0] != e[1]}
    assert [tuple(p) for p in pairs.tolist()] == sorted(plain)
    values = rng.random(30)
    expected = np.zeros(30)
    for a, b in pairs.tolist():
        expected[a] += values[b]
        expected[b] += values[a]
    assert np.allclose(neighbour_sum(values, pairs[:, 0], pairs[:, 1], 30), expected,
                       rtol=1e-14, atol=0)
