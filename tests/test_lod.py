"""Levels of detail: measured level errors, and the per-frame choice against brute force."""

import math

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh import Mesh
from pystipple.geometry.surface_error import point_triangle_distance
from pystipple.render.camera import Camera
from pystipple.render.lod import (LevelChoice, coarsest_within, nearest_distance,
                                  projected_error)


# -- the projected error against brute-force projection ---------------------------
def _pixels(camera, points, width, height):
    """(column, row) pixel coordinates through the camera's own matrices."""
    p = np.c_[points, np.ones(len(points))]
    clip = p @ (camera.projection_matrix(width / height) @ camera.view_matrix()).T
    ndc = clip[:, :2] / clip[:, 3:4]
    return np.c_[(ndc[:, 0] + 1.0) * width / 2.0, (1.0 - ndc[:, 1]) * height / 2.0]


def _in_view(camera, points, width, height):
    p = np.c_[points, np.ones(len(points))]
    clip = p @ (camera.projection_matrix(width / height) @ camera.view_matrix()).T
    w = clip[:, 3]
    return (w > 0) & (np.abs(clip[:, 0]) <= w) & (np.abs(clip[:, 1]) <= w)


def _brute_force(camera, bounds, error, width, height, rng, n=4000):
    """Largest screen shift of a point of ``bounds`` in view moved by ``error``: random
    points, the box's corners, and directions random and pointing away from the axis."""
    b = np.asarray(bounds)
    corners = b[np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)]),
                np.arange(3)]
    nearest = np.clip(camera.position, b[0], b[1])
    points = np.concatenate([b[0] + rng.random((n, 3)) * (b[1] - b[0]), corners, [nearest]])
    points = points[_in_view(camera, points, width, height)]
    if not len(points):
        return 0.0
    out = 0.0
    ray = points - camera.position
    axis = camera.direction_of_projection
    radial = ray - np.outer(ray @ axis, axis)
    radial /= np.maximum(np.linalg.norm(radial, axis=1, keepdims=True), 1e-300)
    toward = -ray / np.linalg.norm(ray, axis=1, keepdims=True)
    rand = rng.normal(size=points.shape)
    rand /= np.linalg.norm(rand, axis=1, keepdims=True)
    for d in (rand, radial, toward, (radial + toward) / np.sqrt(2), radial * 0.8 + toward * 0.6):
        length = np.linalg.norm(d, axis=1, keepdims=True)
        d = np.where(length > 1e-12, d / np.maximum(length, 1e-300), rand)
        moved = points + error * d
        front = ((moved - camera.position) @ axis) > 0
        shift = np.linalg.norm(_pixels(camera, moved[front], width, height)
                               - _pixels(camera, points[front], width, height), axis=1)
        if len(shift):
            out = max(out, float(shift.max()))
    return out


def _camera(rng, center, radius, ortho=False):
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    cam = Camera(position=center - direction * radius * rng.uniform(1.5, 6.0), focal_point=center,
                 view_up=rng.normal(size=3), view_angle=float(rng.uniform(10, 80)),
                 orthographic=ortho)
    cam.parallel_scale = radius * rng.uniform(0.5, 2.0)
    return cam


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_projected_error_bounds_every_point_of_the_box(offset):
    rng = np.random.default_rng(1)
    for trial in range(40):
        center = np.full(3, offset) + rng.normal(size=3) * 10
        half = rng.uniform(0.5, 20.0, size=3)
        bounds = np.array([center - half, center + half])
        cam = _camera(rng, center, float(np.linalg.norm(half)), ortho=trial % 4 == 0)
        w, h = (512, 512) if trial % 2 else (640, 360)
        error = float(rng.uniform(1e-3, 0.2)) * float(np.linalg.norm(half))
        bound = projected_error(cam, bounds, error, w, h)
        seen = _brute_force(cam, bounds, error, w, h, rng)
        assert seen <= bound * (1 + 1e-9) + 1e-9, (trial, seen, bound)


def test_projected_error_is_reached_at_the_frustum_corner():
    # A small box on the corner ray: the bound is what a point there can really shift.
    cam = Camera(position=(0, 0, 0), focal_point=(0, 0, -1), view_up=(0, 1, 0), view_angle=30.0)
    w = h = 512
    t = math.tan(math.radians(15.0))
    corner = np.array([t, t, -1.0]) * 0.9999
    p = corner * 100.0
    bounds = np.array([p - 1e-3, p + 1e-3])
    bound = projected_error(cam, bounds, 0.05, w, h)
    seen = _brute_force(cam, bounds, 0.05, w, h, np.random.default_rng(0))
    assert 0.97 * bound <= seen <= bound * (1 + 1e-9)
    # For a small error: the inverse mapping at the point times sec(phi) (depth = r cos phi).
    wpp = cam.world_per_pixel(p, h)
    assert bound == pytest.approx(0.05 / wpp * math.sqrt(1 + 2 * t * t), rel=2e-3)


