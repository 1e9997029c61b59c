"""``pystipple scene init`` and ``render SEGMENTATION``: starter scenes that render as written."""

import subprocess
import sys
import tomllib

import numpy as np
import pytest
from PIL import Image

from conftest import needs_liver, subprocess_env
from pystipple.cli import main
from pystipple.scene import load_scene

nibabel = pytest.importorskip("nibabel")
nrrd = pytest.importorskip("nrrd")

RED = (1.0, 0.0, 0.0)


def grid(shape):
    return np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1)


def ball(shape, centre, radius):
    return (np.linalg.norm(grid(shape) - np.asarray(centre), axis=-1) < radius).astype(np.uint8)


def mask_folder(tmp_path):
    folder = tmp_path / "segmentations"
    folder.mkdir()
    shape = (24, 24, 24)
    for name, mask in (("liver", ball(shape, (10, 12, 12), 8)),
                       ("liver_tumor", ball(shape, (9, 11, 12), 3)),
                       ("kidney_left", ball(shape, (20, 12, 8), 3)),
                       ("spleen", np.zeros(shape, np.uint8))):
        nibabel.save(nibabel.Nifti1Image(mask, np.diag([1.5, 1.5, 1.5, 1.0])),
                     str(folder / f"{name}.nii.gz"))
    return folder


def run(args, capsys):
    code = main([*map(str, args)])
    captured = capsys.readouterr()
    return code, captured.err


def test_help_explains_scene_init():
    out = subprocess.run([sys.executable, "-m", "pystipple", "scene", "init", "--help"],
                         capture_output=True, text=True, env=subprocess_env())
    assert out.returncode == 0
    for word in ("--ct", "--labels", "--output", "--force", "TotalSegmentator", ".seg.nrrd"):
        assert word in out.stdout


def test_mask_folder_scene_loads_and_renders(tmp_path, capsys):
    folder = mask_folder(tmp_path)
    ct = np.full((24, 24, 24), -1000.0, np.float32)
    ct[ball((24, 24, 24), (12, 12, 12), 10) > 0] = 40.0
    ct[:, :, 0:2] = 800.0                              # a bone slab
    nibabel.save(nibabel.Nifti1Image(ct, np.diag([1.5, 1.5, 1.5, 1.0])), str(tmp_path / "ct.nii.gz"))
    out = tmp_path / "scene.toml"
    code, err = run(["scene", "init", folder, "--ct", tmp_path / "ct.nii.gz", "-o", out], capsys)
    assert code == 0, err
    assert "skipped 1 empty mask: spleen" in err
    raw = tomllib.loads(out.read_text())
    assert raw["volumes"]["seg"]["source"] == "segmentations"      # relative to the scene
    assert raw["camera"]["view"] == "anterior"
    scene = load_scene(out)
    roles = {s.name: s.role for s in scene.structures}
    assert roles == {"kidney_left": "context", "liver": "context", "liver_tumor": "focus",
                     "bone (CT)": "context"}
    styles = {s.name: s.property.style for s in scene.structures}
    assert styles == {"liver_tumor": "shade", "liver": "color-stipple",
                      "kidney_left": "color-stipple", "bone (CT)": "stipple"}
    opacity = {s.name: s.property.opacity for s in scene.structures}
    assert opacity == {"liver_tumor": 1.0, "liver": 0.5, "kidney_left": 1.0, "bone (CT)": 1.0}
    for s in scene.structures:      # every structure outlined, toned and smoothed
        assert s.property.lines.silhouette and s.property.tone is not None, s.name
        assert s.filters["smooth"] == "taubin", s.name
    png = tmp_path / "scene.png"
    code, err = run(["render", out, "-o", png, "--size", "96"], capsys)
    assert code == 0, err
    image = np.asarray(Image.open(png).convert("RGB"))
    assert image.shape == (96, 96, 3) and (image < 128).any()


