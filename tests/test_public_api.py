"""The public API: every name of ``pystipple.__all__`` has a numpydoc docstring whose examples
run (doctests over the public modules, as ``pytest --doctest-modules`` would), the one call
``pystipple.render`` draws what the command line draws, and removed names keep a shim."""

import doctest
import importlib
import inspect
import re

import numpy as np
import pytest
import trimesh
from PIL import Image

import pystipple
from pystipple.errors import InputError, MovedWarning


def public_object(name):
    value = getattr(pystipple, name)
    return value.__wrapped__ if name == "render" else value  # the one call's function


def public_modules():
    """The modules the names of ``__all__`` come from."""
    return sorted({f"pystipple.{m}" for m in pystipple._EXPORTS.values()})


def sections(doc):
    """The numpydoc section titles of ``doc`` (a title line over a line of dashes)."""
    lines = doc.splitlines()
    return {lines[k].strip() for k in range(len(lines) - 1)
            if lines[k].strip() and re.fullmatch(r"-{3,}", lines[k + 1].strip())}


def documented_parameters(doc):
    """Names listed in the Parameters section (``name : type`` lines; ``a, b : type``)."""
    text = doc.split("Parameters\n----------\n", 1)[1]
    text = re.split(r"\n\S[^\n]*\n-{3,}\n", "\n" + text, maxsplit=1)[0]
    names = set()
    for line in text.splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ")[0]
            names |= {n.strip().lstrip("*") for n in head.split(",")}
    return names


def signature_parameters(value):
    try:
        params = inspect.signature(value).parameters
    except (TypeError, ValueError):
        return set()
    return {n for n, p in params.items() if n not in ("self", "cls")}


@pytest.mark.parametrize("name", pystipple.__all__)
def test_every_public_name_has_a_numpydoc_docstring(name):
    value = public_object(name)
    doc = inspect.getdoc(value) or ""
    found = sections(doc)
    needed = {"Examples"}
    if signature_parameters(value):
        needed.add("Parameters")
    if not inspect.isclass(value):
        needed.add("Returns")  # a class's call returns the instance itself
    assert needed <= found, f"{name}: missing {sorted(needed - found)}"
    assert ">>> " in doc.split("Examples\n--------", 1)[1], name
    if "Parameters" in needed:
        # every parameter of the signature is described, none that is not there
        assert documented_parameters(doc) == signature_parameters(value), name


def test_the_section_reader_sees_a_missing_section():
    doc = "Summary.\n\nParameters\n----------\nx : int\n    A number.\n\nExamples\n--------\n"
    assert sections(doc) == {"Parameters", "Examples"}
    assert documented_parameters(doc) == {"x"}
    assert documented_parameters("S.\n\nParameters\n----------\na, b : float\n    mm.\n"
                                 "**kw\n    more.\n\nReturns\n-------\nint\n") == {"a", "b", "kw"}


@pytest.mark.parametrize("module_name", public_modules())
def test_the_examples_of_each_public_module_run(module_name, tmp_path, monkeypatch):
    # what "pytest --doctest-modules" runs for this module: every docstring's examples
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    module = importlib.import_module(module_name)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(module, module_name) if t.examples]
    for test in tests:
        runner.run(test, out=lambda text: None)
    results = runner.summarize(verbose=False)
    assert results.failed == 0, f"{module_name}: {results.failed} of {results.attempted} failed"
    names = {n for n, m in pystipple._EXPORTS.items() if f"pystipple.{m}" == module_name}
    ran = {t.name.rsplit(".", 1)[-1] for t in tests}
    # each public name's own examples ran here (Structure is StructureSpec's other name)
    assert {getattr(public_object(n), "__name__", n) for n in names} <= ran


def test_a_failing_example_is_reported():
    # the runner above really checks the output an example shows
    parser = doctest.DocTestParser()
    test = parser.get_doctest(">>> 1 + 1\n3\n", {}, "probe", None, 0)
    runner = doctest.DocTestRunner()
    runner.run(test, out=lambda text: None)
    assert runner.summarize(verbose=False).failed == 1


