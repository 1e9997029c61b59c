"""Labels turned on from a scene and the command line, and drawn into the outputs."""

import itertools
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


SVG = "{http://www.w3.org/2000/svg}"


def test_svg_labels_are_a_group_of_text_and_leader_lines(two_balls, tmp_path, capsys):
    import xml.etree.ElementTree as ET

    out = tmp_path / "l.svg"
    code, stdout, _ = render([scene(two_balls, a='label = "Ball <A> & co"'), "-o", out,
                              "--size", "160", "120", "--json"], capsys)
    assert code == 0
    placed = json.loads(stdout)["labels"]["placed"]
    root = ET.parse(out).getroot()
    group = root.find(f".//{SVG}g[@id='labels']")
    assert group is not None and root[-1] is group  # drawn over everything
    per_label = group.findall(f"{SVG}g")
    assert sorted(g.find(f"{SVG}text").text for g in per_label) == ["Ball <A> & co", "second"]
    for g, label in zip(per_label, placed):
        line = g.find(f"{SVG}line")
        ends = [float(line.get(k)) for k in ("x1", "y1", "x2", "y2")]
        assert np.allclose(ends, np.ravel(label["leader"]), atol=0.01)
    cairosvg = pytest.importorskip("cairosvg")  # the test extra: opened as a user would
    png = cairosvg.svg2png(url=str(out))
    assert Image.open(__import__("io").BytesIO(png)).size == (int(root.get("width")), 120)


@pytest.mark.skipif(__import__("shutil").which("pdftotext") is None,
                    reason="pdftotext missing: apt-get install poppler-utils")
def test_pdf_labels_are_text_pdftotext_finds(two_balls, tmp_path, capsys):
    import subprocess

    out = tmp_path / "l.pdf"
    code, stdout, _ = render([scene(two_balls, a='label = "Ball (A) \\\\ 1"'), "-o", out,
                              "--size", "160", "120", "--json", "--label-style", "numbers"],
                             capsys)
    assert code == 0
    text = subprocess.run(["pdftotext", "-layout", str(out), "-"], capture_output=True,
                          text=True, check=True).stdout
    assert "Ball (A) \\ 1" in text and "second" in text  # the key names them
    words = text.split()
    assert "1" in words and "2" in words  # the numbers at the leaders
    raster = subprocess.run(["pdftoppm", "-png", "-r", "72", str(out)], capture_output=True,
                            check=True).stdout
    image = np.asarray(Image.open(__import__("io").BytesIO(raster)).convert("L"))
    key = json.loads(stdout)["labels"]
    assert image.shape[1] == key["canvas"][0]  # 72 dpi: one point per pixel
    for label in key["placed"]:  # the leader's stroke reaches the anchor
        x, y = (int(v) for v in label["anchor"])
        assert image[y - 1:y + 2, x - 1:x + 2].min() < 100


def test_tiled_print_size_png_places_labels_once_in_points(two_balls, tmp_path, capsys):
    path = scene(two_balls)
    reports, images = [], []
    for tile in ("2048", "48"):  # one tile, then tiles cut through the label texts
        out = tmp_path / f"t{tile}.png"
        code, stdout, _ = render([path, "-o", out, "--print-size", "40x30mm", "--dpi", "150",
                                  "--tile", tile, "--json", "--label-size", "9pt"], capsys)
        assert code == 0
        reports.append(json.loads(stdout)["labels"])
        images.append(np.asarray(Image.open(out)))
    assert reports[0] == reports[1]
    assert reports[0]["font_px"] == round(9 * 150 / 72)
    # the texts are the same, whatever the tiles (the stipples may differ by a row where
    # tiles meet, labels or not)
    ink = np.zeros(images[0].shape[:2], dtype=bool)
    for label in reports[0]["placed"]:
        left, top, right, bottom = label["box"]
        ink[int(top) - 1:int(bottom) + 2, int(left) - 1:int(right) + 2] = True
    assert np.array_equal(images[0][ink], images[1][ink])
    assert (images[0][ink].min(axis=-1) < 100).sum() > 50
    # the default at print size is 8 pt; without one, 12 px
    _, stdout, _ = render([path, "-o", tmp_path / "d.png", "--print-size", "40x30mm", "--dpi",
                           "300", "--json"], capsys)
    assert json.loads(stdout)["labels"]["font_px"] == round(8 * 300 / 72)
    code, _, err = render([path, "-o", tmp_path / "e.png", "--size", "90", "--label-size",
                           "8pt"], capsys)
    assert code == 2 and "points needs a print size" in err


