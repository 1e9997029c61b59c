"""The layers hold: only render.gl imports OpenGL, a mesh render needs no extra, value
objects are frozen, geometry is prepared without a context, extras fail in one line."""

import ast
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import subprocess_env
from pystipple.errors import InputError
from pystipple.render.lighting import Light, Material
from pystipple.render.property import Property

PACKAGE = Path(__file__).resolve().parents[1] / "pystipple"
GL_PACKAGE = PACKAGE / "render" / "gl"


def imported_modules(path):
    """Every module an ``import`` or ``from ... import`` in ``path`` names (absolute)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append(node.module)
    return names


def test_only_render_gl_imports_opengl():
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        inside_gl = GL_PACKAGE in path.parents
        for name in imported_modules(path):
            if name.split(".")[0] == "OpenGL" and not inside_gl:
                offenders.append(f"{path.relative_to(PACKAGE.parent)} imports {name}")
    assert offenders == []
    # The rule is checked for real: the GL package does import OpenGL.
    assert any(n.startswith("OpenGL") for n in imported_modules(GL_PACKAGE / "context.py"))


def test_every_subpackage_says_its_job():
    for init in PACKAGE.rglob("__init__.py"):
        doc = ast.get_docstring(ast.parse(init.read_text()))
        assert doc and len(doc.splitlines()) >= 1, init


HEAVY = ("OpenGL", "skimage", "pymeshlab", "nibabel", "mrcfile", "scipy", "matplotlib",
         "pyrender")


def _loaded_after(code):
    probe = (code + "\nimport sys, json\n"
             f"print(json.dumps(sorted(m for m in {list(HEAVY)!r} if sys.modules.get(m) is not None)))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env=subprocess_env())
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def test_import_pystipple_loads_nothing_heavy():
    assert _loaded_after("import pystipple; pystipple.Property; pystipple.Camera") == "[]"


def test_a_mesh_render_needs_no_extra(tmp_path):
    import trimesh

    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(2).export(path)
    extras = [m for m in HEAVY if m != "OpenGL"]
    code = (f"import sys\nfor m in {extras!r}: sys.modules[m] = None  # as if not installed\n"
            "from pystipple.cli import main\n"
            f"assert main(['render', {str(path)!r}, '-o', {str(tmp_path / 'b.png')!r}, "
            "'--size', '32']) == 0")
    assert _loaded_after(code) == '["OpenGL"]'
    assert (tmp_path / "b.png").stat().st_size > 100


def test_a_missing_extra_is_one_line_naming_it(tmp_path):
    # scikit-image hidden from the child: the neck scene must say how to get it.
    code = ("import sys; sys.modules['skimage'] = None\n"
            "from pystipple.cli import main\n"
            f"main(['render', 'scenes/neck.toml', '-o', {str(tmp_path / 'n.png')!r}])")
    root = PACKAGE.parent
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env(PYSTIPPLE_CACHE=str(tmp_path / "cache")), cwd=root)
    lines = out.stderr.strip().splitlines()
    assert lines[-1] == ("pystipple render: error: extracting a surface (marching cubes) needs "
                         "scikit-image: pip install 'pystipple[volumes]'")
    assert not (tmp_path / "n.png").exists()


def test_pymeshlab_without_its_libraries_names_the_debian_packages(monkeypatch):
    from pystipple import extras

    def failing(name):
        raise ImportError("libGL.so.1: cannot open shared object file: No such file or directory")

    monkeypatch.setattr(extras.importlib, "import_module", failing)
    with pytest.raises(extras.MissingExtra) as caught:
        extras.require("pymeshlab", "smoothing a surface")
    message = str(caught.value)
    assert "\n" not in message and "libGL.so.1" in message
    assert message.endswith("apt-get install -y libgl1 libopengl0 libfontconfig1")


# -- frozen, validated value objects -------------------------------------------
@pytest.mark.parametrize("value, field", [(Property(), "style"), (Material(), "diffuse"),
                                          (Light(), "direction")])
def test_value_objects_are_frozen(value, field):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(value, field, getattr(value, field))


@pytest.mark.parametrize("make, field", [
    (lambda: Property(style="hatch"), "style"),
    (lambda: Property().replace(opacity=1.5), "opacity"),
    (lambda: Property(color=(1, 0)), "color"),
    (lambda: Property(cube_size=-1.0), "cube_size"),
    (lambda: Property(blend="sometimes"), "blend"),
    (lambda: Property(material="matte"), "material"),
    (lambda: Material(diffuse=float("nan")), "diffuse"),
    (lambda: Material(shininess=-2.0), "shininess"),
    (lambda: Light((0, 0, 0)), "direction"),
    (lambda: Light((1, float("inf"), 0)), "direction"),
])
def test_value_objects_are_validated_when_made(make, field):
    with pytest.raises(InputError) as caught:
        make()
    assert caught.value.field == field


def test_replace_makes_a_validated_variant():
    base = Property(style="color-stipple", color=(1, 0, 0))
    variant = base.replace(opacity=0.25)
    assert variant.opacity == 0.25 and variant.color == (1.0, 0.0, 0.0) and base.opacity == 1.0
    assert variant.translucent and not base.translucent


def test_actor_levels_start_afresh_when_the_property_changes_them(sphere):
    from pystipple.render.actor import Actor

    actor = Actor(sphere, Property(texture_screen_size=16.0))
    first = actor.levels(16)
    first.update(0.01)
    assert actor.levels(16) is first  # same settings: the state carries over frames
    actor.property = actor.property.replace(color=(0.5, 0.5, 0.5))
    assert actor.levels(16) is first  # colour does not touch the levels
    actor.property = actor.property.replace(texture_screen_size=32.0)
    second = actor.levels(16)
    assert second is not first and second.texture_screen_size == 32.0
    with pytest.raises(TypeError):
        actor.property = {"style": "shade"}


# -- geometry prepared without GL -----------------------------------------------
def test_mapper_prepares_geometry_without_a_context(torus):
    from pystipple.geometry.mesh import Mesh
    from pystipple.render.mapper import StippleMapper

    inward = Mesh(torus.vertices + 1e5, torus.faces[:, ::-1], name="inward")
    mapper = StippleMapper(inward)
    local = mapper.vertex_data[:, :3].astype(np.float64)
    assert np.abs(local).max() < 2.0  # anchor-relative: float32 keeps full precision
    tris = local[mapper.index_data.reshape(-1, 3).astype(np.int64)]
    signed = np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6.0
    assert signed == pytest.approx(inward.volume() * -1.0, rel=1e-4)  # wound outward
    assert mapper.clusters is not None and mapper.index_data.dtype == np.uint16
    everything = mapper.draw_ranges()
    assert everything is None
    first, count = mapper.draw_ranges(cull_eye=np.array([0.0, 0.0, 10.0]))
    assert count.sum() < inward.face_count and np.all(np.diff(first) > 0)
    with pytest.raises(ValueError):
        mapper.vertex_data[0, 0] = 1.0  # frozen with the mapper: a shared upload stays valid


def test_command_line_leaves_the_cores_to_llvmpipe():
    # One OpenBLAS thread for the command line (its threads spin against llvmpipe's),
    # set before NumPy loads; a caller's own setting is kept.
    import os
    import subprocess
    import sys

    code = ("import pystipple.cli, numpy, os; "
            "print(os.environ['OPENBLAS_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "1"
    out = subprocess.run([sys.executable, "-c", code], env={**env, "OPENBLAS_NUM_THREADS": "3"},
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "3"
