"""Lines through the scene file, the command line and --json."""

import json

import pytest
import trimesh

from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.render.lines import Lines
from pystipple.scene import load_scene

from conftest import SCENES

def test_scene_lines_table(cube_scene):
    spec = load_scene(cube_scene('lines = { crease_angle = 40, width = 2, color = [1, 0, 0], '
                                 'suggestive = true }')).structures[0]
    assert spec.property.lines == Lines(silhouette=True, crease_angle=40.0, suggestive=True,
                                        width=2.0, color=(1.0, 0.0, 0.0))
    assert load_scene(cube_scene("lines = true")).structures[0].property.lines == Lines()
    assert load_scene(cube_scene("")).structures[0].property.lines is None


@pytest.mark.parametrize("extra, field, words", [
    ("lines = { width = 0 }", "lines.width", "must lie in"),
    ("lines = { crease_angle = 200 }", "lines.crease_angle", "must lie in"),
    ("lines = { colour = [0, 0, 0] }", "lines.colour", "unknown key"),
    ("lines = { silhouette = 1 }", "lines.silhouette", "true or false"),
    ("lines = 3", "lines", "expected a table"),
])
def test_scene_line_errors_name_the_field(cube_scene, extra, field, words):
    with pytest.raises(InputError) as err:
        load_scene(cube_scene(extra))
    assert err.value.field == field and words in str(err.value)
    assert "structure 'cube'" in str(err.value)


def test_shipped_scenes_outline_their_stippled_context():
    for name in ("neck", "liver", "kidney", "head"):
        scene = load_scene(SCENES / f"{name}.toml")
        lined = [s.name for s in scene.structures if s.property.lines is not None]
        assert lined, name
    liver = {s.name: s.property for s in load_scene(SCENES / "liver.toml").structures}
    assert liver["tumour"].lines.through and liver["liver"].translucent
    assert not liver["bone"].lines.through  # context lines stay under the liver


def test_cli_lines_and_json(tmp_path, capsys):
    mesh = tmp_path / "cube.stl"
    trimesh.creation.box().export(mesh)
    out = tmp_path / "cube.png"
    code = main(["render", str(mesh), "-o", str(out), "--size", "64", "--lines",
                 "silhouette,crease", "--crease-angle", "45", "--line-width", "2",
                 "--line-color", "0,0,1", "--json", "--azimuth", "30", "--elevation", "20"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and out.is_file()
    assert report["line_settings"]["cube"] == {"kinds": ["silhouette", "crease"],
                                               "crease_angle": 45.0, "width": 2.0,
                                               "color": [0.0, 0.0, 1.0], "min_length": 12.0,
                                               "through": False}
    assert report["actors"][0]["lines"]["crease"] == 12
    code = main(["render", str(mesh), "-o", str(out), "--size", "64", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert report["line_settings"]["cube"] is None and "lines" not in report["actors"][0]


def test_cli_line_option_errors(tmp_path, capsys):
    mesh = tmp_path / "cube.stl"
    trimesh.creation.box().export(mesh)
    with pytest.raises(SystemExit):
        main(["render", str(mesh), "-o", str(tmp_path / "x.png"), "--lines", "outline"])
    assert "silhouette, crease, suggestive" in capsys.readouterr().err
    code = main(["render", str(mesh), "-o", str(tmp_path / "x.png"), "--line-width", "2"])
    assert code != 0 and "--line-width" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_help_and_animate_know_the_line_options(capsys):
    for command in ("render", "animate"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = capsys.readouterr().out
        for option in ("--lines", "--crease-angle", "--line-width", "--line-color"):
            assert option in text, (command, option)
