"""Feature lines on the CPU: contours, creases, suggestive contours, curvature (float64)."""

import math

import numpy as np
import pytest
import trimesh

from pystipple.geometry.curvature import curvature_tensors, principal_curvatures
from pystipple.geometry.edges import Edges
from pystipple.geometry.feature_lines import FeatureGeometry, crease_edges, curves
from pystipple.geometry.mesh import Mesh
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.surfaces.extraction import extract_surface
from pystipple.volumes.volume import Volume

from conftest import ball, plane_mesh


@pytest.fixture(scope="module")
def mc_sphere():
    """A raw marching-cubes sphere of radius 14 voxels (stair steps, no smoothing)."""
    mesh = extract_surface(Volume(ball((40, 40, 40), (19.5, 19.5, 19.5), 14.0)), labels=[1])
    return Mesh(mesh.vertices - 19.5, mesh.faces, mesh.normals)


def view_eye(azimuth, elevation, distance):
    a, e = math.radians(azimuth), math.radians(elevation)
    return distance * np.array([math.sin(a) * math.cos(e), math.sin(e), math.cos(a) * math.cos(e)])


def distance_to_segments(points, segments):
    """Distance from each point to the nearest of the (S, 2, 3) segments."""
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    t = np.einsum("psk,sk->ps", points[:, None, :] - a[None], ab) / np.maximum(
        np.einsum("sk,sk->s", ab, ab), 1e-300)
    closest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def test_sphere_contour_is_one_closed_ring_at_the_tangent_circle(sphere):
    fg = FeatureGeometry(sphere)
    eye = np.array([0.0, 0.0, 5.0])
    contour = fg.contours(eye=eye)
    assert curves(contour) == (1, 1)
    # The tangent cone from the eye touches the unit sphere at z = 1/d, radius sqrt(1 - 1/d^2).
    radius = np.linalg.norm(contour.points[:, :2], axis=1)
    # Points lie on chords of the triangulated sphere: within 0.5 % of it.
    assert np.allclose(radius, math.sqrt(1 - 1 / 25), atol=5e-3)
    # Along the view the zero crossing on an edge moves by up to a quarter edge (0.02).
    assert np.allclose(contour.points[:, 2], 0.2, atol=0.02)


def test_marching_cubes_sphere_contour_is_one_closed_curve_in_every_view(mc_sphere):
    fg = FeatureGeometry(mc_sphere)
    for step in range(12):
        contour = fg.contours(eye=view_eye(7.0 * step, 20.0 + 3.0 * step, 60.0))
        assert curves(contour) == (1, 1), f"view {step}"


def test_marching_cubes_contour_moves_smoothly_under_one_degree(mc_sphere):
    fg = FeatureGeometry(mc_sphere)
    a = fg.contours(eye=view_eye(30.0, 10.0, 60.0)).points
    b = fg.contours(eye=view_eye(31.0, 10.0, 60.0)).lines()
    # Each point of one frame lies near the next frame's curve: 1 degree moves the
    # tangent circle by about R * pi / 180 = 0.24 voxels; stair steps would jump ~1 voxel.
    assert distance_to_segments(a, b).max() < 0.5


def test_raw_normals_would_break_the_contour_into_many_loops(mc_sphere):
    """Why the normals are smoothed: the same contour on the raw normals is many loops."""
    fg = FeatureGeometry(mc_sphere, normal_smoothing=0)
    pieces, _ = curves(fg.contours(eye=view_eye(30.0, 10.0, 60.0)))
    assert pieces > 10


def test_cube_has_its_twelve_creases_and_a_sphere_none(sphere):
    cube = from_trimesh(trimesh.creation.box())
    fg = FeatureGeometry(cube)
    segments = fg.creases(60.0)
    assert segments.shape == (12, 2, 3)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    assert np.allclose(lengths, 1.0)
    assert len(FeatureGeometry(sphere).creases(30.0)) == 0
    # At exactly 90 degrees the cube's edges are not above the threshold.
    assert len(fg.creases(90.0 + 1e-6)) == 0


