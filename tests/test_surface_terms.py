"""The lines' and tone's terms made with the surface (on the build's workers) and kept in the
surface cache: the same arrays, and the same pictures, as the mapper makes itself."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.draw_preparation import prepare_for_drawing
from pystipple.geometry.mesh import Mesh
from pystipple.geometry.surface_terms import (SurfaceTerms, WantedTerms, code_stamp,
                                              make_terms)
from pystipple.render.mapper import StippleMapper
from pystipple.render.tone import Tone

ALL = WantedTerms(lines=True, tensors=True, occlusion=True, curvature=True)


def feature_arrays(features):
    e = features.edges
    out = [features.vertices, features.faces, e.vertices, e.of_face, e.faces, e.face_count,
           features.normals, features.tensors]
    out += [getattr(features.culling, k) for k in ("order", "starts", "cone", "axis",
                                                    "center", "radius")]
    return out


def same(xs, ys):
    return all(x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()
               for x, y in zip(xs, ys, strict=True))


def stl_like(mesh):
    """Every corner its own vertex, as STL stores them: welding has something to merge."""
    corners = mesh.faces.reshape(-1)
    return Mesh(mesh.vertices[corners], np.arange(len(corners)).reshape(-1, 3),
                mesh.normals[corners])


@pytest.mark.parametrize("case", ["torus", "far", "stl", "open"])
def test_kept_terms_are_the_mappers_own_byte_for_byte(case, torus, sphere):
    mesh = {"torus": torus, "far": Mesh(torus.vertices + 1e5, torus.faces, torus.normals),
            "stl": stl_like(sphere),
            "open": Mesh(sphere.vertices, sphere.faces[sphere.vertices[sphere.faces]
                                                       .mean(axis=1)[:, 2] > 0.2])}[case]
    prepared = prepare_for_drawing(mesh)
    terms = make_terms(mesh, prepared, ALL)
    assert ("welded_vertices" in terms.lines) == (case == "stl")
    # through the cache's arrays and back, as a warm run reads them
    terms = SurfaceTerms.from_arrays(terms.arrays())
    fresh = StippleMapper(mesh, cache_features=False, prepared=prepared)
    kept = StippleMapper(mesh, cache_features=False, prepared=prepared, terms=terms)
    assert kept.features() is not fresh.features()
    assert same(feature_arrays(kept.features()), feature_arrays(fresh.features()))
    assert kept.features().scale == fresh.features().scale
    tone = Tone(ao=0.5, curvature=0.4)
    assert kept.tone_shape(tone).tobytes() == fresh.tone_shape(tone).tobytes()
    assert kept.shape_terms().computed == [] and fresh.shape_terms().computed == [
        "occlusion", "curvature"]
    eye = np.array([0.3, -40.0, 25.0]) + (1e5 if case == "far" else 0.0)
    eye = eye - kept.anchor
    a, b = kept.features().contours(eye=eye), fresh.features().contours(eye=eye)
    assert len(a) > 10 and same([a.points, a.segments], [b.points, b.segments])
    a, b = kept.features().suggestive(eye=eye), fresh.features().suggestive(eye=eye)
    assert same([a.points, a.segments], [b.points, b.segments])


def test_kept_geometry_does_not_weld_or_hash_the_mesh_again(torus, monkeypatch, tmp_path):
    from pystipple.geometry import feature_cache, feature_lines

    prepared = prepare_for_drawing(torus)
    terms = make_terms(torus, prepared, WantedTerms(lines=True))
    calls = []
    monkeypatch.setattr(feature_lines, "welded", lambda m: calls.append("weld") or m)
    monkeypatch.setattr(feature_cache, "mesh_fingerprint",
                        lambda m: calls.append("hash") or "x")
    monkeypatch.setenv("PYSTIPPLE_CACHE", str(tmp_path))
    mapper = StippleMapper(torus, prepared=prepared, terms=terms)
    mapper.features().contours(eye=np.array([0.0, -3.0, 4.0]))
    assert calls == []
    mapper.features().tensors  # noqa: B018  (not kept: made now, and cached under a key)
    assert calls == ["hash"]


def test_wanted_terms_say_what_is_missing():
    lines = WantedTerms(lines=True)
    assert not WantedTerms() and lines and WantedTerms(occlusion=True)
    assert ALL.missing_from(None) == ALL
    have = SurfaceTerms(lines={"of_face": np.zeros((2, 3))}, occlusion=np.zeros(4))
    assert ALL.missing_from(have) == WantedTerms(lines=True, tensors=True, curvature=True)
    assert lines.missing_from(have) == WantedTerms()
    with pytest.raises(InputError, match="tensors"):
        WantedTerms(tensors=True)
    with pytest.raises(InputError, match="lines"):
        WantedTerms(lines=1)
    with pytest.raises(InputError, match="occlusion"):
        SurfaceTerms(occlusion=np.zeros(3, dtype=np.float32))


def test_terms_of_other_code_or_another_mesh_are_not_used(torus, sphere):
    prepared = prepare_for_drawing(torus)
    terms = make_terms(torus, prepared, WantedTerms(lines=True, occlusion=True))
    stored = terms.arrays()
    assert SurfaceTerms.from_arrays(stored) is not None
    assert SurfaceTerms.from_arrays({**stored, "code": np.array("0" * 16)}) is None
    assert SurfaceTerms.from_arrays({**stored, "format": np.array([99])}) is None
    assert SurfaceTerms.from_arrays({"format": np.array([1])}) is None
    assert terms.fits(torus) and not terms.fits(sphere)
    mapper = StippleMapper(sphere, cache_features=False, terms=terms)  # another mesh's
    assert mapper.features().edges.of_face.shape == (sphere.face_count, 3)
    # made about another anchor (a level of detail's): not used either
    moved = StippleMapper(torus, cache_features=False, anchor=(1.0, 2.0, 3.0), terms=terms)
    assert moved.shape_terms().occlusion is not terms.occlusion


def test_make_terms_adds_only_what_is_missing(torus):
    prepared = prepare_for_drawing(torus)
    first = make_terms(torus, prepared, WantedTerms(occlusion=True))
    assert first.lines is None and first.curvature is None
    both = make_terms(torus, prepared, WantedTerms(lines=True, occlusion=True), have=first)
    assert both.occlusion is first.occlusion and both.lines is not None
    assert make_terms(torus, prepared, WantedTerms(lines=True), have=both) is both
    assert make_terms(torus, prepared, WantedTerms()) is None
    tensors = make_terms(torus, prepared, WantedTerms(lines=True, tensors=True), have=both)
    assert "tensors" in tensors.lines and tensors.occlusion is first.occlusion


def test_a_degenerate_sliver_among_faces_keeps_its_terms_finite(sphere):
    # a zero-area face (a repeated corner) and a tiny one beside a normal sphere
    v = np.vstack([sphere.vertices, [[2.0, 0.0, 0.0], [2.0 + 1e-12, 0.0, 0.0]]])
    n = len(sphere.vertices)
    f = np.vstack([sphere.faces, [[n, n, n + 1], [n, n + 1, 0]]])
    mesh = Mesh(v, f)
    terms = make_terms(mesh, prepare_for_drawing(mesh), ALL)
    assert all(np.all(np.isfinite(a)) for a in terms.lines.values()
               if np.issubdtype(a.dtype, np.floating))
    assert np.all(np.isfinite(terms.occlusion)) and np.all(np.isfinite(terms.curvature))
