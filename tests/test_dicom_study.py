"""DICOM study folders: a CT series with an RT structure set and a SEG beside it.  What is
drawn is chosen by modality and said on one line; --series chooses another; the CT gives
the skin as context.  Also --spacing for inputs that store no voxel size (MRC)."""

import numpy as np
import pytest

from dicom_helpers import small_study, write_rtstruct, write_seg

pytest.importorskip("rt_utils")
pytest.importorskip("highdicom")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mixed")
    _, masks = small_study(folder)
    rois = {k: v for k, v in masks.items() if k != "Body"}  # no EXTERNAL: the CT's skin
    write_rtstruct(folder, folder / "RS.dcm", rois, types={"GTV": "GTV"})
    seg = write_seg(folder, folder / "SEG.dcm", {"Kidney": masks["Kidney"]})
    return folder, str(seg.SeriesInstanceUID)


def test_render_chooses_by_modality_and_says_what_it_skipped(study, tmp_path, capsys):
    from pystipple.cli import main

    folder, seg_uid = study
    out = tmp_path / "out.png"
    assert main(["render", str(folder), "-o", str(out), "--size", "48", "--no-progress"]) == 0
    assert out.is_file()
    notes = [ln for ln in capsys.readouterr().err.splitlines() if "note:" in ln]
    assert len(notes) == 1  # said once, though the volume is read for the scene and the build
    assert "drawing RTSTRUCT RS.dcm" in notes[0] and f"SEG SEG.dcm (series {seg_uid})" in notes[0]
    assert "CT series" in notes[0] and "--series UID draws another" in notes[0]


def test_series_chooses_the_seg_and_the_ct_gives_the_skin(study, tmp_path):
    from pystipple.cli import main
    from pystipple.scene.build import build_scene
    from pystipple.scene.loader import load_scene

    folder, seg_uid = study
    scene_path = tmp_path / "s.toml"
    assert main(["scene", "init", str(folder), "--series", seg_uid, "-o", str(scene_path)]) == 0
    scene = load_scene(scene_path)
    assert [s.name for s in scene.structures] == ["Kidney", "skin (CT)"]
    skin = scene.structures[1]
    assert skin.threshold == -300 and skin.property.opacity < 0.5
    built = {b.name: b.mesh for b in build_scene(scene, progress=False).built}
    low, high = built["skin (CT)"].bounds
    assert high[0] - low[0] == pytest.approx(27, abs=2.5)  # the body's 28-voxel diameter
    assert np.all(built["Kidney"].bounds[0] > low) and np.all(built["Kidney"].bounds[1] < high)


def test_an_unknown_series_names_those_there(study, capsys):
    from pystipple.cli import main

    folder, _ = study
    assert main(["scene", "init", str(folder), "--series", "1.2.3", "-o", "x.toml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "SeriesInstanceUID: no series '1.2.3' in the folder" in err[0]


def test_spacing_for_an_mrc_label_map(tmp_path, capsys):
    mrcfile = pytest.importorskip("mrcfile")
    from pystipple.cli import main

    data = np.zeros((12, 14, 16), np.int8)
    data[3:9, 4:10, 5:11] = 1
    with mrcfile.new(str(tmp_path / "lab.mrc")) as m:
        m.set_data(data)
        m.voxel_size = 0.0
    scene_path = tmp_path / "s.toml"
    assert main(["scene", "init", str(tmp_path / "lab.mrc"), "-o", str(scene_path)]) == 2
    assert "give a spacing in mm (--spacing" in capsys.readouterr().err
    assert main(["scene", "init", str(tmp_path / "lab.mrc"), "--spacing", "0.5", "0.5", "2",
                 "-o", str(scene_path)]) == 0
    assert "spacing = [0.5, 0.5, 2]" in scene_path.read_text()
    out = tmp_path / "lab.png"
    assert main(["render", str(tmp_path / "lab.mrc"), "--spacing", "0.8", "-o", str(out),
                 "--size", "32", "--no-progress"]) == 0 and out.is_file()


def test_scene_init_help_lists_mrc_and_dicom():
    from pystipple.cli import build_parser

    parser = build_parser()
    text = parser._subparsers._group_actions[0].choices["scene"]._subparsers._group_actions[
        0].choices["init"].format_help()
    assert ".mrc" in text and "--spacing" in text and "RT structure set" in text
