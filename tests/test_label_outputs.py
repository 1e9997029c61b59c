"""Labels turned on from a scene and the command line, and drawn into the outputs."""

import json
import textwrap

import numpy as np
import pytest
import trimesh
from PIL import Image

from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.scene import load_scene


@pytest.fixture(scope="module")
def two_balls(tmp_path_factory):
    folder = tmp_path_factory.mktemp("balls")
    trimesh.creation.icosphere(2, 1.0).export(folder / "a.stl")
    ball = trimesh.creation.icosphere(2, 0.6)
    ball.apply_translation((1.8, 0.0, 0.0))
    ball.export(folder / "b.stl")
    return folder


def scene(folder, top="labels = true", a="", b="", name="s.toml"):
    path = folder / name
    path.write_text(textwrap.dedent(f"""
        {top}
        [[structure]]
        name = "first"
        mesh = "a.stl"
        style = "shade"
        {a}
        [[structure]]
        name = "second"
        mesh = "b.stl"
        style = "shade"
        role = "focus"
        {b}
        """))
    return path


def render(args, capsys):
    code = main(["render", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_scene_keys_turn_labels_on_and_name_or_leave_out_structures(two_balls):
    s = load_scene(scene(two_balls, a='label = "Ball A"', b="label = false"))
    assert s.labels is True
    assert [x.label_text for x in s.structures] == ["Ball A", None]
    s = load_scene(scene(two_balls, top="", a='caption = "A"'))
    assert s.labels is False and [x.label_text for x in s.structures] == ["A", "second"]


@pytest.mark.parametrize("a,field,message", [
    ('label = ""', "label", "empty"),
    ('label = "x"\ncaption = "y"', "label", "once"),
    ("caption = 3", "caption", "expected a text or false"),
])
def test_bad_label_keys_name_the_field(two_balls, a, field, message):
    with pytest.raises(InputError) as err:
        load_scene(scene(two_balls, a=a))
    assert f"structure 'first': {field}: " in str(err.value) and message in str(err.value)


def test_label_false_on_a_label_id_selection_points_to_caption(tmp_path):
    path = tmp_path / "v.toml"
    path.write_text('[volumes.neck]\nsource = "phantom:neck"\n[[structure]]\nname = "t"\n'
                    'volume = "neck"\nlabel = false\n')
    with pytest.raises(InputError, match="caption = false"):
        load_scene(path)


def margin_ink(image, labels):
    """Dark pixels inside the label boxes (the text was drawn there)."""
    dark = image[..., :3].min(axis=-1) < 100
    return [int(dark[int(b[1]):int(np.ceil(b[3])), int(b[0]):int(np.ceil(b[2]))].sum())
            for b in (p["box"] for p in labels["placed"])]


def test_render_png_with_labels_from_the_scene(two_balls, tmp_path, capsys):
    out = tmp_path / "l.png"
    code, stdout, _ = render([scene(two_balls, a='label = "Ball A"'), "-o", out, "--size",
                              "160", "120", "--json"], capsys)
    assert code == 0
    report = json.loads(stdout)
    labels = report["labels"]
    assert sorted(p["text"] for p in labels["placed"]) == ["Ball A", "second"]
    image = np.asarray(Image.open(out))
    assert image.shape[:2] == (120, labels["canvas"][0]) == (report["height"], report["width"])
    assert all(ink > 5 for ink in margin_ink(image, labels))
    # --no-labels overrides the scene; the picture is then the size asked
    code, stdout, _ = render([scene(two_balls), "-o", out, "--size", "160", "120", "--json",
                              "--no-labels"], capsys)
    assert "labels" not in json.loads(stdout) and Image.open(out).size == (160, 120)


def test_render_a_mesh_with_numbers_and_a_key(two_balls, tmp_path, capsys):
    out = tmp_path / "n.png"
    code, stdout, err = render([two_balls / "a.stl", "-o", out, "--size", "64", "--labels",
                                "--label-style", "numbers"], capsys)
    assert code == 0 and "wider for the labels" in err
    image = np.asarray(Image.open(out))
    assert image.shape[1] > 64  # a full picture: the canvas was widened


def test_a_hidden_structure_is_left_out_and_the_json_says_so(two_balls, tmp_path, capsys):
    # seen from +x, the small ball in front hides nothing; seen along x from -x the big
    # one hides the small one behind it
    path = two_balls / "hidden.toml"
    path.write_text(textwrap.dedent("""
        labels = true
        [camera]
        view = "right"
        [[structure]]
        name = "front"
        mesh = "a.stl"
        style = "shade"
        [[structure]]
        name = "behind"
        mesh = "b.stl"
        style = "shade"
        """))
    for view in ("right", "left"):
        path.write_text(path.read_text().replace('"right"', f'"{view}"').replace(
            '"left"', f'"{view}"'))
        code, stdout, _ = render([path, "-o", tmp_path / "h.png", "--size", "96", "--json"],
                                 capsys)
        labels = json.loads(stdout)["labels"]
        shown = {p["name"] for p in labels["placed"]}
        assert shown | set(labels["left_out"]) == {"front", "behind"}
        if labels["left_out"]:
            assert set(labels["left_out"].values()) == {"not visible"}
            hidden_views = view
    assert hidden_views  # one of the two views hid the small ball
