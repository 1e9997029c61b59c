import json
import subprocess
import sys
import textwrap
import types

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.scene import build_scene, load_scene
from pystipple.surfaces.cache import SurfaceCache

from conftest import REPO, SCENES, needs_cranium, needs_liver

NECK = """
[volumes.neck]
source = "phantom:neck"
"""


def scene_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def error_of(path):
    with pytest.raises(InputError) as err:
        load_scene(path)
    text = str(err.value)
    assert "\n" not in text
    return text


STRUCT = '[[structure]]\nname = "tumour"\nvolume = "neck"\nlabel = "tumour"\n'


@pytest.mark.parametrize("extra,field,message", [
    ('colour = [1, 0, 0]', "colour", "unknown key"),
    ('color = "red"', "color", "expected three numbers"),
    ('color = [1.2, 0, 0]', "color", r"must lie in \[0, 1\]"),
    ('opacity = 1.5', "opacity", r"must lie in \[0.0, 1.0\]"),
    ('opacity = "half"', "opacity", "expected a finite number"),
    ('style = "dots"', "style", "expected one of shade, stipple, color-stipple"),
    ('role = "main"', "role", "expected one of focus, context"),
    ('visible = 1', "visible", "expected true or false"),
    ('filters = { smoth = "taubin" }', "filters.smoth", "unknown key"),
    ('filters = { step = 0 }', "filters.step", r"must lie in \[1, 16\]"),
    ('filters = { smooth = "taubin", taubin_lambda = 1.5 }', "filters.taubin_lambda",
     r"must lie in \(0, 1\)"),
    ('filters = { smooth = "taubin", taubin_mu = -0.2 }', "filters.taubin_mu",
     r"must lie in \[-1, -0.5\)"),
    ('filters = { decimate = 4 }', "filters.decimate", "at least 8"),
])
def test_structure_field_errors_name_file_structure_field(tmp_path, extra, field, message):
    path = scene_file(tmp_path, NECK + STRUCT + extra + "\n")
    text = error_of(path)
    assert text.startswith(f"{path}: structure 'tumour': {field}: "), text
    assert __import__("re").search(message, text), text


@pytest.mark.parametrize("body,expect", [
    ('[[structure]]\nvolume = "neck"\nlabel = 1\n', "structure #1: name: required field is missing"),
    ('[[structure]]\nname = "x"\nvolume = "ct"\nlabel = 1\n', "structure 'x': volume: no volume 'ct'"),
    ('[[structure]]\nname = "x"\nvolume = "neck"\nlabel = "spleen"\n',
     "structure 'x': label: no label named 'spleen'"),
    ('[[structure]]\nname = "x"\nvolume = "neck"\nlabel = 42\n',
     "structure 'x': label: label 42 is not in the label table"),
    ('[[structure]]\nname = "x"\nvolume = "neck"\n', "structure 'x': label: give exactly one"),
    ('[[structure]]\nname = "x"\nmesh = "nowhere.stl"\n', "structure 'x': mesh: no such file"),
    ('[[structure]]\nname = "x"\nvolume = "neck"\nthreshold = "high"\n',
     "structure 'x': threshold: expected a finite number"),
])
def test_structure_errors(tmp_path, body, expect):
    path = scene_file(tmp_path, NECK + body)
    assert f"{path}: {expect}" in error_of(path)


def test_top_level_errors(tmp_path):
    assert "s.toml: camera.zoom: must lie in (0.0, 100.0]" in error_of(
        scene_file(tmp_path, '[camera]\nzoom = 0\n' + NECK + STRUCT))
    assert "s.toml: lights: unknown key" in error_of(
        scene_file(tmp_path, '[lights]\n' + NECK + STRUCT))
    assert "s.toml: background: each component must lie in [0, 1]" in error_of(
        scene_file(tmp_path, 'background = [2, 2, 2]\n' + NECK + STRUCT))
    assert "volume 'ct': source: no such file" in error_of(
        scene_file(tmp_path, '[volumes.ct]\nsource = "missing.nii.gz"\n' + STRUCT))
    assert "volume 'ct': source: unknown data set" in error_of(
        scene_file(tmp_path, '[volumes.ct]\nsource = "lits:17"\n' + STRUCT))
    assert "not valid TOML" in error_of(scene_file(tmp_path, "[[structure]\n"))
    assert "at least one [[structure]]" in error_of(scene_file(tmp_path, NECK))
    assert "view_up: must not be parallel" in error_of(
        scene_file(tmp_path, '[camera]\ndirection = [0, 0, 1]\nview_up = [0, 0, 2]\n' + NECK + STRUCT))


