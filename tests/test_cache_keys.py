"""Cache keys come from the code a computation reaches (``files.code_key``), never from a
hand-kept list: editing any module a cached computation reaches, in a scratch copy of
the package, changes its key (a miss); editing an unrelated module keeps it (a hit)."""

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import subprocess_env
from pystipple.files import code_key
from pystipple.files.cache import cache_key
from pystipple.files.code_key import CodeGraph

PACKAGE = Path(__file__).resolve().parents[1] / "pystipple"

# Modules no cached computation may reach: an edit there keeps every key.
UNRELATED = ("pystipple.output.svg", "pystipple.view.server", "pystipple.render.gl.window",
             "pystipple.cli.render", "pystipple.batch.cases", "pystipple.render.lines")


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    """A copy of the package's sources (a scratch checkout) to edit."""
    root = tmp_path_factory.mktemp("checkout")
    shutil.copytree(PACKAGE, root / "pystipple", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    return root / "pystipple"


@pytest.fixture(scope="module")
def mesh():
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh

    return from_trimesh(trimesh.creation.icosphere(1), name="ball")


def _scene_inputs(tmp_path, mesh):
    import trimesh

    from pystipple.scene.model import StructureSpec
    from pystipple.volumes.data_sets import VolumeSource

    stl = tmp_path / "ball.stl"
    trimesh.Trimesh(mesh.vertices, mesh.faces).export(stl)
    nifti = tmp_path / "labels.nii.gz"
    nifti.write_bytes(b"not read: a key fingerprints the bytes")
    scene = SimpleNamespace(volumes={"neck": VolumeSource("phantom:neck"),
                                     "file": VolumeSource("labels.nii.gz", path=nifti)})
    return stl, nifti, scene, StructureSpec


def computations(tmp_path, mesh):
    """name -> (the modules the computation is done in, a function making its key now)."""
    from pystipple.geometry import draw_preparation, feature_lines, shape_tone, surface_terms
    from pystipple.geometry.feature_cache import FeatureCache
    from pystipple.scene.build import structure_cache_parts
    from pystipple.surfaces.levels import LevelCache
    from pystipple.volumes import totalsegmentator

    stl, nifti, scene, StructureSpec = _scene_inputs(tmp_path, mesh)
    features = FeatureCache(tmp_path / "features")

    def feature_key():
        return feature_lines.FeatureGeometry(mesh, cache=features)._key

    def tone_key():
        return shape_tone.ShapeTerms(mesh, mesh.normals, True, cache=features).key(
            "occlusion", [1, 2])

    def structure_key(**where):
        return lambda: cache_key(structure_cache_parts(StructureSpec("s", **where), scene))

    return {
        "feature lines": (["pystipple.geometry.feature_lines"], feature_key),
        "tone terms": (["pystipple.geometry.shape_tone"], tone_key),
        "draw preparation": (["pystipple.geometry.draw_preparation"], draw_preparation.code_stamp),
        "surface terms": (["pystipple.geometry.surface_terms"], surface_terms.code_stamp),
        "levels of detail": (["pystipple.surfaces.levels"],
                             lambda: LevelCache(tmp_path / "levels").key(mesh, 0.5, 2000)),
        "nifti label names": (["pystipple.volumes.totalsegmentator"],
                              lambda: totalsegmentator.multilabel_key(nifti)),
        "mesh-file surface": (["pystipple.surfaces.jobs", "pystipple.geometry.mesh_files"],
                              structure_key(mesh=stl)),
        "phantom surface": (["pystipple.surfaces.jobs", "pystipple.volumes.data_sets"],
                            structure_key(volume="neck", label=[1])),
        "nifti surface": (["pystipple.surfaces.jobs", "pystipple.volumes.data_sets",
                           "pystipple.volumes.readers"], structure_key(volume="file", label=[1])),
    }


def _keys_with(graph, monkeypatch, makers):
    monkeypatch.setattr(code_key, "_graph", graph)
    return {name: make() for name, make in makers.items()}


def test_editing_any_reached_module_changes_its_keys_and_others_keep_them(
        scratch, mesh, tmp_path, monkeypatch):
    table = computations(tmp_path, mesh)
    makers = {name: make for name, (_, make) in table.items()}
    store = tmp_path / "imports.json"  # parsed imports, shared by the graphs made below
    real = _keys_with(CodeGraph(PACKAGE, store), monkeypatch, makers)
    graph = CodeGraph(scratch, store)
    base = _keys_with(graph, monkeypatch, makers)
    assert base == real  # the copy is the package: same code, same keys
    reached = {name: set(graph.reached(*roots)[0])
               for name, (roots, _) in table.items()}
    # what the hand-kept lists missed is reached now
    assert "pystipple.geometry.vertex_order" in reached["feature lines"]  # contour culling
    assert {"pystipple.geometry.mesh_distance", "pystipple.geometry.nearest_triangle"} <= \
        reached["levels of detail"]
    assert {"pystipple.surfaces.extraction", "pystipple.surfaces.smoothing",
            "pystipple.surfaces.decimation", "pystipple.geometry.components",
            "pystipple.volumes.orientation", "pystipple.geometry.surface_terms"} <= \
        reached["phantom surface"]
    assert "pystipple.volumes.neck_phantom" in reached["phantom surface"]
    assert "pystipple.geometry.binary_meshes" in reached["mesh-file surface"]
    every = set().union(*reached.values())
    assert not every & set(UNRELATED)
    for module in sorted(every | set(UNRELATED)):
        path = graph.path_of(module)
        original = path.read_bytes()
        path.write_bytes(original + b"\n# edited\n")
        try:
            keys = _keys_with(CodeGraph(scratch, store), monkeypatch, makers)
        finally:
            path.write_bytes(original)
        for name in table:
            if module in reached[name]:
                assert keys[name] != base[name], f"{name}: editing {module} kept the key"
            else:
                assert keys[name] == base[name], f"{name}: editing {module} changed the key"


def test_the_package_and_library_versions_are_in_every_key(scratch, mesh, tmp_path,
                                                           monkeypatch):
    makers = {name: make for name, (_, make) in computations(tmp_path, mesh).items()}
    base = _keys_with(CodeGraph(scratch), monkeypatch, makers)
    init = scratch / "__init__.py"
    original = init.read_text()
    init.write_text(re.sub(r'__version__ = "[^"]+"', '__version__ = "99.0"', original))
    try:
        bumped = _keys_with(CodeGraph(scratch), monkeypatch, makers)
    finally:
        init.write_text(original)
    assert all(bumped[n] != base[n] for n in base)
    real = code_key.library_version
    monkeypatch.setattr(code_key, "library_version",
                        lambda name: "numpy==0.0" if name == "numpy" else real(name))
    upgraded = _keys_with(CodeGraph(scratch), monkeypatch, makers)
    assert all(upgraded[n] != base[n] for n in base)  # each reaches NumPy
    libraries = CodeGraph(scratch).reached("pystipple.surfaces.levels")[1]
    assert "fast_simplification" in libraries  # imported through extras.require
    monkeypatch.undo()
    assert re.fullmatch(r"fast[-_]simplification==[\w.]+",
                        code_key.library_version("fast_simplification"))
    assert code_key.library_version("skimage").startswith("scikit-image==")
    assert code_key.library_version("no_such_library") is None


def test_the_walk_reads_what_runs():
    graph = CodeGraph(PACKAGE)
    probe = PACKAGE / "geometry" / "feature_lines.py"
    source = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import occlusion\n"
              "def f():\n    from .vertex_order import _spread_bits\n"
              "    ndimage = require('scipy.ndimage', 'x')\n    return lambda: 0\n"
              "from .. import extras\n")
    names = graph.imports_in(probe, source)
    assert set(names) == {"typing", "pystipple.extras", "pystipple.geometry.vertex_order",
                          "scipy.ndimage"}
    own, other = graph.reached("pystipple.geometry.vertex_order")
    assert "pystipple.geometry" in own and "pystipple" not in own  # the root's front: version
    with pytest.raises(ValueError):
        graph.reached("pystipple.no_such_module")


