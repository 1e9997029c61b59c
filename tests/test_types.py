"""mypy checks the whole package and holds render, scene and the public API strictly
(settings: setup.cfg [mypy]).  The whole-package run is a step of .ci/run (about a minute
cold on 2 loaded cores, too long for a test); the tests here hold the settings to that
promise on probes, and the public API's hints to what mypy found."""

import ast
import configparser
import fnmatch
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "pystipple"

PROBE = """\
def untyped(value):
    return value


def half_typed(value: int, other) -> int:
    return value


def typed(value: int) -> int:
    return value


def generic(values: list) -> int:
    return len(values)
"""


def run_mypy(root, *modules):
    """mypy with the project's settings on probe modules written under ``root`` (a scratch
    folder laid out as the package): (exit status, error lines as "module:line: code")."""
    paths = []
    for name in modules:
        path = root.joinpath(*name.split(".")).with_suffix(".py")
        path.parent.mkdir(parents=True, exist_ok=True)
        for parent in path.parents:
            if parent == root:
                break
            (parent / "__init__.py").touch()
        path.write_text(PROBE)
        paths.append(path)
    out = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(REPO / "setup.cfg"),
                          "--cache-dir", str(root / ".mypy_cache"), "--no-error-summary",
                          "--show-error-codes", "--explicit-package-bases", *map(str, paths)],
                         capture_output=True, text=True, cwd=root)
    assert out.returncode in (0, 1), out.stdout + out.stderr  # 2: mypy itself failed
    errors = []
    for line in out.stdout.splitlines():
        found = re.match(r"^(.*?\.py):(\d+): error: .*\[([a-z-]+)\]$", line)
        if found:
            module = ".".join(Path(found.group(1)).with_suffix("").parts)
            errors.append(f"{module}:{found.group(2)}: {found.group(3)}")
    return out.returncode, errors


def test_the_settings_are_strict_on_render_scene_and_the_public_api(tmp_path):
    # the same probe in a strict module and in a checked, not strict one
    status, errors = run_mypy(tmp_path, "pystipple.render.probe", "pystipple.scene.probe",
                              "pystipple.output.picture", "pystipple.batch.probe")
    assert status == 1
    for strict in ("pystipple.render.probe", "pystipple.scene.probe", "pystipple.output.picture"):
        # no hints, half the hints (disallow_untyped_defs, disallow_incomplete_defs), a bare
        # generic (disallow_any_generics); the typed function passes
        assert [e for e in errors if e.startswith(strict + ":")] == [
            f"{strict}:1: no-untyped-def", f"{strict}:5: no-untyped-def",
            f"{strict}:13: type-arg"], errors
    # elsewhere hints are checked where given, and not demanded
    assert [e for e in errors if e.startswith("pystipple.batch.")] == []


def strict_sections():
    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    return [name[len("mypy-"):].split(",") for name in config.sections()
            if name.startswith("mypy-pystipple") and
            config[name].get("disallow_untyped_defs") == "True"]


def test_the_whole_package_is_checked_and_the_public_modules_strictly():
    import pystipple

    config = configparser.ConfigParser()
    config.read(REPO / "setup.cfg")
    assert config["mypy"]["files"] == "pystipple"
    assert (REPO / ".ci" / "run").read_text().count("-m mypy --config-file setup.cfg") == 1
    (patterns,) = strict_sections()
    public = {"pystipple", "pystipple.vtk", "pystipple.pyvista", "pystipple.render.camera",
              "pystipple.render.gl.window", "pystipple.scene.pipeline"}
    public |= {f"pystipple.{m}" for m in pystipple._EXPORTS.values()}
    loose = [m for m in public if not any(fnmatch.fnmatchcase(m, p) for p in patterns)]
    assert loose == []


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
