"""The documentation names everything (checked on the pages generated from the code, which
.ci/docs builds; it checks the built site the same way) and its Python examples run."""

import argparse
import dataclasses
import re
import subprocess
import sys

import pytest

from conftest import REPO, subprocess_env

sys.path.insert(0, str(REPO / "docs" / "_ext"))
import pystipple_docs  # noqa: E402


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("generated")
    return "\n".join(p.read_text() for p in pystipple_docs.write_pages(folder))


def every_option():
    """(command, option) for every parser of the CLI, walked here, not by the docs code."""
    from pystipple.cli import build_parser

    found, pending = [], [("pystipple", build_parser())]
    while pending:
        words, parser = pending.pop()
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                pending += [(f"{words} {name}", p) for name, p in action.choices.items()]
            found += [(words, s) for s in action.option_strings if s not in ("-h", "--help")]
        found.append((words, None))
    return found


def test_every_command_and_option_is_in_the_cli_reference(generated):
    found = every_option()
    assert len({w for w, _ in found}) >= 10  # the sub-commands, scene init and the benches
    for words, option in found:
        assert f"`{words}`" in generated, words  # its heading
        if option is not None:  # in a code span: `--size PX`, `--fast-drag, --no-fast-drag`
            assert re.search(rf"`[^`\n]*(?<![\w-]){re.escape(option)}(?![\w-])[^`\n]*`",
                             generated), (words, option)


def test_every_scene_key_is_in_the_scene_reference(generated):
    from pystipple.render.lines import line_fields
    from pystipple.render.tone import Tone
    from pystipple.scene import loader

    keys = {k for name, v in vars(loader).items() if name.endswith("_KEYS") for k in v}
    keys |= {f.name for f in dataclasses.fields(Tone)} | {f.name for f in line_fields()}
    assert {"title", "camera", "structure", "crease_angle", "smooth_iterations", "ao"} <= keys
    for key in keys:
        assert f"| `{key}` |" in generated, key


def test_every_public_name_is_in_the_api_reference(generated):
    import pystipple

    for name in pystipple.__all__:
        assert f".. autoclass:: pystipple.{name}" in generated or (
            f".. autofunction:: pystipple.{name}" in generated), name


def test_the_check_finds_what_a_page_leaves_out(generated):
    assert pystipple_docs.missing(generated) == {"commands": [], "options": [], "scene": [],
                                                 "api": []}
    gaps = pystipple_docs.missing(generated.replace("--line-width", "").replace(
        "`smooth_iterations`", "").replace("pystipple.Renderer", ""))
    assert "pystipple render --line-width" in gaps["options"]
    assert any(g.endswith(": smooth_iterations") for g in gaps["scene"])
    assert gaps["api"] == ["Renderer"]


def python_blocks(page):
    return re.findall(r"```python\n(.*?)```", (REPO / "docs" / page).read_text(), re.S)


@pytest.mark.parametrize("page, block, picture", [("guide/library.md", 0, "kidney.png"),
                                                  ("getting-started.md", 0, "kidney.png")])
def test_the_library_examples_of_the_docs_run(tmp_path, page, block, picture):
    code = python_blocks(page)[block]
    assert "example_mesh" in code  # a mesh that ships, not one the reader lacks
    code = code.replace("512, 512", "96, 96").replace("size=400", "size=96")  # quick
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, env=subprocess_env(), timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    from PIL import Image

    with Image.open(tmp_path / picture) as image:
        assert image.size == (96, 96)
        assert min(image.convert("L").getextrema()) < 100  # something was drawn