def test_a_render_in_a_scratch_checkout_misses_after_an_edit(scratch, tmp_path):
    # end to end: a process that imports the edited copy makes its feature terms again
    code = ("import sys, trimesh\n"
            "from pystipple.geometry.mesh_files import from_trimesh\n"
            "from pystipple.geometry.feature_cache import FeatureCache\n"
            "from pystipple.geometry.feature_lines import FeatureGeometry\n"
            "cache = FeatureCache(sys.argv[1])\n"
            "FeatureGeometry(from_trimesh(trimesh.creation.icosphere(1)), cache=cache)\n"
            "import pystipple; print(pystipple.__file__)\n"
            "print(cache.hits, cache.misses)\n")
    env = subprocess_env(PYSTIPPLE_CACHE=str(tmp_path / "c"))
    env["PYTHONPATH"] = str(scratch.parent)  # the scratch checkout, not this one

    def run():
        out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "features")],
                             capture_output=True, text=True, env=env, cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        where, counts = out.stdout.splitlines()[-2:]
        assert Path(where).parent == scratch
        return counts.split()

    assert run() == ["0", "1"]
    vertex_order = scratch / "geometry" / "vertex_order.py"
    original = vertex_order.read_bytes()
    vertex_order.write_bytes(original + b"\n# a change to the locality order\n")
    try:
        assert run() == ["0", "1"]
    finally:
        vertex_order.write_bytes(original)
    assert run() == ["1", "0"]  # the entry of the first run, kept


# -- no hand-kept code-file lists -----------------------------------------------------
def hand_kept_lists(path):
    """Places in ``path`` that name code files or modules by hand: a ``.py`` file name in
    a literal, a collection of two or more ``pystipple.*`` module names, or ``__file__``
    read or hashed."""
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and re.fullmatch(r"[\w/.]+\.py", node.value) and node.value != "__init__.py":
            found.append(f"{path.name}:{node.lineno}: {node.value!r}")
        elif isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            names = [e.value for e in node.elts if isinstance(e, ast.Constant)
                     and isinstance(e.value, str) and re.fullmatch(r"pystipple(\.\w+)+", e.value)]
            if len(names) >= 2:
                found.append(f"{path.name}:{node.lineno}: {names}")
        elif isinstance(node, ast.Call) and any(
                isinstance(n, ast.Name) and n.id == "__file__" for a in node.args
                for n in ast.walk(a)):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if called in ("open", "file_fingerprint", "read_bytes", "sha256"):
                found.append(f"{path.name}:{node.lineno}: {called}(__file__)")
    return found


def test_no_hand_kept_code_file_lists_remain():
    offenders = [hit for path in sorted(PACKAGE.rglob("*.py")) for hit in hand_kept_lists(path)]
    assert offenders == []


def test_the_list_finder_finds_the_old_lists(tmp_path):
    probe = tmp_path / "old.py"
    probe.write_text('_MODULES = ("edges.py", "mesh.py")\n'
                     'CODE = ("pystipple.surfaces.smoothing", "pystipple.geometry.components")\n'
                     'key = file_fingerprint(__file__)\n'
                     'root = Path(x) / "bench" / "__init__.py"\n')
    assert len(hand_kept_lists(probe)) == 4
    assert np.all([":" in hit for hit in hand_kept_lists(probe)])