def test_orthographic_error_is_the_pixel_span():
    cam = Camera(position=(1e5, 0, 10), focal_point=(1e5, 0, 0), orthographic=True)
    cam.parallel_scale = 4.0
    bounds = np.array([[1e5 - 1, -1, -1], [1e5 + 1, 1, 1]])
    assert projected_error(cam, bounds, 0.01, 512, 512) == pytest.approx(0.01 * 512 / 8.0)
    shift = _brute_force(cam, bounds, 0.01, 512, 512, np.random.default_rng(2))
    assert shift == pytest.approx(0.01 * 512 / 8.0, rel=1e-6)


def test_eye_inside_or_near_the_bounds_draws_the_full_mesh():
    bounds = np.array([[-1.0, -1, -1], [1, 1, 1]])
    cam = Camera(position=(0.2, 0.1, 0.0), focal_point=(0, 0, -5))
    assert nearest_distance(cam.position, bounds) == 0.0
    assert projected_error(cam, bounds, 1e-9, 512, 512) == math.inf
    cam = Camera(position=(0, 0, 1.05), focal_point=(0, 0, 0))
    assert projected_error(cam, bounds, 0.1, 512, 512) == math.inf  # within the error
    assert math.isfinite(projected_error(cam, bounds, 0.01, 512, 512))
    assert coarsest_within([0.0, 0.01, 0.1], cam, bounds, 512, 512, 1e6) == 1
    assert coarsest_within([0.0, 0.01, 0.1], cam, bounds, 512, 512, 1e-3) == 0


def test_tiny_and_huge_epsilon():
    bounds = np.array([[-1.0, -1, -1], [1, 1, 1]])
    cam = Camera(position=(0, 0, 10), focal_point=(0, 0, 0))
    errors = [0.0, 1e-4, 1e-3, 1e-2, 1e-1]
    assert LevelChoice(errors, 1e-12).update(cam, bounds, 512, 512).index == 0
    pick = LevelChoice(errors, 1e12).update(cam, bounds, 512, 512)
    assert pick.index == 4
    assert pick.error_px == pytest.approx(projected_error(cam, bounds, 0.1, 512, 512))
    # Far away, everything projects to nothing: the coarsest level.
    cam.position = np.array([0.0, 0.0, 1e7])
    assert LevelChoice(errors, 0.5).update(cam, bounds, 512, 512).index == 4
    with pytest.raises(InputError, match="positive number of pixels"):
        LevelChoice(errors, 0.0)
    with pytest.raises(InputError, match="not decrease"):
        LevelChoice([0.0, 0.2, 0.1], 0.5)


def test_choice_never_exceeds_epsilon_and_does_not_flicker():
    bounds = np.array([[-1.0, -1, -1], [1, 1, 1]])
    errors = [0.0, 0.005, 0.01, 0.02, 0.04]
    epsilon = 0.5
    # The distance at which level 2 projects exactly epsilon.
    lo, hi = 1.5, 1e4
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        cam = Camera(position=(0, 0, mid), focal_point=(0, 0, 0))
        if projected_error(cam, bounds, errors[2], 512, 512) > epsilon:
            lo = mid
        else:
            hi = mid
    choice = LevelChoice(errors, epsilon)
    picks = []
    for k in range(200):  # the distance wobbles by 1 % about that threshold
        cam = Camera(position=(0, 0, hi * (1 + 0.01 * math.sin(k))), focal_point=(0, 0, 0))
        pick = choice.update(cam, bounds, 512, 512)
        assert pick.error_px <= epsilon
        picks.append(pick.index)
    switches = sum(a != b for a, b in zip(picks, picks[1:]))
    assert set(picks) <= {1, 2} and switches <= 1
    # Without hysteresis the same wobble switches on most threshold crossings.
    plain = LevelChoice(errors, epsilon, hysteresis=1.0)
    plain_picks = [plain.update(Camera(position=(0, 0, hi * (1 + 0.01 * math.sin(k))),
                                       focal_point=(0, 0, 0)), bounds, 512, 512).index
                   for k in range(200)]
    assert sum(a != b for a, b in zip(plain_picks, plain_picks[1:])) > 50