def test_existing_output_needs_force_and_name_says_toml(tmp_path, capsys):
    folder = mask_folder(tmp_path)
    out = tmp_path / "scene.toml"
    out.write_text("# mine\n")
    code, err = run(["scene", "init", folder, "-o", out], capsys)
    assert code == 2 and "exists; pass --force" in err and out.read_text() == "# mine\n"
    code, err = run(["scene", "init", folder, "-o", out, "--force"], capsys)
    assert code == 0 and "[[structure]]" in out.read_text()
    code, err = run(["scene", "init", folder, "-o", tmp_path / "scene.txt"], capsys)
    assert code == 2 and "ends in .toml" in err


def many_labels(tmp_path):
    """36 labels: 12 ribs a side, 7 vertebrae, a tumour and 4 others (TotalSegmentator names)."""
    names = ([f"rib_left_{n}" for n in range(1, 13)] + [f"rib_right_{n}" for n in range(1, 13)]
             + [f"vertebrae_C{n}" for n in range(1, 8)] + ["liver", "spleen", "aorta", "heart",
                                                           "lung_nodule"])
    data = np.zeros((len(names) * 3 + 2, 6, 6), np.uint8)
    for label in range(1, len(names) + 1):
        data[3 * label - 2:3 * label, 2:4, 2:4] = label
    nibabel.save(nibabel.Nifti1Image(data, np.eye(4)), str(tmp_path / "atlas.nii.gz"))
    (tmp_path / "atlas.txt").write_text("".join(f"{i} {n}\n" for i, n in enumerate(names, 1)))
    return names


def test_more_than_thirty_labels_are_grouped(tmp_path, capsys):
    names = many_labels(tmp_path)
    out = tmp_path / "atlas.toml"
    code, err = run(["scene", "init", tmp_path / "atlas.nii.gz", "--labels", tmp_path / "atlas.txt",
                     "-o", out], capsys)
    assert code == 0, err
    scene = load_scene(out)
    labels = {s.name: s.label for s in scene.structures}
    assert labels == {"lung_nodule": [36], "liver": [32], "spleen": [33], "heart": [35],
                      "arteries": [34], "rib cage": list(range(1, 25)),
                      "vertebrae": list(range(25, 32))}
    assert names[33] == "aorta"
    text = out.read_text()
    assert 'label = "rib_*"' in text and 'label = "vertebrae_*"' in text
    assert {s.name: s.role for s in scene.structures}["lung_nodule"] == "focus"
    styles = {s.name: s.property.style for s in scene.structures}
    assert styles == {"lung_nodule": "shade", "liver": "color-stipple", "spleen": "color-stipple",
                      "heart": "color-stipple", "arteries": "color-stipple",
                      "rib cage": "stipple", "vertebrae": "stipple"}


def test_label_map_without_names_gets_a_table_to_edit(tmp_path, capsys):
    data = np.zeros((10, 10, 10), np.uint8)
    data[1:4, 1:4, 1:4] = 2
    data[5:9, 5:9, 5:9] = 7
    nibabel.save(nibabel.Nifti1Image(data, np.eye(4)), str(tmp_path / "seg.nii.gz"))
    out = tmp_path / "s.toml"
    code, err = run(["scene", "init", tmp_path / "seg.nii.gz", "-o", out], capsys)
    assert code == 0, err
    scene = load_scene(out)
    assert [(s.name, s.label) for s in scene.structures] == [("label 2", [2]), ("label 7", [7])]
    colours = [s.property.color for s in scene.structures]
    assert colours[0] != colours[1]                     # a distinct palette


