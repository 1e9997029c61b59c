"""The layers hold: only render.gl imports OpenGL, a mesh render needs no extra, value
objects are frozen, geometry is prepared without a context, extras fail in one line."""

import ast
import collections
import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import subprocess_env
from pystipple.errors import InputError
from pystipple.files.code_key import CodeGraph
from pystipple.render.lighting import Light, Material
from pystipple.render.property import Property

PACKAGE = Path(__file__).resolve().parents[1] / "pystipple"
GL_PACKAGE = PACKAGE / "render" / "gl"
_GRAPH = CodeGraph(PACKAGE)
_TYPED_GRAPH = CodeGraph(PACKAGE, type_checking=True)  # imports for type checkers too

# The layers, bottom to top: a module imports only from its own layer or lower ones.
# ``render`` is the GL-free render model, ``render.gl`` the drawer; ``scene`` turns
# inputs into renderers; ``cli`` only parses and prints, and nothing imports it.
LAYERS = (
    ("errors", "extras", "suggestions", "machine", "data", "glsl120"),
    ("files",),
    ("geometry",),
    ("volumes",),
    ("surfaces",),
    ("texture",),
    ("render",),
    ("scene",),
    ("render.gl",),
    ("web",),
    ("output",),
    ("analysis",),
    ("batch",),
    ("view",),
    ("vtk", "pyvista", "notebook"),
    ("cli", "__main__"),
)


def module_name(path):
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imported_modules(path, source=None):
    """Every module an import in ``path`` (or in ``source``, read as if it were ``path``)
    names: the walk the cache keys use (``files.code_key``), so the layers and the keys
    see the same imports."""
    return _GRAPH.imports_in(path, source)


def layer_of(module):
    """Index in LAYERS of a pystipple module (``pystipple.render.gl.window`` -> render.gl)."""
    parts = module.split(".")[1:]
    for length in (2, 1):
        key = ".".join(parts[:length])
        for index, layer in enumerate(LAYERS):
            if key in layer:
                return index
    raise AssertionError(f"{module} is in no layer: add its folder to LAYERS")


def python_files():
    return sorted(p for p in PACKAGE.rglob("*.py"))


def test_every_import_goes_down_the_layers():
    offenders = []
    for path in python_files():
        own = module_name(path)
        if own == "pystipple":  # the package's front: names load lazily, by string
            continue
        mine = layer_of(own)
        for name in imported_modules(path):
            # the package root imports nothing when loaded: its __version__ is for all
            if not name.startswith("pystipple."):
                continue
            if layer_of(name) > mine:
                offenders.append(f"{own} ({LAYERS[mine][0]}) imports {name} "
                                 f"({LAYERS[layer_of(name)][0]})")
    assert offenders == []


def test_the_layer_check_sees_relative_and_function_level_imports(tmp_path):
    # the walk itself: a relative import inside a function is found and resolved
    probe = PACKAGE / "geometry" / "mesh_files.py"
    names = imported_modules(probe)
    assert "pystipple.geometry.mesh" in names  # "from .mesh import Mesh" at the top
    assert "pystipple.files.formats" in names  # inside read_mesh
    assert layer_of("pystipple.render.gl.window") == LAYERS.index(("render.gl",))
    assert layer_of("pystipple.render.camera") == LAYERS.index(("render",))


def test_the_layer_check_skips_imports_only_type_checkers_see():
    # a type named in a hint may come from any layer: "if TYPE_CHECKING:" imports never run
    probe = PACKAGE / "render" / "camera.py"
    source = ("import typing\nfrom typing import TYPE_CHECKING\n"
              "if TYPE_CHECKING:\n    from ..output.images import write_image\n"
              "    from OpenGL import GL\nelse:\n    from ..output import svg\n"
              "if typing.TYPE_CHECKING:\n    import pystipple.batch.cases\n"
              "from ..scene import starter\n"
              "def f():\n    if TYPE_CHECKING:\n        from ..view import app\n"
              "    from ..analysis import coherence\n")
    names = imported_modules(probe, source)
    assert "pystipple.output.images" not in names and "OpenGL" not in names
    assert "pystipple.batch.cases" not in names and "pystipple.view.app" not in names
    # the else branch, module-level and function-level imports still count
    assert {"pystipple.output.svg", "pystipple.scene.starter",
            "pystipple.analysis.coherence"} <= set(names)
    # the same imports unguarded are seen
    plain = imported_modules(probe, "from ..output.images import write_image\n"
                                    "import pystipple.batch.cases\n")
    assert plain == ["pystipple.output.images", "pystipple.batch.cases"]


