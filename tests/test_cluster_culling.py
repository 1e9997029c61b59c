"""Skipping back-facing clusters must never change the picture."""

import numpy as np
import pytest
import trimesh

from pystipple.geometry.cluster_culling import Clusters
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.render.renderer import Renderer
from pystipple.geometry.vertex_order import locality_order


def noisy_blob(seed=0):
    tm = trimesh.creation.icosphere(5)
    rng = np.random.default_rng(seed)
    tm.vertices *= (1.0 + 0.15 * rng.standard_normal((len(tm.vertices), 1)))
    return from_trimesh(tm)


def front_facing(v, f, eye=None, direction=None):
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    if direction is not None:
        return n @ np.asarray(direction) < 0
    return np.einsum("ij,ij->i", v[f[:, 0]] - eye, n) < 0


@pytest.mark.parametrize("make", ["sphere", "torus", "blob"])
def test_no_culled_cluster_holds_a_front_face(request, make):
    mesh = noisy_blob() if make == "blob" else request.getfixturevalue(make)
    order, faces = locality_order(mesh.vertices, mesh.faces)
    v = mesh.vertices[order]
    clusters = Clusters.of(v, faces, size=64)
    rng = np.random.default_rng(1)
    culled_any = 0
    for _ in range(40):
        eye = rng.normal(size=3) * rng.choice([0.3, 2.0, 10.0])  # inside, near and far
        culled = np.repeat(clusters.back_facing(eye=eye), 64)[:len(faces)]
        assert not np.any(culled & front_facing(v, faces, eye=eye))
        culled_any += culled.sum()
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        culled = np.repeat(clusters.back_facing(direction=d), 64)[:len(faces)]
        assert not np.any(culled & front_facing(v, faces, direction=d))
    if make == "sphere":  # smooth enough for flat clusters: a good share is skipped
        assert culled_any > 0.2 * 40 * len(faces)


def test_visible_ranges_cover_exactly_the_kept_clusters():
    v = np.random.default_rng(0).normal(size=(30, 3))
    f = np.random.default_rng(1).integers(0, 30, (1000, 3))
    c = Clusters.of(v, f, size=100)
    culled = np.array([1, 1, 0, 0, 1, 0, 1, 1, 1, 0], bool)
    first, count = c.visible_ranges(culled)
    assert first.tolist() == [200, 500, 900] and count.tolist() == [200, 100, 100]


@pytest.mark.parametrize("ortho", [False, True])
def test_images_are_identical_with_and_without_cluster_culling(window, torus, ortho):
    r = Renderer()
    a = r.add_actor(torus, style="stipple")
    r.camera.orthographic = ortho
    r.reset_camera()
    poses = [(0, 0, 1.0), (40, 25, 1.5), (120, -60, 3.0), (10, 80, 0.9)]
    for azimuth, elevation, dolly in poses:
        r.camera.azimuth(azimuth).elevation(elevation).dolly(dolly)
        images = []
        for on in (True, False):
            r.cluster_culling = on
            images.append(window.render(r))
        assert np.array_equal(images[0], images[1])
    r.cluster_culling = True
    window.render(r)
    assert r.last_frame[0]["drawn_faces"] < 0.9 * torus.face_count