def test_choice_comes_back_coarser_once_clearly_below():
    bounds = np.array([[-1.0, -1, -1], [1, 1, 1]])
    choice = LevelChoice([0.0, 0.01, 0.02], 0.5)
    near = Camera(position=(0, 0, 3), focal_point=(0, 0, 0))
    far = Camera(position=(0, 0, 3000), focal_point=(0, 0, 0))
    assert choice.update(far, bounds, 512, 512).index == 2
    assert choice.update(near, bounds, 512, 512).index == 0
    assert choice.update(far, bounds, 512, 512).index == 2


# -- distances and levels (pymeshlab) ------------------------------------------------
pymeshlab = pytest.importorskip("pymeshlab")
from pystipple.geometry.mesh_distance import (FastReference, _triangle_grid,  # noqa: E402
                                              distance_target, fast_hausdorff, hausdorff_bound,
                                              sampled_hausdorff, surface_samples)
from pystipple.geometry.nearest_triangle import NearestTriangles, point_triangle  # noqa: E402
from pystipple.surfaces.levels import LevelCache, build_levels  # noqa: E402


def _bumpy_sphere(subdivisions=5, offset=(0.0, 0.0, 0.0)):
    import trimesh

    s = trimesh.creation.icosphere(subdivisions, radius=10.0)
    v = s.vertices * (1.0 + 0.08 * np.sin(3 * s.vertices[:, :1]) * np.cos(2 * s.vertices[:, 1:2]))
    return Mesh(v + np.asarray(offset), s.faces, name="bumpy")


def _segment_distance(p, a, b):
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.linalg.norm(p - a - t[:, None] * d, axis=1)


def _brute_distance(points, mesh):
    """Every triangle tried: Ericson's regions, and a zero-area triangle as its edges
    (Ericson's regions do not hold for one)."""
    v, f = mesh.vertices, mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    flat = np.linalg.norm(np.cross(b - a, c - a), axis=1) <= 1e-12 * np.maximum(
        np.einsum("ij,ij->i", b - a, b - a) + np.einsum("ij,ij->i", c - a, c - a), 1e-300)
    out = []
    for p in points:
        q = np.repeat(p[None], len(f), 0)
        d = point_triangle_distance(q, a, b, c)
        d[flat] = np.min([_segment_distance(q[flat], x[flat], y[flat])
                          for x, y in ((a, b), (b, c), (c, a))], axis=0)
        out.append(d.min())
    return np.array(out)


def _random_points(mesh, n, rng):
    fi = rng.integers(0, mesh.face_count, n)
    w = rng.dirichlet([1, 1, 1], n)
    return np.einsum("ij,ijk->ik", w, mesh.vertices[mesh.faces[fi]])


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_point_to_surface_distance_is_exact(offset):
    mesh = _bumpy_sphere(2, offset=(offset, -offset, 0.5 * offset))
    rng = np.random.default_rng(3)
    points = mesh.center + rng.normal(size=(300, 3)) * 8.0
    got = distance_target(mesh).distance(points)
    want = _brute_distance(points, mesh)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6)


def test_surface_samples_cover_each_triangle():
    mesh = Mesh(np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0]]), np.array([[0, 1, 2]]))
    samples = surface_samples(mesh, 1.0)
    grid = _random_points(mesh, 2000, np.random.default_rng(0))
    from scipy.spatial import cKDTree

    gap = cKDTree(samples).query(grid)[0].max()
    assert gap <= 1.0 * math.sqrt(2) / math.sqrt(3) + 1e-9  # a grid cell's covering radius
    assert len(samples) >= 66  # the 11 x 11 triangular grid