def test_degenerate_and_open_meshes():
    # Two faces fold by 90 degrees along edge (0, 1); the third face has zero area (its
    # corner 4 lies on edge (1, 2)), so edge (1, 2) is no crease; boundary edges never are.
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0.0]], float)
    f = np.array([[0, 1, 2], [0, 3, 1], [1, 4, 2]])
    edges = Edges.of(f, len(v))
    ids = crease_edges(v, f, edges, 45.0)
    assert [tuple(edges.vertices[i]) for i in ids] == [(0, 1)]
    plane = plane_mesh()
    fg = FeatureGeometry(plane)
    assert len(fg.creases(10.0)) == 0
    # An oblique view of a flat plane has no contour; the zero set is empty, not an error.
    assert len(fg.contours(eye=np.array([3.0, 4.0, 50.0]))) == 0


def test_far_from_the_origin_gives_the_same_contour(sphere):
    shift = np.array([1e5, -2e5, 3e5])
    eye = np.array([0.3, 0.2, 6.0])
    near = FeatureGeometry(sphere).contours(eye=eye).points
    moved = Mesh(sphere.vertices + shift, sphere.faces, sphere.normals)
    far = FeatureGeometry(moved).contours(eye=eye + shift).points - shift
    assert near.shape == far.shape and np.allclose(near, far, atol=1e-6)


def test_curvature_of_sphere_and_cylinder():
    tm = trimesh.creation.icosphere(4, radius=2.0)
    v = np.asarray(tm.vertices)
    n = v / np.linalg.norm(v, axis=1, keepdims=True)
    k1, k2 = principal_curvatures(curvature_tensors(v, n, Edges.of(tm.faces, len(v)), 2), n)
    # Smoothing across neighbouring tangent planes shrinks a tensor by well under 1 %.
    assert np.allclose(k1, 0.5, atol=5e-3) and np.allclose(k2, 0.5, atol=5e-3)
    cyl = trimesh.creation.cylinder(radius=1.5, height=30.0, sections=96)
    cyl = trimesh.Trimesh(*trimesh.remesh.subdivide_to_size(cyl.vertices, cyl.faces, 0.3))
    v = np.asarray(cyl.vertices)
    side = (np.abs(v[:, 2]) < 10.0)
    n = np.zeros_like(v)
    n[:, :2] = v[:, :2] / np.maximum(np.linalg.norm(v[:, :2], axis=1, keepdims=True), 1e-9)
    k1, k2 = principal_curvatures(curvature_tensors(v, n, Edges.of(cyl.faces, len(v)), 0), n)
    assert np.allclose(k1[side], 1 / 1.5, atol=0.02) and np.allclose(k2[side], 0.0, atol=0.02)


def test_suggestive_contours_follow_a_torus_fold_and_avoid_a_sphere(sphere, torus):
    assert len(FeatureGeometry(sphere).suggestive(eye=np.array([0.0, 1.0, 6.0]))) == 0
    fg = FeatureGeometry(torus)
    found = fg.suggestive(eye=np.array([0.0, -3.0, 4.0]))
    assert len(found) > 20
    # They lie on the inner (saddle) half of the tube, where kappa_r can vanish.
    rho = np.linalg.norm(found.points[:, :2], axis=1)
    assert np.all(rho < 1.0 + 1e-6)


@pytest.mark.parametrize("view", [dict(eye=np.array([0.3, 2.0, 4.0])),
                                  dict(eye=np.array([0.0, 0.0, 1.2])),
                                  dict(direction=np.array([0.6, 0.0, -0.8]))])
def test_culled_contours_equal_the_full_evaluation(torus, mc_sphere, view):
    from pystipple.geometry.feature_lines import contour_values, zero_crossings

    for mesh in (torus, mc_sphere):
        fg = FeatureGeometry(mesh)
        scale = 1.0 if mesh is torus else 14.0
        v = {k: (x * scale if k == "eye" else x) for k, x in view.items()}
        culled = fg.contours(**v)
        full = zero_crossings(fg.vertices, fg.faces, fg.edges,
                              contour_values(fg.vertices, fg.normals, **v))
        assert len(culled) == len(full) > 0
        assert np.array_equal(np.sort(culled.edge_of_point), np.sort(full.edge_of_point))
        assert len(fg.culling.candidate_faces(**v)) < len(mesh.faces)