def test_labels_in_a_turn_follow_the_surface_keep_sides_and_fade(two_balls):
    from pystipple.analysis.animation import camera_path
    from pystipple.output.labels import draw_id_pass, sequence_labels
    from pystipple.render.labels.font import LabelFont
    from pystipple.render.labels.placement import boxes_overlap, crossings
    from pystipple.scene.pipeline import build_renderer

    renderer, _ = build_renderer(scene(two_balls))
    size = (120, 90)
    cameras = list(camera_path(renderer.camera, 24, 345.0))
    layouts = sequence_labels(renderer, cameras, size, LabelFont(10))
    assert len({layout.canvas for layout in layouts}) == 1  # one canvas for every frame
    sides, partial = {}, 0
    for camera, layout in zip(cameras, layouts):
        ids = draw_id_pass(renderer, size, camera)
        for label in layout.labels:  # on a visible pixel of its own structure
            assert ids.shows(label.actor, (label.anchor_px[0] - layout.offset, label.anchor_px[1]))
            sides.setdefault(label.name, []).append(label.side)
            partial += label.opacity < 1.0
        for a, b in itertools.combinations(layout.labels, 2):
            assert not boxes_overlap(a.box_px, b.box_px)
        assert crossings([label.leader for label in layout.labels]) == []
    assert all(sum(a != b for a, b in zip(s, s[1:])) <= 2 for s in sides.values())
    hidden = [k for k, layout in enumerate(layouts) if len(layout.labels) < 2]
    assert hidden and partial >= 2  # the small ball went behind, its label faded


