import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from pystipple.surfaces.decimation import decimate
from pystipple.errors import InputError
from pystipple.geometry.components import largest_component
from pystipple.surfaces.smoothing import MAX_VOLUME_CHANGE, check_smoothing, smooth
from pystipple.files.cache import cache_key
from pystipple.surfaces.cache import SurfaceCache
from pystipple.geometry.surface_error import distance_to_mesh, distance_to_sdf, summary
from pystipple.surfaces.extraction import extract_surface
from pystipple.volumes.volume import Volume

from conftest import ball

R = 10.0  # voxels


@pytest.fixture(scope="module")
def sphere_mesh():
    return extract_surface(Volume(ball((28, 28, 28), (13.5, 13.5, 13.5), R)), labels=1)


def test_sphere_area_and_volume(sphere_mesh):
    assert sphere_mesh.is_closed()
    assert sphere_mesh.volume() == pytest.approx(4 / 3 * math.pi * R ** 3, rel=0.03)
    # Stairs overestimate the area; smoothing brings it back towards 4 pi r^2.
    raw = sphere_mesh.area() / (4 * math.pi * R ** 2)
    smoothed = smooth(sphere_mesh, "taubin", 30).area() / (4 * math.pi * R ** 2)
    assert 1.0 < raw < 1.12
    assert abs(smoothed - 1.0) < abs(raw - 1.0) and abs(smoothed - 1.0) < 0.04


def test_box_label_volume_and_area():
    data = np.zeros((12, 12, 12), np.int16)
    data[2:10, 3:9, 4:8] = 3  # 8 x 6 x 4 voxels at spacing 0.5 x 1 x 2 mm
    m = extract_surface(Volume(data, spacing=(0.5, 1.0, 2.0)), labels=3)
    # The iso-surface at 0.5 is the voxel box with its 12 edges chamfered.
    a, b, c = 8 * 0.5, 6 * 1.0, 4 * 2.0
    box = a * b * c
    assert m.is_closed() and box * 0.8 < m.volume() < box
    bounds = m.bounds
    assert np.allclose(bounds[1] - bounds[0], (a, b, c))


def test_label_touching_border_is_closed():
    data = np.ones((5, 6, 7), np.int16)
    m = extract_surface(Volume(data), labels=1)
    assert m.is_closed() and m.volume() > 0
    assert np.allclose(m.bounds, [[-0.5, -0.5, -0.5], [4.5, 5.5, 6.5]])


def test_one_voxel_structure():
    data = np.zeros((3, 3, 3), np.int16)
    data[1, 1, 1] = 1
    m = extract_surface(Volume(data, spacing=(2, 3, 4)), labels=1)
    assert m.is_closed() and m.face_count == 8
    assert m.volume() == pytest.approx(24 / 6)  # the octahedron through the face centres


@pytest.mark.parametrize("spacing,direction", [
    ((1.0, 1.0, 1.0), None),
    ((0.7, 0.7, 3.0), None),                                 # anisotropic
    ((-1.0, 1.0, 1.0), None),                                # negative spacing
    ((1.0, 2.0, 1.0), [[0, 1, 0], [1, 0, 0], [0, 0, 1]]),    # flipped (swapped) axes
    ((1.0, 1.0, -1.5), [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]),  # two flips
])
def test_orientation_keeps_normals_outward(spacing, direction):
    vol = Volume(ball((16, 16, 16), (7.5, 7.5, 7.5), 5.0), spacing=spacing, direction=direction,
                 origin=(5.0, -3.0, 2.0))
    m = extract_surface(vol, labels=1)
    assert m.volume() > 0
    centre = vol.index_to_world() @ [7.5, 7.5, 7.5, 1.0]
    outward = np.einsum("ij,ij->i", m.normals, m.vertices - centre[:3])
    assert np.mean(outward > 0) > 0.99
    assert np.allclose(m.center, centre[:3], atol=0.2)


def test_threshold_surface_and_errors():
    g = np.mgrid[:20, :20, :20] - 9.5
    field = 100.0 - np.sqrt((g ** 2).sum(0)) * 10  # 0 at radius 10
    vol = Volume(field.astype(np.float32), name="ramp")
    m = extract_surface(vol, threshold=30.0)  # radius 7
    assert m.is_closed()
    assert summary(distance_to_sdf(m, lambda p: np.linalg.norm(p - 9.5, axis=1) - 7.0))["p95_mm"] < 0.05
    with pytest.raises(InputError, match="ramp: threshold: no voxel lies above 500"):
        extract_surface(vol, threshold=500.0)


def test_empty_and_missing_labels_are_clear_errors():
    data = np.zeros((4, 4, 4), np.int16)
    data[1, 1, 1] = 2
    vol = Volume(data, source="seg.nii")
    with pytest.raises(InputError, match=r"seg.nii: label: label 7 does not occur .*present: 2"):
        extract_surface(vol, labels=7)
    with pytest.raises(InputError, match="seg.nii: label: label 1 does not occur"):
        extract_surface(Volume(np.zeros((3, 3, 3), np.int16), source="seg.nii"), labels=1)
    with pytest.raises(InputError, match="fractional"):
        extract_surface(Volume(data * 0.3), labels=1)