# -- the one call ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def ball_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("ball") / "ball.stl"
    trimesh.creation.icosphere(subdivisions=2).export(path)
    return path


def test_render_returns_what_the_command_line_writes(ball_file, tmp_path):
    from pystipple.cli import main

    cli_png = tmp_path / "cli.png"
    assert main(["render", str(ball_file), "-o", str(cli_png), "--size", "40", "24",
                 "--style", "color-stipple", "--lines", "silhouette", "--azimuth", "30"]) == 0
    api_png = tmp_path / "api.png"
    image = pystipple.render(ball_file, size=(40, 24), style="color-stipple",
                             lines="silhouette", azimuth=30, output=api_png)
    assert image.shape == (24, 40, 3) and image.dtype == np.uint8
    written = np.asarray(Image.open(api_png).convert("RGB"))
    assert np.array_equal(written, image)
    assert np.array_equal(np.asarray(Image.open(cli_png).convert("RGB")), image)
    # without a file: the same pixels
    assert np.array_equal(pystipple.render(ball_file, size=(40, 24), style="color-stipple",
                                           lines="silhouette", azimuth=30), image)


def test_render_takes_a_camera_a_view_lines_and_tone(ball_file):
    grey = {"style": "shade", "color": (0.3, 0.3, 0.3)}
    front = pystipple.render(ball_file, size=32, **grey)
    side = pystipple.render(ball_file, size=32, camera="left", **grey)
    assert front.shape == side.shape == (32, 32, 3)
    camera = pystipple.Camera(position=(0.0, 0.0, 12.0))  # far: a small ball
    far = pystipple.render(ball_file, size=32, camera=camera, **grey)
    covered = (far < 250).any(axis=2).sum()
    assert 0 < covered < (front < 250).any(axis=2).sum()
    outlined = pystipple.render(ball_file, size=32, style="shade",
                                lines=pystipple.Lines(width=3.0, color=(1.0, 0.0, 0.0)),
                                tone=pystipple.Tone(ao=0.5))
    red = (outlined[..., 0] > 200) & (outlined[..., 1] < 60)
    assert red.any()  # the red outline is there


@pytest.mark.parametrize("call, field", [
    (lambda p: pystipple.render(p, size=32, colour=(1, 0, 0)), "colour"),
    (lambda p: pystipple.render(p, size=0), "size"),
    (lambda p: pystipple.render(p, size=32, lines="hatch"), "lines"),
    (lambda p: pystipple.render(p, size=32, camera="sideways"), "camera"),
    (lambda p: pystipple.render(p, size=32, camera=pystipple.Camera(), zoom=2.0), "camera"),
])
def test_render_refuses_bad_options_in_one_line(ball_file, call, field):
    with pytest.raises(InputError) as caught:
        call(ball_file)
    assert caught.value.field == field and "\n" not in str(caught.value)
    if field == "colour":
        assert "did you mean 'color'" in str(caught.value)


def test_pystipple_render_is_also_the_render_package():
    import pystipple.render.camera

    assert pystipple.render.camera is pystipple.render.camera  # dotted names still resolve
    assert pystipple.render.Camera is pystipple.Camera
    assert "size" in inspect.signature(pystipple.render).parameters
    assert "Examples" in pystipple.render.__doc__


def test_the_dropped_write_png_is_back_with_a_warning(tmp_path):
    with pystipple.OffscreenWindow(24, 16) as window:
        renderer = pystipple.Renderer()
        renderer.add_actor(pystipple.Actor(trimesh.creation.icosphere(subdivisions=1)))
        renderer.reset_camera()
        image = window.render(renderer)
        with pytest.warns(MovedWarning, match=r"use pystipple\.write_image\(path, "):
            written = window.write_png(tmp_path / "frame.png")
        assert np.array_equal(np.asarray(Image.open(written).convert("RGB")), image[..., :3])
        with pytest.warns(MovedWarning), pytest.raises(InputError, match="writes PNG"):
            window.write_png(tmp_path / "frame.jpg")
    assert not (tmp_path / "frame.jpg").exists()
