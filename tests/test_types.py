"""The public API has type hints, and mypy finds no error in it (settings: setup.cfg [mypy])."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "pystipple"

# The modules mypy checks: the package front (``pystipple.__all__``), ``pystipple.vtk``,
# ``pystipple.pyvista``, ``render``, ``render.gl`` and ``scene``, the output writers, and
# the errors and extras every one of them raises through.
PUBLIC_API = (
    "__init__.py",
    "vtk.py",
    "pyvista.py",
    "errors.py",
    "extras.py",
    "geometry/mesh.py",
    "geometry/mesh_files.py",
    "output/images.py",
    "output/labels.py",
    "output/picture.py",
    "output/vector.py",
    "output/write.py",
    "render/__init__.py",
    "render/actor.py",
    "render/camera.py",
    "render/color.py",
    "render/compositing.py",
    "render/cube_mapping.py",
    "render/cube_size.py",
    "render/dot_passes.py",
    "render/frame.py",
    "render/gl/__init__.py",
    "render/gl/binding.py",
    "render/gl/context.py",
    "render/gl/drawer.py",
    "render/gl/framebuffer.py",
    "render/gl/lines.py",
    "render/gl/mapper.py",
    "render/gl/program.py",
    "render/gl/resources.py",
    "render/gl/split_window.py",
    "render/gl/stipple_program.py",
    "render/gl/texture.py",
    "render/gl/tiled.py",
    "render/gl/vector.py",
    "render/gl/window.py",
    "render/lighting.py",
    "render/lines.py",
    "render/lod.py",
    "render/mapper.py",
    "render/platforms.py",
    "render/projection.py",
    "render/property.py",
    "render/renderer.py",
    "render/screen_box.py",
    "render/styles.py",
    "render/tiles.py",
    "render/tone.py",
    "render/labels/placement.py",
    "render/workers.py",
    "scene/__init__.py",
    "scene/anatomy.py",
    "scene/build.py",
    "scene/examples.py",
    "scene/loader.py",
    "scene/model.py",
    "scene/options.py",
    "scene/pipeline.py",
    "scene/starter.py",
    "scene/to_renderer.py",
    "scene/writer.py",
    "texture/tone_texture.py",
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
    # (older mypy says "arguments" where newer says "parameters")
    found = [re.sub(r"^.*?:(\d+): error: ", r"\1: ", line) for line in errors]
    assert len(found) == 2 and all(line.endswith("[no-untyped-def]") for line in found)
    assert found[0].startswith("1: Function is missing a type annotation  ")
    assert re.match(r"5: Function is missing a type annotation for one or more "
                    r"(parameters|arguments) ", found[1])


def python_modules(folder):
    return {p.relative_to(PACKAGE).as_posix() for p in (PACKAGE / folder).glob("*.py")}


def test_every_public_module_is_listed():
    import pystipple

    assert len(set(PUBLIC_API)) == len(PUBLIC_API)
    public = {"__init__.py", "vtk.py", "pyvista.py", "errors.py", "extras.py", "output/write.py",
              "output/vector.py"}
    public |= {m.replace(".", "/") + ".py" for m in pystipple._EXPORTS.values()}
    public |= python_modules("render") | python_modules("render/gl") | python_modules("scene")
    assert public == set(PUBLIC_API)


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


# -- what mypy found: Optional values and loose tuples that failed far from their cause ----
def test_a_renderer_background_is_three_values_in_0_1():
    # four values were taken and failed at the first draw (ctypes: "argument 5")
    from pystipple.errors import InputError
    from pystipple.render.renderer import Renderer

    assert Renderer(background=[0, 0.5, 1]).background == (0.0, 0.5, 1.0)
    for bad in ((1.0, 1.0, 1.0, 1.0), (1.0, 1.0), (2.0, 0.0, 0.0), "white"):
        with pytest.raises(InputError) as caught:
            Renderer(background=bad)
        assert (caught.value.source, caught.value.field) == ("renderer", "background")


def test_line_bias_of_an_actor_without_lines_says_so(sphere):
    from pystipple.render.actor import Actor
    from pystipple.render.camera import Camera
    from pystipple.render.lines import Lines, line_bias

    actor = Actor(sphere, name="ball")
    with pytest.raises(ValueError, match="ball has no lines"):
        line_bias(actor, Camera(), 100)  # was: 'NoneType' object has no attribute 'width'
    camera = Camera(position=(0.0, 0.0, 10.0))
    given = line_bias(actor, camera, 100, "crease", Lines(width=2.0))
    assert given == pytest.approx((3.0 + 2.0) * camera.world_per_pixel(actor.center, 100))


def test_cube_levels_have_no_edge_before_their_first_frame():
    from pystipple.render.cube_size import CubeLevels

    levels = CubeLevels(texture_screen_size=16.0)
    with pytest.raises(RuntimeError, match="before the first update"):
        levels.cube_size  # was: TypeError "must be real number, not NoneType"
    levels.update(0.25)
    assert levels.cube_size == 16.0 * 0.25
    assert CubeLevels(start_cube_size=2.0).cube_size == 2.0