def test_label_id_missing_from_nifti_named_at_build(tmp_path):
    from pystipple.volumes.volume import Volume
    from pystipple.volumes.readers import write_nifti

    data = np.zeros((6, 6, 6), np.int16)
    data[2:4, 2:4, 2:4] = 1
    write_nifti(Volume(data), tmp_path / "seg.nii")
    path = scene_file(tmp_path, """
        [volumes.seg]
        source = "seg.nii"
        labels = { 1 = "organ", 2 = "lesion" }
        [[structure]]
        name = "lesion"
        volume = "seg"
        label = "lesion"
        """)
    scene = load_scene(path)
    with pytest.raises(InputError) as err:
        build_scene(scene, progress=False)
    assert str(err.value) == (f"{path}: structure 'lesion': label: label 2 'lesion' is in the "
                              "label table but absent from volume 'seg' "
                              "(1 label present: 1 'organ')")


def test_second_build_hits_the_cache(tmp_path):
    path = scene_file(tmp_path, NECK + STRUCT + 'filters = { smooth = "taubin" }\n'
                      '[[structure]]\nname = "nodes"\nvolume = "neck"\nlabel = 11\n')
    cache = SurfaceCache(tmp_path / "cache")
    first = build_scene(load_scene(path), cache=cache, progress=False)
    assert cache.hits == 0 and cache.misses == 2
    second = build_scene(load_scene(path), cache=cache, progress=False)
    assert cache.hits == 2 and all(b.from_cache for b in second.built)
    for a, b in zip(first.built, second.built):
        assert np.array_equal(a.mesh.vertices, b.mesh.vertices)
    # A changed parameter is a different surface: rebuilt, not served stale.
    path.write_text(path.read_text().replace('smooth = "taubin"', 'smooth = "hc", smooth_iterations = 3'))
    third = build_scene(load_scene(path), cache=cache, progress=False)
    assert [b.from_cache for b in third.built] == [False, True]


def test_mesh_only_scene_imports_no_volume_library(tmp_path):
    import trimesh

    trimesh.creation.icosphere(2, 5.0).export(tmp_path / "ball.stl")
    path = scene_file(tmp_path, """
        [[structure]]
        name = "ball"
        mesh = "ball.stl"
        style = "shade"
        color = [1, 0, 0]
        """)
    code = (f"import sys, json; from pystipple.scene import load_scene, build_scene; "
            f"s = build_scene(load_scene({str(path)!r}), progress=False); "
            "print(json.dumps([s.face_count(), sorted(m for m in "
            "('skimage', 'pymeshlab', 'nibabel', 'mrcfile') if m in sys.modules)]))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                         check=True)
    faces, heavy = json.loads(out.stdout.strip().splitlines()[-1])
    assert faces == 320 and heavy == []


def test_nifti_template_with_label_table(tmp_path):
    from pystipple.volumes.neck_phantom import main as write_phantom

    for leaf in ("segmentation.toml", "segmentation-labels.toml"):
        (tmp_path / leaf).write_text((SCENES / "examples" / leaf).read_text())
    write_phantom([str(tmp_path / "segmentation.nii.gz")])
    scene = build_scene(load_scene(tmp_path / "segmentation.toml"), progress=False)
    tumour = scene.built[0]
    assert tumour.role == "focus" and tumour.property.color == (0.9, 0.15, 0.6)  # from the label table
    assert tumour.mesh.is_closed()


def test_style_override_and_renderer_glue(tmp_path, monkeypatch):
    scene = build_scene(load_scene(SCENES / "neck.toml"), progress=False)
    dots = scene.with_style("stipple")
    assert {b.property.style for b in dots.built} == {"stipple"}
    assert {b.property.style for b in scene.built} == {"shade", "stipple", "color-stipple"}
    with pytest.raises(InputError, match="--style: unknown style"):
        scene.with_style("hatch")
    from pystipple.scene import scene_to_renderer

    r = scene_to_renderer(scene)
    assert len(r.actors) == sum(b.visible for b in scene.built)
    assert r.actors[0].property.style == "shade" and r.actors[0].name == "tumour"
    assert r.actors[0].property is scene.built[0].property  # one Property, not a copy
    view = r.camera.view_matrix()
    centre = np.append(scene.bounds().mean(axis=0), 1.0)
    assert (view @ centre)[2] < 0  # the scene lies in front of the camera


@pytest.mark.parametrize("name", ["neck", pytest.param("liver", marks=needs_liver),
                                  pytest.param("kidney", marks=needs_liver),
                                  pytest.param("head", marks=needs_cranium)])
def test_shipped_scenes_build(name):
    scene = build_scene(load_scene(SCENES / f"{name}.toml"), progress=False)
    assert 10_000 < scene.face_count() <= 200_000
    for b in scene.built:
        if not b.visible:  # hidden structures are not built
            assert b.mesh is None
            continue
        assert b.mesh.face_count > 0 and np.all(np.isfinite(b.mesh.vertices))
    if name == "liver":
        styles = {b.name: (b.role, b.property.style) for b in scene.built}
        assert styles["tumour"] == ("focus", "shade") and styles["liver"][1] == "color-stipple"
        assert next(b for b in scene.built if b.name == "liver").property.opacity < 1.0