def test_levels_errors_are_measured_distances():
    full = _bumpy_sphere(5)
    chain = build_levels(full)
    counts = chain.face_counts
    assert counts[0] == full.face_count and len(chain) >= 3
    assert all(b < a for a, b in zip(counts, counts[1:]))
    assert chain.errors[0] == 0.0 and np.all(np.diff(chain.errors) >= 0) and chain.errors[1] > 0
    rng = np.random.default_rng(4)
    for level in chain.levels[1:]:
        # Random points of either surface lie no farther than the stored error (within 3 %:
        # it is a maximum over dense samples, not over every point).
        forward = _brute_distance(_random_points(level.mesh, 150, rng), full).max()
        backward = _brute_distance(_random_points(full, 150, rng), level.mesh).max()
        assert max(forward, backward) <= 1.03 * level.error
        # The source vertex is the nearest full-mesh vertex.
        d = np.linalg.norm(full.vertices[level.source_vertex] - level.mesh.vertices, axis=1)
        nearest = np.linalg.norm(full.vertices[:, None] - level.mesh.vertices[None, :50],
                                 axis=2).min(axis=0)
        np.testing.assert_allclose(d[:50], nearest, rtol=1e-12)
    # On the first level the branch-and-bound bound holds the stored error between the
    # largest distance it finds (a distance some point has) and its bound.
    first = chain.levels[1]
    exact = hausdorff_bound(first.mesh, full, tolerance=0.02 * first.error)
    assert exact.forward.converged and exact.backward.converged
    assert 0.97 * exact.seen <= first.error <= exact.bound * (1 + 1e-9)


def test_levels_far_from_the_origin_match_those_at_the_origin():
    near = build_levels(_bumpy_sphere(4))
    far = build_levels(_bumpy_sphere(4, offset=(1e5, 2e5, -1e5)))
    assert near.face_counts == far.face_counts
    np.testing.assert_allclose(far.errors, near.errors, rtol=0.05, atol=1e-6)


def test_vertices_no_face_uses_change_no_level():
    plain = _bumpy_sphere(5)
    rng = np.random.default_rng(2)
    loose = Mesh(np.concatenate([rng.normal(size=(40, 3)) * 50.0, plain.vertices]),
                 plain.faces + 40, name="loose")
    a, b = build_levels(plain), build_levels(loose)
    assert a.face_counts == b.face_counts
    # The loose points count not (the simplifier works in float32 about the box's centre).
    np.testing.assert_allclose(b.errors, a.errors, rtol=1e-4)
    for level in b.levels[1:]:
        assert level.mesh.faces.max() < len(level.mesh.vertices)
        assert level.source_vertex.min() >= 40  # the nearest full vertex on the surface


def test_small_meshes_get_no_levels_and_bad_settings_are_refused():
    small = _bumpy_sphere(2)
    assert len(build_levels(small)) == 1
    with pytest.raises(InputError, match="lod.ratio"):
        build_levels(_bumpy_sphere(5), ratio=1.5)
    with pytest.raises(InputError, match="lod.min_faces"):
        build_levels(_bumpy_sphere(5), min_faces=True)


def _thin_fold(offset=(0.0, 0.0, 0.0)):
    """A slab 0.3 thick, bent into a wave: two sheets a collapse can fold together."""
    import trimesh

    slab = trimesh.creation.box(extents=(20.0, 12.0, 0.3))
    v, f = trimesh.remesh.subdivide_to_size(slab.vertices, slab.faces, max_edge=0.45)
    v = np.array(v)
    v[:, 2] += 2.0 * np.sin(v[:, 0] / 2.0)
    return Mesh(v + np.asarray(offset), f, name="fold")


def _degenerate(mesh):
    """``mesh`` plus zero-area faces (a repeated corner, three corners on a line) and tiny
    triangles (1e-6 across) on its surface."""
    v, f = mesh.vertices, mesh.faces
    n = len(v)
    a, b = v[f[:8, 0]], v[f[:8, 1]]
    middle = 0.5 * (a + b)
    tiny = v[f[8:16, 0]][:, None] + 1e-6 * np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]])[None]
    extra = np.concatenate([middle, tiny.reshape(-1, 3)])
    faces = [f, np.c_[f[:8, 0], f[:8, 0], f[:8, 1]],  # a repeated corner
             np.c_[f[:8, 0], n + np.arange(8), f[:8, 1]],  # on a line
             n + 8 + np.arange(24).reshape(8, 3)]  # tiny
    return Mesh(np.concatenate([v, extra]), np.concatenate(faces), name="degenerate")


def _simplified(mesh, share):
    import fast_simplification

    c = mesh.center
    v, f = fast_simplification.simplify(mesh.vertices - c, mesh.faces.astype(np.int32),
                                        target_reduction=1.0 - share)
    return Mesh(np.asarray(v, float) + c, f, name=mesh.name)