def import_graph(type_checking=True):
    """pystipple module -> the pystipple modules its imports name: module-level, function-level
    and (with ``type_checking``) ``if TYPE_CHECKING:`` ones.  A name imported from a package
    is an edge to the package's ``__init__``; the parent packages Python loads on the way to
    a submodule are not edges (every module would then sit in a circle with its package).
    The package front has no edges out: it loads its names by string on first use, and its
    ``if TYPE_CHECKING:`` block only re-exports them for editors."""
    paths = python_files()
    known = {module_name(p) for p in paths}
    graph = {}
    for path in paths:
        own = module_name(path)
        edges = set()
        if own == "pystipple":
            graph[own] = edges
            continue
        for name in (_TYPED_GRAPH if type_checking else _GRAPH).imports_in(path):
            if not (name == "pystipple" or name.startswith("pystipple.")):
                continue
            while name not in known and "." in name:  # "pystipple.render.Camera" -> render
                name = name.rsplit(".", 1)[0]
            if name in known and name != own:
                edges.add(name)
        graph[own] = edges
    return graph


def import_cycles(graph):
    """One circle of imports per strongly connected group of ``graph`` (Tarjan), each as the
    path ``[a, b, ..., a]``; [] when the graph has none."""
    index, low, stack, on_stack, groups = {}, {}, [], set(), []

    def visit(start):
        # iterative depth-first search: (node, iterator over its successors)
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph.get(nxt, ())))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    group = set()
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        group.add(member)
                        if member == node:
                            break
                    if len(group) > 1 or node in graph.get(node, ()):
                        groups.append(group)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    cycles = []
    for group in groups:
        first = min(group)
        # the shortest way back to ``first`` inside its group: a path a reader can follow
        came_from = {first: None}
        queue = collections.deque([first])
        end = None
        while queue and end is None:
            node = queue.popleft()
            for nxt in sorted(graph[node] & group):
                if nxt == first:
                    end = node
                    break
                if nxt not in came_from:
                    came_from[nxt] = node
                    queue.append(nxt)
        path = [first]
        while end is not None:
            path.append(end)
            end = came_from[end]
        cycles.append(path[::-1])
    return sorted(cycles)


def test_no_module_imports_itself_through_others():
    # any circle between modules, inside a layer too: run-time, function-level and imports
    # for type checkers alike (a type an import circle needs comes from a Protocol instead)
    cycles = import_cycles(import_graph())
    assert not cycles, "import circles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_the_circle_check_finds_a_circle_and_names_its_path():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e"}}
    assert import_cycles(graph) == [["a", "b", "c", "a"], ["e", "e"]]
    assert import_cycles({"a": {"b"}, "b": set()}) == []
    # the real graph has the edges the check relies on: a function-level one ...
    graph = import_graph()
    assert "pystipple.files.formats" in graph["pystipple.geometry.mesh_files"]
    # ... and one only type checkers see (render.gl.resources names StippleMapper's type)
    assert "pystipple.render.mapper" in graph["pystipple.render.gl.resources"]
    assert "pystipple.render.mapper" not in import_graph(type_checking=False)[
        "pystipple.render.gl.resources"]


def test_nothing_imports_cli_and_cli_holds_no_rendering():
    for path in python_files():
        own = module_name(path)
        if own.startswith("pystipple.cli") or own == "pystipple.__main__":
            continue
        assert not [n for n in imported_modules(path) if n.startswith("pystipple.cli")], own
    # cli only parses and prints: it draws nothing and writes no file itself
    for path in (PACKAGE / "cli").glob("*.py"):
        names = imported_modules(path)
        assert not [n for n in names if n.startswith(("pystipple.render.gl", "OpenGL", "PIL"))], \
            path.name


def test_every_registered_format_function_resolves():
    from pystipple.files.formats import INPUT_FORMATS, OUTPUT_FORMATS

    for fmt in INPUT_FORMATS + OUTPUT_FORMATS:
        assert callable(fmt.load()), fmt.name
        if fmt.folder:
            assert callable(__import__("importlib").import_module(
                fmt.detect.split(":")[0]).__dict__[fmt.detect.split(":")[1]])


def test_only_render_gl_imports_opengl():
    offenders = []
    for path in python_files():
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