def slicer_marker(path, space="left-posterior-superior"):
    """A body with a red marker block at high index i (patient left in LPS, right in RAS)."""
    shape = (30, 20, 20)
    layers = np.zeros((2,) + shape, np.uint8)
    layers[0, 3:27, 4:16, 4:16] = 1
    layers[1, 22:27, 6:14, 6:14] = 1                    # overlaps the body
    header = {"space": space, "space origin": np.zeros(3),
              "space directions": np.vstack([np.full(3, np.nan), np.eye(3)]),
              "kinds": ["list", "domain", "domain", "domain"]}
    for n, (name, color, layer) in enumerate((("body", "0.7 0.7 0.7", 0),
                                              ("marker lesion", "1 0 0", 1))):
        header.update({f"Segment{n}_Name": name, f"Segment{n}_Color": color,
                       f"Segment{n}_Layer": str(layer), f"Segment{n}_LabelValue": "1"})
    nrrd.write(str(path), layers, header)


@pytest.mark.parametrize("space,side", [("left-posterior-superior", "right"),
                                        ("right-anterior-superior", "left")])
def test_render_seg_nrrd_directly_marker_side(tmp_path, capsys, space, side):
    """Seen from the front (radiological), the patient's left is on the image's right."""
    path = tmp_path / "marker.seg.nrrd"
    slicer_marker(path, space)
    png = tmp_path / "m.png"
    code, err = run(["render", path, "-o", png, "--size", "128"], capsys)
    assert code == 0, err
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    red = (image[..., 0] - image[..., 1] > 60) & (image[..., 0] - image[..., 2] > 60)
    columns = np.nonzero(red)[1]
    assert columns.size > 50
    assert (columns.mean() > 64) == (side == "right")


@pytest.mark.parametrize("setup,message", [
    ("empty_folder", "the folder holds neither NIfTI masks"),
    ("plain_seg_nrrd", "no Segment0_* fields"),
    ("bad_table", "not a label table of a known format"),
])
def test_errors_a_new_user_meets(tmp_path, capsys, setup, message):
    args = []
    if setup == "empty_folder":
        (tmp_path / "empty").mkdir()
        args = [tmp_path / "empty"]
    elif setup == "plain_seg_nrrd":
        nrrd.write(str(tmp_path / "x.seg.nrrd"), np.ones((4, 4, 4), np.uint8),
                   {"space": "left-posterior-superior", "space directions": np.eye(3)})
        args = [tmp_path / "x.seg.nrrd"]
    else:
        mask_folder(tmp_path)
        (tmp_path / "t.txt").write_text("liver: 1\nspleen: 2\n")
        args = [tmp_path / "segmentations", "--labels", tmp_path / "t.txt"]
    out = tmp_path / "s.toml"
    code, err = run(["scene", "init", *args, "-o", out], capsys)
    assert code == 2 and message in err and not out.exists()
    assert len(err.strip().splitlines()) == 1
    code, err = run(["render", args[0], "-o", tmp_path / "x.png", "--size", "32"], capsys) \
        if setup != "bad_table" else (2, message)
    assert code == 2 and message in err


def test_render_label_map_with_its_table_beside_it(tmp_path, capsys):
    """``atlas.nii.gz`` with ``atlas.txt`` (an 'id name' list) renders straight away."""
    from pystipple.scene.starter import starter_scene

    many_labels(tmp_path)
    text, count = starter_scene(tmp_path / "atlas.nii.gz", tmp_path / "x.toml")
    assert count == 7 and 'label = "rib_*"' in text and "label 1" not in text
    png = tmp_path / "atlas.png"
    code, err = run(["render", tmp_path / "atlas.nii.gz", "-o", png, "--size", "64"], capsys)
    assert code == 0, err
    assert (np.asarray(Image.open(png).convert("L")) < 128).any()


