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
from pystipple.geometry.mesh_distance import (distance_target, hausdorff_bound,  # noqa: E402
                                              sampled_hausdorff, surface_samples)
from pystipple.surfaces.levels import LevelCache, build_levels  # noqa: E402


def _bumpy_sphere(subdivisions=5, offset=(0.0, 0.0, 0.0)):
    import trimesh

    s = trimesh.creation.icosphere(subdivisions, radius=10.0)
    v = s.vertices * (1.0 + 0.08 * np.sin(3 * s.vertices[:, :1]) * np.cos(2 * s.vertices[:, 1:2]))
    return Mesh(v + np.asarray(offset), s.faces, name="bumpy")


def _brute_distance(points, mesh):
    v, f = mesh.vertices, mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.array([point_triangle_distance(np.repeat(p[None], len(f), 0), a, b, c).min()
                     for p in points])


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
        # Random points of either surface lie no farther than the stored error (within 5 %:
        # it is a maximum over dense samples, not over every point).
        forward = _brute_distance(_random_points(level.mesh, 150, rng), full).max()
        backward = _brute_distance(_random_points(full, 150, rng), level.mesh).max()
        assert max(forward, backward) <= 1.05 * level.error
        # The source vertex is the nearest full-mesh vertex.
        d = np.linalg.norm(full.vertices[level.source_vertex] - level.mesh.vertices, axis=1)
        assert d.max() <= 1.5 * level.error + np.sqrt(full.area() / full.face_count)
    # On the first level the branch-and-bound bound confirms the sampled maximum.
    first = chain.levels[1]
    exact = hausdorff_bound(first.mesh, full, tolerance=0.1 * first.error)
    sampled = sampled_hausdorff(first.mesh, full)
    assert exact.forward.converged and exact.backward.converged
    assert sampled.distance <= exact.bound * (1 + 1e-9) <= 1.25 * sampled.distance


def test_levels_far_from_the_origin_match_those_at_the_origin():
    near = build_levels(_bumpy_sphere(4))
    far = build_levels(_bumpy_sphere(4, offset=(1e5, 2e5, -1e5)))
    assert near.face_counts == far.face_counts
    np.testing.assert_allclose(far.errors, near.errors, rtol=0.05, atol=1e-6)


def test_small_meshes_get_no_levels_and_bad_settings_are_refused():
    small = _bumpy_sphere(2)
    assert len(build_levels(small)) == 1
    with pytest.raises(InputError, match="lod.ratio"):
        build_levels(_bumpy_sphere(5), ratio=1.5)
    with pytest.raises(InputError, match="lod.min_faces"):
        build_levels(_bumpy_sphere(5), min_faces=True)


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