def test_animate_draws_labels_on_one_widened_canvas(two_balls, tmp_path, capsys):
    out = tmp_path / "frames"
    code = main(["animate", str(scene(two_balls)), "-o", str(out), "--size", "96", "72",
                 "--frames", "4", "--rotate", "40", "--json", "--no-progress"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and sorted(report["labels"]["frames"][0]) == ["first", "second"]
    frames = sorted(out.glob("*.png"))
    assert len(frames) == 4
    for f in frames:
        image = np.asarray(Image.open(f))
        assert image.shape[:2] == (72, report["width"]) and report["width"] > 96
        left = image[:, :report["labels"]["widened_left"]]
        assert (left.min(axis=-1) < 100).sum() > 5  # a label's text in the left margin


def test_the_viewer_draws_tracked_labels_into_its_frames(two_balls, tmp_path):
    from pystipple.view.engine import ViewEngine, initial_state
    from pystipple.view.saving import view_table
    from pystipple.view.source import open_source

    source = open_source(scene(two_balls, top=""))  # labels off in the scene, on here
    engine = ViewEngine(source, 240, 96, labels=True)
    try:
        engine.executor.submit(engine.open).result()
        state = initial_state(source)
        frames = []
        for k in range(6):  # fades in over the first frames, then holds
            frames.append(engine.executor.submit(engine.draw, state, False).result()[0])
        layout_sides = dict(engine.labels._sides)
        assert set(layout_sides) == {0, 1}
        ink = [(f.min(axis=-1) < 60).sum() for f in frames]
        assert ink[0] < ink[-1] and ink[-2] == ink[-1]
        table = view_table(source, tmp_path / "v.toml", state, engine.renderer)
        assert table["labels"] is True
    finally:
        engine.shutdown()


def test_a_structure_seen_through_a_see_through_one_is_labelled_where_it_shows(tmp_path,
                                                                               capsys):
    trimesh.creation.icosphere(3, 1.0).export(tmp_path / "skin.stl")
    trimesh.creation.icosphere(3, 0.4).export(tmp_path / "inner.stl")  # inside the skin
    path = tmp_path / "nested.toml"
    body = ('labels = true\n[[structure]]\nname = "inner"\nmesh = "inner.stl"\n'
            'style = "shade"\nrole = "focus"\n[[structure]]\nname = "skin"\n'
            'mesh = "skin.stl"\nstyle = "shade"\nopacity = OPACITY\n')
    for opacity, shown in (("0.4", {"inner", "skin"}), ("1.0", {"skin"})):
        path.write_text(body.replace("OPACITY", opacity))
        code, stdout, _ = render([path, "-o", tmp_path / "n.png", "--size", "120", "--json"],
                                 capsys)
        labels = json.loads(stdout)["labels"]
        assert {p["name"] for p in labels["placed"]} == shown
        if "inner" in shown:  # its anchor lies within the inner ball's outline
            (x, y), = [p["anchor"] for p in labels["placed"] if p["name"] == "inner"]
            cx = labels["canvas"][0] / 2
            assert abs(x - cx) < 25 and abs(y - 60) < 25
        else:
            assert labels["left_out"] == {"inner": "not visible"}


def test_a_batch_case_with_labels_matches_render(two_balls, tmp_path, capsys):
    from pystipple.batch.tasks import render_case
    from pystipple.scene.options import RenderOptions

    path = scene(two_balls)
    done = render_case(str(path), RenderOptions(size=(120, 90), label_style="numbers"))
    assert done["status"] == "done", done
    batch = np.asarray(Image.open(__import__("io").BytesIO(done["png"])))
    render([path, "-o", tmp_path / "r.png", "--size", "120", "90", "--label-style", "numbers"],
           capsys)
    assert np.array_equal(batch, np.asarray(Image.open(tmp_path / "r.png")))


def test_live_labels_fade_out_where_they_were_when_they_leave(two_balls):
    from pystipple.analysis.animation import camera_path
    from pystipple.output.labels import LabelTrack, draw_id_pass
    from pystipple.render.labels.font import LabelFont
    from pystipple.scene.pipeline import build_renderer

    renderer, _ = build_renderer(scene(two_balls))
    track = LabelTrack(renderer, (160, 120), LabelFont(10))
    small, shown = [], []
    for camera in camera_path(renderer.camera, 24, 345.0):
        ids = draw_id_pass(renderer, (160, 120), camera)
        layout = track.live(ids, camera)
        small.append({a.actor: a for a in layout.labels}.get(1))
        shown.append("second" not in layout.left_out)  # placed (not hidden, not crowded out)
    k = next(i for i in range(1, len(small)) if small[i - 1] is not None
             and small[i - 1].opacity == 1.0 and not shown[i])
    fading = [s.opacity if s is not None else 0.0 for s in small[k:k + 4]]
    assert 0 < fading[0] < 1 and fading == sorted(fading, reverse=True) and fading[-1] == 0
    assert small[k].box_px == small[k - 1].box_px  # where it was


def test_the_viewers_browser_page_gets_the_labels_as_data(two_balls):
    from pystipple.view.engine import ViewEngine, initial_state
    from pystipple.view.source import open_source

    source = open_source(scene(two_balls, top=""))
    engine = ViewEngine(source, 240, 96, labels=True)
    try:
        engine.executor.submit(engine.open).result()
        data, _ = engine.executor.submit(engine.browser_data, initial_state(source)).result()
        assert sorted(label["text"] for label in data["labels"]) == ["first", "second"]
        assert all(len(label["position"]) == 3 for label in data["labels"])
        engine.renderer.labels = False
        data, _ = engine.executor.submit(engine.browser_data, initial_state(source)).result()
        assert data["labels"] == []
    finally:
        engine.shutdown()