def test_feature_cache_returns_what_was_computed(tmp_path, torus):
    from pystipple.geometry.feature_cache import FeatureCache

    cache = FeatureCache(tmp_path / "features")
    eye = np.array([0.0, -3.0, 4.0])
    first = FeatureGeometry(torus, cache=cache)
    fresh = first.contours(eye=eye).points, first.suggestive(eye=eye).points
    assert cache.misses == 2 and len(list((tmp_path / "features").glob("*.arrays"))) == 2
    again = FeatureGeometry(torus, cache=cache)
    assert cache.hits == 1
    assert np.array_equal(again.contours(eye=eye).points, fresh[0])
    assert np.array_equal(again.suggestive(eye=eye).points, fresh[1]) and cache.hits == 2
    # Another mesh (moved by a hair) is another key; a broken entry is rebuilt.
    moved = Mesh(torus.vertices + 1e-9, torus.faces, torus.normals)
    FeatureGeometry(moved, cache=cache)
    assert cache.misses == 3
    for path in (tmp_path / "features").glob("*.arrays"):
        path.write_bytes(b"broken")
    rebuilt = FeatureGeometry(torus, cache=cache)
    assert np.array_equal(rebuilt.contours(eye=eye).points, fresh[0])


def test_degenerate_tiny_and_non_manifold_faces_do_not_break_the_lines(sphere):
    v = sphere.vertices
    f = sphere.faces
    # Zero-area faces (a repeated corner, three collinear points) and a fin on an edge
    # (three faces on one edge) added to a sphere; and the whole thing shrunk to 1e-6.
    extra_v = np.array([[2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 0.0, 1.5]])
    n0 = len(v)
    extra_f = np.array([[n0, n0, n0 + 1], [n0, n0 + 1, n0 + 2], [f[0, 0], f[0, 1], n0 + 3]])
    mesh = Mesh(np.vstack([v, extra_v]) * 1e-6, np.vstack([f, extra_f]))
    fg = FeatureGeometry(mesh)
    assert np.all(np.isfinite(fg.normals))
    contour = fg.contours(eye=np.array([0.0, 0.0, 5e-6]))
    assert np.all(np.isfinite(contour.points)) and len(contour) > 50
    assert np.all(np.isfinite(fg.creases(30.0)))
    assert np.all(np.isfinite(fg.tensors))
    assert np.all(np.isfinite(fg.suggestive(eye=np.array([0.0, 0.0, 5e-6])).points))


def test_open_hemisphere_contour_ends_on_its_rim(sphere):
    keep = sphere.vertices[sphere.faces].mean(axis=1)[:, 2] > 0.0
    faces = sphere.faces[keep]
    used = np.unique(faces)
    remap = np.full(len(sphere.vertices), -1)
    remap[used] = np.arange(len(used))
    cap = Mesh(sphere.vertices[used], remap[faces], sphere.normals[used])
    fg = FeatureGeometry(cap, normal_smoothing=0)
    contour = fg.contours(eye=np.array([0.0, 6.0, 0.5]))
    pieces, closed = curves(contour)
    assert pieces == 1 and closed == 0  # one arc, open at the rim
    degree = np.bincount(contour.segments.ravel(), minlength=len(contour.points))
    ends = contour.points[degree == 1]
    assert len(ends) == 2 and np.all(ends[:, 2] < 0.1)  # both ends at the rim (z ~ 0)
    assert len(fg.creases(30.0)) == 0  # rim edges are boundary, not creases


def _brute_zero_set(vertices, faces, values):
    """Face by face: the segment between the two edges whose ends differ in sign (g >= 0 positive)."""
    found = []
    for face in faces:
        ends = []
        for k in range(3):
            i, j = sorted((int(face[k]), int(face[(k + 1) % 3])))
            if (values[i] >= 0.0) != (values[j] >= 0.0):
                t = values[i] / (values[i] - values[j])
                ends.append(tuple(vertices[i] + t * (vertices[j] - vertices[i])))
        assert len(ends) in (0, 2)
        if ends:
            found.append(tuple(sorted(ends)))
    return sorted(found)


