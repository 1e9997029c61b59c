"""The public API has type hints, and mypy finds no error in it (settings: setup.cfg [mypy])."""

import ast
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "pystipple"

# The modules mypy checks: the package front (``pystipple.__all__``), ``pystipple.vtk``,
# ``pystipple.pyvista``, ``render``, ``render.gl`` and ``scene``, and the output writers.
PUBLIC_API = (
    "__init__.py",
    "vtk.py",
    "pyvista.py",
    "geometry/mesh_files.py",
    "texture/tone_texture.py",
    "output/images.py",
    "render/camera.py",
    "render/color.py",
    "render/compositing.py",
    "render/cube_mapping.py",
    "render/cube_size.py",
    "render/dot_passes.py",
    "render/lighting.py",
    "render/lines.py",
    "render/platforms.py",
    "render/projection.py",
    "render/screen_box.py",
    "render/styles.py",
    "render/tiles.py",
    "render/tone.py",
    "render/gl/context.py",
    "render/gl/framebuffer.py",
    "render/gl/lines.py",
    "render/gl/mapper.py",
    "render/gl/program.py",
    "render/gl/resources.py",
    "render/gl/stipple_program.py",
    "render/gl/texture.py",
    "render/gl/window.py",
    "scene/anatomy.py",
    "scene/starter.py",
    "scene/writer.py",
)
# Public modules whose hints are still to come (other work was changing them).
NOT_YET = (
    "geometry/mesh.py",
    "output/vector.py",
    "output/write.py",
    "render/__init__.py",
    "render/actor.py",
    "render/frame.py",
    "render/lod.py",
    "render/mapper.py",
    "render/property.py",
    "render/renderer.py",
    "render/gl/__init__.py",
    "render/gl/drawer.py",
    "render/gl/split_window.py",
    "render/gl/tiled.py",
    "render/gl/vector.py",
    "scene/__init__.py",
    "scene/build.py",
    "scene/loader.py",
    "scene/model.py",
    "scene/options.py",
    "scene/pipeline.py",
    "scene/to_renderer.py",
)

UNTYPED_PROBE = """\
def untyped(value):
    return value


def half_typed(value: int, other) -> int:
    return value


def typed(value: int) -> int:
    return value
"""


def run_mypy(*paths):
    """mypy with the project's settings on ``paths``: (exit status, output lines)."""
    out = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(REPO / "setup.cfg"),
                          "--no-error-summary", "--show-error-codes", *map(str, paths)],
                         capture_output=True, text=True, cwd=REPO)
    assert out.returncode in (0, 1), out.stdout + out.stderr  # 2: mypy itself failed
    return out.returncode, out.stdout.splitlines()


def test_mypy_finds_no_error_in_the_public_api(tmp_path):
    # A probe beside the package shows that the settings demand hints on every function.
    probe = tmp_path / "untyped_probe.py"
    probe.write_text(UNTYPED_PROBE)
    status, lines = run_mypy(*(PACKAGE / m for m in PUBLIC_API), probe)
    errors = [line for line in lines if ": error:" in line]
    # (by name: mypy's cache may give the folder of an earlier run's identical probe)
    in_package = [line for line in errors if Path(line.split(":")[0]).name != probe.name]
    assert in_package == []
    assert status == 1
    # disallow_untyped_defs, then disallow_incomplete_defs; the typed function passes
    assert [re.sub(r"^.*?:(\d+): error: ", r"\1: ", line) for line in errors] == [
        "1: Function is missing a type annotation  [no-untyped-def]",
        "5: Function is missing a type annotation for one or more parameters  [no-untyped-def]"]


def python_modules(folder):
    return {p.relative_to(PACKAGE).as_posix() for p in (PACKAGE / folder).glob("*.py")}


def test_every_public_module_is_listed():
    import pystipple

    assert len(set(PUBLIC_API)) == len(PUBLIC_API) and not set(PUBLIC_API) & set(NOT_YET)
    public = {"__init__.py", "vtk.py", "pyvista.py", "output/write.py", "output/vector.py"}
    public |= {m.replace(".", "/") + ".py" for m in pystipple._EXPORTS.values()}
    public |= python_modules("render") | python_modules("render/gl") | python_modules("scene")
    assert public == set(PUBLIC_API) | set(NOT_YET)


def test_type_checkers_see_every_name_of_the_package_front():
    # pystipple loads its names on first use; an "if TYPE_CHECKING:" block names the same
    # names from the same modules, so that type checkers and editors know them.
    import pystipple

    tree = ast.parse((PACKAGE / "__init__.py").read_text())
    guarded = [node for node in tree.body if isinstance(node, ast.If)
               and getattr(node.test, "id", None) == "TYPE_CHECKING"]
    assert len(guarded) == 1
    seen = {alias.name: node.module for node in guarded[0].body
            if isinstance(node, ast.ImportFrom) for alias in node.names}
    assert seen == pystipple._EXPORTS