def test_point_triangle_matches_ericson_also_degenerate_tiny_and_far():
    rng = np.random.default_rng(7)
    n = 4000
    p, a, b, c = rng.normal(size=(4, n, 3))
    c[:500] = a[:500] + 0.3 * (b[:500] - a[:500])  # a segment
    b[500:1000] = c[500:1000] = a[500:1000]  # a point
    small = slice(1000, 1500)  # tiny triangles with points near them
    b[small] = a[small] + 1e-7 * rng.normal(size=(500, 3))
    c[small] = a[small] + 1e-7 * rng.normal(size=(500, 3))
    p[small] = a[small] + 1e-7 * rng.normal(size=(500, 3))
    far = slice(1500, 2000)
    for x in (p, a, b, c):
        x[far] += 1e5
    got, want = point_triangle(p, a, b, c), point_triangle_distance(p, a, b, c)
    # Zero-area triangles: the nearest of their edges (Ericson's regions do not hold).
    flat = slice(0, 1000)
    want[flat] = np.min([_segment_distance(p[flat], x[flat], y[flat])
                         for x, y in ((a, b), (b, c), (c, a))], axis=0)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 1e5])
def test_nearest_triangles_exact_is_brute_force(offset):
    mesh = _degenerate(_bumpy_sphere(2, offset=(offset, 0.5 * offset, -offset)))
    rng = np.random.default_rng(5)
    points = np.concatenate([mesh.center + rng.normal(size=(200, 3)) * 8.0,
                             _random_points(mesh, 100, rng) + 0.01 * rng.normal(size=(100, 3)),
                             mesh.vertices[-24:] + 1e-7])
    near = NearestTriangles(mesh)
    upper, tri = near.upper(points)
    want = _brute_distance(points, mesh)
    assert np.all(upper >= want * (1 - 1e-9) - 1e-9)  # an upper bound everywhere
    np.testing.assert_allclose(near.exact(points, upper), want, rtol=1e-6, atol=1e-9)


def test_the_grid_is_surface_samples_without_the_duplicates():
    mesh = _bumpy_sphere(2)
    for spacing in (0.3, 1.0, 3.0):
        grid = np.concatenate([mesh.vertices, _triangle_grid(mesh, spacing)[0]])
        samples = surface_samples(mesh, spacing)
        from scipy.spatial import cKDTree

        assert cKDTree(grid).query(samples)[0].max() <= 1e-9
        assert cKDTree(samples).query(grid)[0].max() <= 1e-9
        assert len(grid) < len(samples)


@pytest.mark.parametrize("case", ["bumpy", "fold", "far", "degenerate"])
def test_fast_hausdorff_is_never_below_sampled_hausdorff(case):
    full = {"bumpy": lambda: _bumpy_sphere(4), "fold": _thin_fold,
            "far": lambda: _thin_fold(offset=(1e5, -1e5, 2e5)),
            "degenerate": lambda: _degenerate(_bumpy_sphere(4))}[case]()
    for share in (0.5, 0.12):
        level = _simplified(full, share)
        for a, b in ((level, full), (full, level)):
            fast = fast_hausdorff(a, b)
            sampled = sampled_hausdorff(a, b)
            # The same samples and more (finer ones around the maximum), the maximum exact.
            assert fast.forward >= sampled.forward * (1 - 1e-6) - 1e-9
            assert fast.backward >= sampled.backward * (1 - 1e-6) - 1e-9
            if case == "bumpy" and share == 0.5:
                # Never above the truth: a distance some point has (branch and bound).
                bound = hausdorff_bound(a, b, tolerance=0.02 * fast.distance)
                assert fast.distance <= bound.bound * (1 + 1e-9)
                assert fast.distance >= 0.97 * bound.seen


def test_fast_reference_serves_many_meshes_and_hints_change_nothing():
    full = _bumpy_sphere(4)
    reference = FastReference(full)
    level = _simplified(full, 0.25)
    plain = fast_hausdorff(level, reference)
    assert plain == fast_hausdorff(level, full)
    from scipy.spatial import cKDTree

    to_full = cKDTree(full.vertices).query(level.vertices)[1]
    to_level = cKDTree(level.vertices).query(full.vertices)[1]
    hinted = fast_hausdorff(level, reference, hints=(to_full, to_level))
    assert hinted.forward == pytest.approx(plain.forward, rel=1e-9)
    assert hinted.backward == pytest.approx(plain.backward, rel=1e-9)