@needs_liver
def test_liver_labels_as_a_slicer_segmentation_render_with_the_tumour_in_focus(tmp_path, capsys):
    """The project's liver CT labels saved as Slicer would (LPS .seg.nrrd): read back on the
    same grid, and the starter scene shades the tumour inside a see-through liver."""
    from pystipple.volumes.nrrd_files import read_seg_nrrd
    from pystipple.volumes.readers import read_liver_labels

    labels = read_liver_labels()
    m = labels.index_to_world()
    header = {"space": "left-posterior-superior", "space directions": m[:3, :3].T,
              "space origin": m[:3, 3]}
    for n, (name, color) in enumerate((("liver", "0.86 0.55 0.45"), ("tumour", "0.9 0.1 0.1"))):
        header.update({f"Segment{n}_Name": name, f"Segment{n}_Color": color,
                       f"Segment{n}_LabelValue": str(n + 1), f"Segment{n}_Layer": "0"})
    path = tmp_path / "liver.seg.nrrd"
    nrrd.write(str(path), labels.data.astype(np.uint8), header)
    volume = read_seg_nrrd(path)
    np.testing.assert_allclose(volume.index_to_world(), m, atol=1e-12)
    assert np.array_equal(volume.data, labels.data)
    out = tmp_path / "liver.toml"
    assert run(["scene", "init", path, "-o", out], capsys)[0] == 0
    scene = load_scene(out)
    assert {s.name: (s.role, s.property.style, s.property.opacity) for s in scene.structures} == {
        "liver": ("context", "color-stipple", 0.5), "tumour": ("focus", "shade", 1.0)}
    png = tmp_path / "liver.png"
    # the picture is checked for the focus only: tone and lines are checked elsewhere
    code, err = run(["render", out, "-o", png, "--size", "96", "--tone", "none", "--lines",
                     "none"], capsys)
    assert code == 0, err
    image = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert ((image[..., 0] - image[..., 1] > 60) & (image[..., 0] - image[..., 2] > 60)).any()


# -- the first picture: outlines, tone, colour, the whole segmentation in frame --------
TS_MASKS = {  # TotalSegmentator names; index boxes or balls in a 40^3 grid at 4 mm
    "liver": ("ball", (14, 18, 24), 9), "liver_tumor": ("ball", (12, 14, 24), 3),
    "spleen": ("ball", (30, 22, 24), 5), "kidney_left": ("ball", (28, 28, 16), 4),
    "aorta": ("box", (19, 21), (22, 26), (6, 34)),
    "vertebrae_L1": ("box", (16, 24), (28, 34), (14, 19)),
    "rib_left_3": ("box", (22, 36), (8, 11), (30, 32)),
    "iliopsoas_left": ("box", (23, 27), (26, 30), (2, 14)),
}


def totalsegmentator_folder(tmp_path):
    folder = tmp_path / "segmentations"
    folder.mkdir()
    shape = (40, 40, 40)
    for name, (kind, *args) in TS_MASKS.items():
        if kind == "ball":
            mask = ball(shape, *args)
        else:
            mask = np.zeros(shape, np.uint8)
            mask[tuple(slice(a, b) for a, b in args)] = 1
        # RAS affine with negative x and y steps: index i to the patient's left, j back
        nibabel.save(nibabel.Nifti1Image(mask, np.diag([-4.0, -4.0, 4.0, 1.0])),
                     str(folder / f"{name}.nii.gz"))
    return folder


def saturation(image):
    """Per pixel (max - min) / max of R, G, B, and which pixels are drawn (not paper)."""
    rgb = image[..., :3].astype(np.float64)
    high, low = rgb.max(axis=-1), rgb.min(axis=-1)
    return np.where(high > 0, (high - low) / np.maximum(high, 1), 0.0), low < 245


