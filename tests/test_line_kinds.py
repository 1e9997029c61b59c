"""A line kind is a registration: a toy kind, defined here and nowhere else, is known to the
command line, scene files, saving, the figure's data and the line pass."""

import ast
import functools
import json
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from pystipple.render.lines import (LineField, LineKind, Lines, line_kind_names,
                                    register_line_kind, unregister_line_kind)

PACKAGE = Path(__file__).resolve().parents[1] / "pystipple"
TOY = "ridge"  # the toy kind and its field: a name no file of the package uses


def ridges(features, lines, view, shortest, step):
    """The toy kind's computation: the mesh's edges sharper than 20 degrees."""
    return features.creases(20.0)


@pytest.fixture
def toy_kind():
    kind = register_line_kind(LineKind(TOY, LineField(TOY, "bool", False), ridges,
                                       "edges sharper than 20 degrees", view_dependent=False))
    yield kind
    unregister_line_kind(TOY)


@pytest.fixture
def box_file(tmp_path):
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=(2.0, 3.0, 4.0)).export(path)
    return path


def test_the_toy_kind_is_a_field_of_lines(toy_kind):
    lines = Lines(ridge=True, silhouette=False)
    assert lines.kinds == (TOY,) and lines.value(TOY) is True
    assert Lines.from_kinds([TOY, "silhouette"]).kinds == ("silhouette", TOY)
    assert Lines().value(TOY) is False
    with pytest.raises(Exception, match="true or false"):
        Lines(ridge="yes")


def test_the_toy_kind_round_trips_through_save_and_load(toy_kind, box_file, tmp_path):
    from pystipple.scene.loader import load_scene
    from pystipple.scene.writer import scene_text
    from pystipple.view.saving import lines_table, write_new_file

    lines = Lines(ridge=True, silhouette=False, width=2.0)
    table = {"structure": [{"name": "box", "mesh": str(box_file),
                            "lines": lines_table(lines)}]}
    saved = write_new_file(tmp_path / "saved.toml", scene_text(table, "toy kind"))
    assert re.search(r"\bridge = true\b", saved.read_text())
    loaded = load_scene(saved).structures[0].property.lines
    assert loaded == lines and loaded.kinds == (TOY,)


def test_the_command_line_and_the_figure_know_the_toy_kind(toy_kind, box_file, tmp_path,
                                                          capsys):
    from pystipple.cli import main

    out = tmp_path / "box.png"
    assert main(["render", str(box_file), "-o", str(out), "--size", "48", "--lines",
                 f"{TOY},silhouette", "--json", "--azimuth", "30", "--elevation", "20"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["line_settings"]["box"]["kinds"] == ["silhouette", TOY]
    assert report["actors"][0]["lines"][TOY] == 12  # a box's 12 edges, drawn by the pass
    with pytest.raises(SystemExit):
        main(["render", "--help"])
    assert f"{TOY} (edges sharper than 20 degrees)" in " ".join(capsys.readouterr().out.split())

    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer
    from pystipple.web.scene_data import figure_data

    renderer, _ = build_renderer(str(box_file), RenderOptions(lines=(TOY,), progress=False))
    data, _ = figure_data(renderer, 48, 48)  # the page's data and its packed geometry
    assert json.dumps(data).count(f'"{TOY}": true') == 1


@functools.lru_cache(maxsize=None)
def code_names(path):
    """The words a module's code uses (names, attributes, keywords, words of its strings),
    docstrings left out: what it would have to say to list a kind by hand."""
    tree = ast.parse(path.read_text())
    docs = {id(node.body[0].value) for node in ast.walk(tree)
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and node.body and isinstance(node.body[0], ast.Expr)
            and isinstance(node.body[0].value, ast.Constant)}
    words = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            words |= set(re.findall(r"[A-Za-z_]+", node.value))
        elif isinstance(node, ast.Name):
            words.add(node.id)
        elif isinstance(node, ast.Attribute):
            words.add(node.attr)
        elif isinstance(node, ast.keyword) and node.arg:
            words.add(node.arg)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.arg)):
            words.add(getattr(node, "name", None) or node.arg)
    return words


def files_naming(word):
    return sorted(p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py")
                  if word in code_names(p))


def test_a_kind_needs_its_computation_its_registration_and_its_test():
    # the toy kind works (above) while no package file names it: its computation and its
    # registration are in this test file, so it touches one file
    assert files_naming(TOY) == []
    assert files_naming("ridges") == []
    # the last kind added, suggestive contours: its computation, its registration
    assert files_naming("suggestive") == ["geometry/feature_lines.py", "render/lines.py"]
    # the check sees a hand-kept list: the one the saver kept before it read the model
    probe = PACKAGE.parent / "tests" / "test_line_kinds.py"
    assert "suggestive" in code_names(probe) and "ridges" in code_names(probe)
    assert "suggestive" in line_kind_names()


def test_the_registry_refuses_a_second_kind_of_one_name(toy_kind):
    with pytest.raises(ValueError, match="exists"):
        register_line_kind(LineKind(TOY, LineField("other", "bool", False), ridges, "again"))
    with pytest.raises(ValueError, match="exists"):  # a field name taken by a setting
        register_line_kind(LineKind("wide", LineField("width", "bool", False), ridges, "no"))
    assert np.isfinite(Lines(width=2.0).width)