def test_back_to_back_faces_go_where_that_closes_the_mesh():
    from pystipple.surfaces.levels import _without_fins

    # A double pyramid over the triangle a b c (0 1 2), apex p (3) above, q (4) below,
    # plus two coinciding faces a b c back to back: four faces share each equator edge.
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0.3, 1], [0.3, 0.3, -1]])
    pyramid = np.array([[0, 1, 3], [1, 2, 3], [2, 0, 3], [1, 0, 4], [2, 1, 4], [0, 2, 4]])
    fin = np.array([[0, 1, 2], [0, 2, 1]])
    finned = np.concatenate([pyramid, fin])
    assert not Mesh(v, finned).is_closed()
    kept = _without_fins(finned, len(v))
    assert np.array_equal(kept, pyramid) and Mesh(v, kept).is_closed()
    # Where taking them out does not close the mesh, they stay (a part folded flat).
    open_ = np.concatenate([pyramid[1:], fin])
    assert np.array_equal(_without_fins(open_, len(v)), open_)
    assert np.array_equal(_without_fins(pyramid, len(v)), pyramid)


def test_level_cache_hits_and_rebuilds_a_damaged_entry(tmp_path):
    full = _bumpy_sphere(5)
    cache = LevelCache(tmp_path / "levels")
    chain, hit = cache.get_or_build(full)
    assert not hit
    again, hit = cache.get_or_build(full)
    assert hit and again.full is full
    np.testing.assert_array_equal(again.errors, chain.errors)
    for a, b in zip(chain.levels, again.levels):
        np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)
        np.testing.assert_array_equal(a.source_vertex, b.source_vertex)
    entry = cache.arrays.path(cache.key(full, 0.5, 2000))
    entry.write_bytes(b"not an arrays file")
    rebuilt, hit = cache.get_or_build(full)
    assert not hit and rebuilt.face_counts == chain.face_counts


def test_a_level_keeps_the_full_meshs_anchor_and_cube_grid():
    from pystipple.render.mapper import StippleMapper

    full = _bumpy_sphere(5, offset=(1e5, 0.0, 0.0))
    level = build_levels(full).levels[2].mesh
    assert not np.allclose(level.center, full.center, atol=1e-9)  # its own box differs
    own = StippleMapper(full)
    same = StippleMapper(full, anchor=full.center)
    np.testing.assert_array_equal(own.vertex_data, same.vertex_data)
    drawn = StippleMapper(level, anchor=own.anchor)
    np.testing.assert_array_equal(drawn.anchor, own.anchor)
    # Positions relative to the shared anchor are the level's vertices, to float32.
    back = drawn.vertex_data[:, :3].astype(np.float64) + drawn.anchor
    np.testing.assert_allclose(np.sort(back, axis=0), np.sort(level.vertices, axis=0),
                               atol=1e-5 * 10)
    with pytest.raises(InputError, match="anchor"):
        StippleMapper(level, anchor=(np.nan, 0, 0))


def test_a_vertex_placed_far_off_its_merged_vertices_is_brought_back():
    from pystipple.surfaces.levels import _placed_near_merged

    points = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [10, 0, 0]])
    mapping = np.array([0, 0, 1, 1, 2])  # vertices 0 and 1 merged; 2 and 3; 4 alone
    sound = np.array([[0.6, 0.1, 0], [2.5, 0, 0], [10, 0, 0]])
    assert _placed_near_merged(sound, points, mapping) is sound
    wrong = sound.copy()
    wrong[1] = [2.5, 0, -4.4e4]
    fixed = _placed_near_merged(wrong, points, mapping)
    # the merged vertex nearest the centroid (a tie: the lower index), the rest unchanged
    assert np.array_equal(fixed, [[0.6, 0.1, 0], [2, 0, 0], [10, 0, 0]])


def test_levels_of_the_table1_vessel_stay_on_it():
    """fast-simplification 0.2.0's collapses for float64 points replay to vertices
    hundreds of thousands of units off on this mesh (then the error's samples ran the
    machine out of memory); the levels must lie on the vessels."""
    from bench.meshes import TABLE1, SceneMeshes
    from pystipple.geometry.mesh_distance import _median_edge

    row = next(r for r in TABLE1 if r.model == "Vessel")
    mesh, _ = SceneMeshes().row_mesh(row)
    chain = build_levels(mesh, min_faces=40_000)
    assert [lv.mesh.face_count for lv in chain.levels][1:] == [83616, 41808]
    low, high = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    margin = 0.01 * float((high - low).max())
    for level in chain.levels[1:]:
        assert np.all(level.mesh.vertices >= low - margin)
        assert np.all(level.mesh.vertices <= high + margin)
    # half the faces of a smooth tube surface: far under an edge (1.16 edges when wrong)
    assert chain.levels[1].error < 0.05 * _median_edge(mesh)