def test_rendered_segmentation_json_has_lines_and_tone_for_every_structure_and_colour(
        tmp_path, capsys):
    import json

    folder = totalsegmentator_folder(tmp_path)
    png = tmp_path / "seg.png"
    code = main(["render", str(folder), "-o", str(png), "--size", "192", "--json",
                 "--no-progress"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    report = json.loads(captured.out)
    names = [a["actor"] for a in report["actors"]]
    assert sorted(names) == sorted(["liver", "liver_tumor", "spleen", "kidney_left", "aorta",
                                    "vertebrae_L1", "rib_left_3", "iliopsoas_left"])
    for name in names:
        lines, tone = report["line_settings"][name], report["tone_settings"][name]
        assert lines is not None and "silhouette" in lines["kinds"], name
        assert tone is not None and tone["terms"], name
    drawn_lines = {a["actor"]: a["lines"]["silhouette"] for a in report["actors"]}
    assert all(count > 0 for count in drawn_lines.values()), drawn_lines
    styles = {a["actor"]: a["style"] for a in report["actors"]}
    assert styles == {"liver_tumor": "shade", "liver": "color-stipple", "spleen": "color-stipple",
                      "kidney_left": "color-stipple", "aorta": "color-stipple",
                      "vertebrae_L1": "stipple", "rib_left_3": "stipple",
                      "iliopsoas_left": "color-stipple"}
    assert report["tone_settings"]["liver_tumor"]["terms"] == ["ao", "curvature"]
    image = np.asarray(Image.open(png).convert("RGB"))
    sat, drawn = saturation(image)
    colourful = drawn & (sat > 0.3)
    assert colourful.sum() > 0.4 * drawn.sum(), (colourful.sum(), drawn.sum())
    # the aorta in red: a red run in the middle columns, below the tumour's rows
    r, g, b = (image[..., k].astype(int) for k in range(3))
    red = (r > 150) & (r - g > 80) & (r - b > 80)
    assert red[:, 80:112].sum() > 100


def test_the_picture_keeps_the_whole_segmentation_in_frame_and_fills_it(tmp_path, capsys):
    """Seen from the front; the drawing reaches within a few per cent of the frame on its
    long side and touches no edge."""
    folder = totalsegmentator_folder(tmp_path)
    out = tmp_path / "scene.toml"
    assert run(["scene", "init", folder, "-o", out], capsys)[0] == 0
    raw = tomllib.loads(out.read_text())
    assert raw["camera"]["view"] == "anterior" and raw["camera"]["zoom"] > 1.0
    png = tmp_path / "scene.png"
    code, err = run(["render", out, "-o", png, "--size", "160"], capsys)
    assert code == 0, err
    _, drawn = saturation(np.asarray(Image.open(png).convert("RGB")))
    rows, cols = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
    assert rows[0] > 0 and cols[0] > 0 and rows[-1] < 159 and cols[-1] < 159
    assert max(rows[-1] - rows[0], cols[-1] - cols[0]) + 1 > 0.85 * 160


def test_written_scene_says_what_to_change_for_every_structure(tmp_path, capsys):
    folder = totalsegmentator_folder(tmp_path)
    out = tmp_path / "scene.toml"
    assert run(["scene", "init", folder, "-o", out], capsys)[0] == 0
    text = out.read_text()
    head, *blocks = text.split("[[structure]]")
    for key in ("style (", "opacity (", "lines (", "tone (", "visible = false", "filters ("):
        assert key in head                              # the legend names every key
    assert "# the segmentation fills the frame" in head
    for block in blocks:
        assert "lines = { silhouette = true" in block and "tone = { " in block
    assert "# -- focus" in text and "# -- organs" in text and "# -- bones" in text
    assert "# shows the focus; 1 = opaque" in text    # the see-through liver
    # edited as the comments say, it still loads
    edited = text.replace('tone = { ao = 0.4, depth = 0.4 }', "tone = false", 1)
    edited = edited.replace("lines = { silhouette = true, width = 1.5 }", "lines = false", 1)
    out.write_text(edited)
    scene = load_scene(out)
    assert sum(s.property.tone is None for s in scene.structures) == 1
    assert sum(s.property.lines is None for s in scene.structures) == 1


def test_starter_strings_with_control_characters_stay_valid_toml():
    import tomllib

    from pystipple.scene.starter import _toml

    for text in ("x\x7fy", "tab\there", "new\nline", 'quote " and \\', "ümlaut"):
        assert tomllib.loads(f"a = {_toml(text)}")["a"] == text