def test_an_actor_holds_data_and_reads_no_file(sphere, tmp_path):
    # files are read at the input step; levels of detail, pools and the disk cache are the
    # renderer's LevelService, so the actor's module reaches none of them
    import warnings

    from pystipple.render.actor import Actor
    from pystipple.render.level_service import LevelService
    from pystipple.render.renderer import Renderer

    imported = set(imported_modules(PACKAGE / "render" / "actor.py"))
    assert not {m for m in imported if m.split(".")[0] in ("concurrent", "threading", "sys")
                or m.startswith(("pystipple.surfaces", "pystipple.files"))}, imported
    assert "as_mesh(" not in (PACKAGE / "render" / "actor.py").read_text()
    path = tmp_path / "ball.stl"
    path.write_bytes(b"never read")
    with pytest.raises(TypeError, match="read_mesh"):
        Actor(path)
    actor = Actor(sphere)
    allowed = (str, bool, type(None), dict, tuple, Property)
    kinds = {type(v).__name__ for v in vars(actor).values() if not isinstance(v, allowed)}
    assert kinds == {"StippleMapper", "Mesh"}  # no pool, future, cache or chain
    renderer = Renderer()
    assert isinstance(renderer.levels, LevelService)
    with warnings.catch_warnings(record=True) as caught:  # the old methods: one release
        warnings.simplefilter("always")
        assert actor.lod_epsilon(renderer.camera, 64, 64) is None
    assert "renderer.levels.epsilon" in str(caught[0].message)
    assert caught[0].category is DeprecationWarning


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


def test_every_public_name_resolves():
    import importlib

    import pystipple

    for name in pystipple.__all__:
        value = getattr(pystipple, name)
        assert value is not None, name
        module = importlib.import_module(f"pystipple.{pystipple._EXPORTS[name]}")
        if name == "render":  # the one call, which also reads as the render package
            value = value.__wrapped__
        assert getattr(module, name) is value, name
    from pystipple.render.mapper import StippleMapper

    assert pystipple.StippleMapper is StippleMapper
    for package in ("pystipple.scene", "pystipple.render"):
        module = importlib.import_module(package)
        for name in getattr(module, "__all__", ()):
            assert getattr(module, name) is not None, f"{package}.{name}"
    with pytest.raises(AttributeError):
        pystipple.NoSuchName


def test_the_design_page_layer_table_is_the_layer_order():
    import re

    text = (PACKAGE.parent / "docs" / "design" / "index.md").read_text()
    section = text[text.index("| layer | stage | job |"):]
    section_rows = []
    for line in section.splitlines()[2:]:  # after the header and its rule
        if not line.startswith("|"):
            break
        section_rows.append(line)
    written = [tuple(n.rstrip("/").replace("/", ".") for n in re.findall(r"`([^`]+)`",
                                                                          row.split("|")[1]))
               for row in section_rows]
    expected = [tuple(n for n in layer if n not in ("data", "glsl120", "__main__"))
                for layer in LAYERS]
    assert written == expected


def test_the_command_line_guide_format_tables_are_the_registries():
    from pystipple.files.formats import INPUT_FORMATS, OUTPUT_FORMATS

    text = (PACKAGE.parent / "docs" / "guide" / "command-line.md").read_text()

    def table(header):
        lines = text[text.index(header):].splitlines()[2:]
        return [[c.strip() for c in line.strip("|").split("|")]
                for line in lines[:next(k for k, s in enumerate(lines) if not s.startswith("|"))]]

    def names(fmt):
        return ", ".join(f"`{s}`" for s in fmt.suffixes) or "a folder (by content)"

    def extra(fmt):
        return f"`{fmt.extra}`" if fmt.extra else "core"

    assert table("| format | names | kind | extra |\n") == [
        [f.name, names(f), f.kind, extra(f)] for f in INPUT_FORMATS]
    assert table("| format | names | kind | extra | largest side |") == [
        [f.name, names(f), f.kind, extra(f), f"{f.max_side:,} px" if f.max_side else "any (tiled)"]
        for f in OUTPUT_FORMATS]


def test_the_getting_started_pip_table_lists_each_extras_packages():
    import configparser
    import re

    config = configparser.ConfigParser()
    config.read(PACKAGE.parent / "setup.cfg")

    def names(text):
        return {re.split(r"[<>=!~ ]", line.strip())[0].lower()
                for line in text.strip().splitlines() if line.strip()}

    extras = {name: names(value) for name, value in config["options.extras_require"].items()}
    readme = (PACKAGE.parent / "docs" / "getting-started.md").read_text()
    rows = {}
    for line in readme[readme.index("| part | pip |"):].splitlines()[2:]:
        if not line.startswith("|"):
            break
        part, pip = line.split("|")[1:3]
        found = re.match(r"\s*`(\w+)`", part)
        listed = re.search(r"\(([^)]*)\)", pip)
        key = found.group(1) if found else part.split(":")[0].strip()
        rows[key] = {n.strip().lower() for n in listed.group(1).split(",")} if listed else None
    assert rows["core"] == names(config["options"]["install_requires"])
    for extra, packages in extras.items():
        if extra == "all":  # everything above but pyrender
            assert packages == set().union(*(p for e, p in extras.items() if e != "all"))
        else:
            assert rows[extra] == packages, extra