def test_zero_crossings_equal_a_face_by_face_count_with_ties(mc_sphere):
    from pystipple.geometry.feature_lines import zero_crossings

    fg = FeatureGeometry(mc_sphere, normal_smoothing=0)
    rng = np.random.default_rng(3)
    # Rounded values: many vertices exactly zero, which count as positive.
    values = np.round(rng.normal(size=len(fg.vertices)), 1)
    assert np.count_nonzero(values == 0.0) > 100
    subset = rng.permutation(len(fg.faces))[: len(fg.faces) // 3]
    for ids in (None, subset):
        got = zero_crossings(fg.vertices, fg.faces, fg.edges, values, face_ids=ids)
        faces = fg.faces if ids is None else fg.faces[ids]
        want = _brute_zero_set(fg.vertices, faces, values)
        # A point at t = 0 sits on a vertex, so segments may coincide: compare as lists.
        segs = sorted(tuple(sorted(map(tuple, s))) for s in got.lines())
        assert len(got) == len(want) and segs == want
        # Ascending face order, and each point on its own edge.
        assert np.all(np.diff(got.edge_of_point) > 0)


def test_contours_stay_exact_while_culling_rests(mc_sphere):
    """On a noisy mesh the culling keeps most faces and rests; the set must not change."""
    from pystipple.geometry.feature_lines import contour_values, zero_crossings

    # The offset form of g agrees with n . (p - eye) to rounding.
    eye = view_eye(0.0, 15.0, 60.0)
    smooth = FeatureGeometry(mc_sphere)
    direct = contour_values(smooth.vertices, smooth.normals, eye=eye)
    assert np.allclose(smooth.contour_values(eye=eye), direct, rtol=0.0, atol=1e-12 * 60.0)

    fg = FeatureGeometry(mc_sphere, normal_smoothing=0)  # raw normals: culling keeps many
    for step in range(FeatureGeometry.CULLING_REST + 3):
        eye = view_eye(5.0 * step, 15.0, 60.0)
        got = fg.contours(eye=eye)
        full = zero_crossings(fg.vertices, fg.faces, fg.edges, fg.contour_values(eye=eye))
        assert np.array_equal(got.points, full.points)
        assert np.array_equal(got.segments, full.segments)
        if step == 0:
            assert fg._culling_rest == FeatureGeometry.CULLING_REST


def _walk_pieces(level_set):
    """Each piece as its list of point indices in curve order (a Python walk), and
    whether it is closed; the twin of ``chains``' pointer doubling."""
    nxt = {int(a): int(b) for a, b in level_set.segments}
    has_prev = {int(b) for _, b in level_set.segments}
    seen, pieces = set(), []
    starts = [p for p in nxt if p not in has_prev] + sorted(nxt)
    for start in starts:
        if start in seen:
            continue
        walk, p = [start], start
        seen.add(start)
        while p in nxt and nxt[p] not in seen:
            p = nxt[p]
            walk.append(p)
            seen.add(p)
        pieces.append((walk, nxt.get(p) == start))
    return pieces


def _chain_length(points, walk, closed):
    path = points[walk + walk[:1]] if closed else points[walk]
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


@pytest.mark.parametrize("open_mesh", [False, True])
def test_chains_keep_each_curve_as_chords_between_its_own_points(mc_sphere, open_mesh):
    from pystipple.geometry.feature_lines import chains

    mesh = mc_sphere
    if open_mesh:  # the upper half: contours end on the rim (open chains)
        keep = mesh.vertices[mesh.faces].mean(axis=1)[:, 2] > 2.0
        used = np.unique(mesh.faces[keep])
        remap = np.full(len(mesh.vertices), -1)
        remap[used] = np.arange(len(used))
        mesh = Mesh(mesh.vertices[used], remap[mesh.faces[keep]], mesh.normals[used])
    fg = FeatureGeometry(mesh, normal_smoothing=0)  # raw normals: many small loops
    contour = fg.contours(eye=view_eye(20.0, 10.0, 60.0))
    pieces = _walk_pieces(contour)
    assert any(not closed for _, closed in pieces) == open_mesh
    lengths = [_chain_length(contour.points, w, c) for w, c in pieces]
    shortest, step = np.median(lengths), 3.0
    got = chains(contour, shortest, step)
    got_pieces = _walk_pieces(got)
    wanted = [(w, c) for (w, c), length in zip(pieces, lengths) if length >= shortest]
    assert 0 < len(wanted) < len(pieces) and len(got_pieces) == len(wanted)
    # Every chain visits a subset of its curve's points in the curve's order, keeps both
    # ends of an open curve, and its chords are about one step long.
    where = {int(e): i for i, e in enumerate(contour.edge_of_point)}
    by_start = {}
    for walk, closed in wanted:
        for k, p in enumerate(walk):
            by_start[p] = (walk, closed, k)
    original_step = np.linalg.norm(np.diff(contour.lines(), axis=1), axis=2).max()
    for walk, closed in got_pieces:
        source = [where[int(got.edge_of_point[p])] for p in walk]
        curve, curve_closed, _ = by_start[source[0]]
        assert closed == curve_closed
        ranks = [by_start[s][2] for s in source]
        if closed:  # rotate to start at the lowest rank
            k = int(np.argmin(ranks))
            ranks = ranks[k:] + ranks[:k]
        else:
            assert source[0] == curve[0] and source[-1] == curve[-1]
        assert ranks == sorted(ranks) and len(set(ranks)) == len(ranks)
        assert np.allclose(got.points[walk], contour.points[source])
        chords = np.linalg.norm(np.diff(got.points[walk + (walk[:1] if closed else [])],
                                        axis=0), axis=1)
        assert chords.max() <= step + 2 * original_step
        if _chain_length(got.points, walk, closed) > 4 * step:
            assert np.median(chords) > 0.5 * step
    # With no step, exactly the segments of the pieces kept.
    full = chains(contour, shortest, 0.0)
    kept = sorted(tuple(sorted(map(tuple, s))) for s in full.lines())
    from pystipple.geometry.feature_lines import without_short_pieces

    ref = without_short_pieces(contour, shortest)
    assert kept == sorted(tuple(sorted(map(tuple, s))) for s in ref.lines())


def test_chains_of_unoriented_segments_only_drop_short_pieces():
    from pystipple.geometry.feature_lines import LevelSet, chains, without_short_pieces

    # Three segments meeting in one point (a fork): no chain order exists.
    points = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [5, 5, 5], [5.1, 5, 5]])
    fork = LevelSet(points, np.array([[0, 1], [0, 2], [0, 3], [4, 5]]), np.arange(6))
    got = chains(fork, min_length=0.5, step=10.0)
    assert np.array_equal(got.segments, without_short_pieces(fork, 0.5).segments)
    assert len(got) == 3