@pytest.mark.parametrize("method,iterations,lam,mu,message", [
    ("taubin", 10, 1.2, -0.53, r"taubin_lambda: must lie in \(0, 1\)"),
    ("taubin", 10, 0.5, -0.3, r"taubin_mu: must lie in \[-1, -0.5\)"),
    ("taubin", 10, 0.9, -0.95, r"taubin_mu: must lie in empty"),
    ("taubin", 500, 0.5, -0.53, r"smooth_iterations: must be an integer in \[1, 200\]"),
    ("taubin", 200, 0.5, -0.6, r"smooth_iterations: .*amplify"),
    ("hc", 20, 0, 0, r"smooth_iterations: must be an integer in \[1, 5\]"),
    ("laplacian", 5, 0, 0, "unknown smoothing"),
])
def test_unstable_smoothing_is_rejected_with_the_range(method, iterations, lam, mu, message):
    with pytest.raises(InputError, match=message):
        check_smoothing(method, iterations, lam, mu, where="liver")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(lam=st.floats(0.1, 0.9), gap=st.floats(0.001, 0.2), iterations=st.integers(1, 100))
def test_stable_smoothing_bounds_volume_change(sphere_mesh, lam, gap, iterations):
    mu = -lam - gap
    try:
        check_smoothing("taubin", iterations, lam, mu)
    except InputError:
        return  # outside the stable range: rejected above
    out = smooth(sphere_mesh, "taubin", iterations, lam, mu)
    assert abs(out.volume() / sphere_mesh.volume() - 1.0) < 0.05
    assert out.is_closed()


def test_hc_smoothing_bounded(sphere_mesh):
    for iterations in (1, 5):
        out = smooth(sphere_mesh, "hc", iterations)
        assert abs(out.volume() / sphere_mesh.volume() - 1.0) < MAX_VOLUME_CHANGE


def test_decimation_hits_target_and_keeps_shape(sphere_mesh):
    out = decimate(sphere_mesh, 1000)
    assert 900 <= out.face_count <= 1000 and out.is_closed()
    assert out.volume() == pytest.approx(sphere_mesh.volume(), rel=0.02)
    assert summary(distance_to_mesh(out, sphere_mesh, 5000))["p95_mm"] < 0.3
    assert decimate(sphere_mesh, 10 ** 7) is sphere_mesh
    with pytest.raises(InputError, match="decimate: must be an integer >= 8"):
        decimate(sphere_mesh, 3)


def test_largest_component_drops_specks():
    data = ball((30, 30, 30), (12, 12, 12), 8)
    data[26, 26, 26] = 1
    m = extract_surface(Volume(data), labels=1)
    kept = largest_component(m)
    assert kept.face_count == m.face_count - 8 and kept.is_closed()


def test_distance_to_mesh_is_zero_on_itself(sphere_mesh):
    assert distance_to_mesh(sphere_mesh, sphere_mesh, 2000).max() < 1e-9


def test_cache_hit_and_corrupt_entry(tmp_path, sphere_mesh):
    cache = SurfaceCache(tmp_path / "c")
    key = cache_key({"label": 1, "filters": {"smooth": "none"}})
    assert cache.load(key) is None and cache.misses == 1
    cache.store(key, sphere_mesh)
    again = cache.load(key)
    assert cache.hits == 1 and np.array_equal(again.faces, sphere_mesh.faces)
    assert key != cache_key({"label": 1, "filters": {"smooth": "taubin"}})
    cache.path(key).write_bytes(b"garbage")
    assert cache.load(key) is None  # rebuilt, not a crash
    assert not list((tmp_path / "c").glob("*.part"))


def _meshlab_taubin(mesh, lam, mu, iterations):
    import pymeshlab  # the reference filter (volumes extra)
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces.astype(np.int32)))
    ms.apply_coord_taubin_smoothing(lambda_=lam, mu=mu, stepsmoothnum=iterations)
    return np.asarray(ms.current_mesh().vertex_matrix(), dtype=np.float64)


@pytest.mark.parametrize("shape", ["closed far away", "open", "fin"])
def test_sparse_taubin_matches_meshlab(sphere_mesh, shape):
    # The sparse filter must move vertices as MeshLab's did: closed, with a border
    # (border vertices follow the border only), and with a 3-face edge.
    from pystipple.geometry.mesh import Mesh
    v, f = sphere_mesh.vertices, sphere_mesh.faces
    if shape == "closed far away":
        v = v + 5000.0
    elif shape == "open":
        f = f[v[f].mean(axis=1)[:, 2] > 13.5]
    else:
        v = np.vstack([v, v[f[0, 0]] + 3.0])
        f = np.vstack([f, [[f[0, 0], f[0, 1], len(v) - 1]]])
    mesh = Mesh(v, f, name="s")
    ours = smooth(mesh, "taubin", 12, 0.5, -0.53).vertices
    theirs = _meshlab_taubin(mesh, 0.5, -0.53, 12)
    assert np.abs(ours - v).max() > 0.05  # it did move
    assert np.abs(ours - theirs).max() < 1e-5