def test_crease_joints_are_each_crease_vertex_once():
    box = from_trimesh(trimesh.creation.box((1.0, 0.8, 0.6)).subdivide().subdivide())
    fg = FeatureGeometry(box)
    segments = fg.creases(60.0)
    joints = fg.crease_joints(60.0)
    assert len(segments) == 12 * 4 and len(joints) == 8 + 12 * 3  # corners + inner edge points
    assert set(map(tuple, joints)) == set(map(tuple, segments.reshape(-1, 3)))
    assert len(fg.crease_joints(100.0)) == 0


def test_neighbour_summer_matches_bincount_bit_for_bit():
    # the sparse products must add each vertex's neighbours in the order bincount does
    from pystipple.geometry.edges import Edges, neighbour_sum, neighbour_summer

    rng = np.random.default_rng(3)
    faces = rng.integers(0, 400, size=(1500, 3))
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])]
    edges = Edges.of(faces, 410)  # ten vertices on no edge
    i, j = edges.vertices[:, 0], edges.vertices[:, 1]
    values = rng.normal(size=(410, 3)) * 10.0 ** rng.integers(-8, 8, size=(410, 1))
    summed = neighbour_summer(i, j, 410)(values)
    for k in range(3):
        assert np.array_equal(summed[:, k], neighbour_sum(values[:, k], i, j, 410))
    assert np.array_equal(neighbour_summer(i, j, 410)(values[:, 0]), summed[:, 0])
