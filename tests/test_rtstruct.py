"""DICOM RT structure sets in: rt-utils writes them on a pydicom CT series; pystipple fills
their closed contours on that series' grid (or on one inferred from the contours), keeps
overlapping ROIs apart and gives each ROI its name, colour and role."""

import shutil

import numpy as np
import pytest

from dicom_helpers import grid_points, mask_of, small_study, write_rtstruct

pytest.importorskip("pydicom")
pytest.importorskip("rt_utils")

COLORS = {"GTV": [255, 0, 0], "PTV": [255, 210, 210], "Kidney": [0, 128, 255]}
TYPES = {"GTV": "GTV", "PTV": "PTV", "Body": "EXTERNAL", "Kidney": "ORGAN", "Ring": "AVOIDANCE"}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    hu, masks = small_study(folder)
    c, r, k = np.moveaxis(grid_points(masks["GTV"].shape), -1, 0)
    masks["PTV"] = (c - 16) ** 2 + (r - 16) ** 2 + ((k - 7) * 2) ** 2 < 9 ** 2  # around the GTV
    write_rtstruct(folder, folder / "RS.dcm", masks, COLORS, TYPES)
    return folder, masks


def test_contours_fill_back_to_the_masks_rt_utils_wrote(study):
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, masks = study
    volume = read_rtstruct(folder / "RS.dcm", progress=False)
    assert volume.shape == masks["Body"].shape
    assert np.allclose(volume.origin, (-20, -18, 100))  # slice 0 of the CT
    for number, name in volume.labels.items():
        got = mask_of(volume, number)
        assert np.array_equal(got, masks[name]), name  # traced pixel centres read back exactly
    # the ring keeps its hole (even-odd nesting) and the GTV stays apart from the body around it
    ring = mask_of(volume, next(n for n, v in volume.labels.items() if v == "Ring"))
    assert not ring[16, 16, 3] and ring[16 + 7, 16, 3]
    gtv = mask_of(volume, next(n for n, v in volume.labels.items() if v == "GTV"))
    body = mask_of(volume, next(n for n, v in volume.labels.items() if v == "Body"))
    assert gtv[16, 16, 7] and body[16, 16, 7]


def test_names_colours_and_roles_from_the_structure_set(study):
    from pystipple.volumes.rtstruct import rtstruct_labels

    folder, _ = study
    table = {info.name: info for info in rtstruct_labels(folder / "RS.dcm").values()}
    assert set(table) == {"GTV", "PTV", "Kidney", "Ring", "Body"}
    assert table["GTV"].color == (1.0, 0.0, 0.0) and table["GTV"].role == "focus"
    assert table["Kidney"].color == pytest.approx((0.0, 128 / 255, 1.0), abs=1e-3)
    assert table["Kidney"].role is None and table["Body"].system == "body"  # the name decides


def test_without_the_series_the_grid_comes_from_the_contours(study, tmp_path):
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, masks = study
    shutil.copy(folder / "RS.dcm", tmp_path / "RS.dcm")
    volume = read_rtstruct(tmp_path / "RS.dcm", progress=False)
    assert volume.spacing[2] == pytest.approx(2.0)  # the slice positions' step
    assert volume.spacing[0] == pytest.approx(1.0)  # the contour points' step
    for number, name in volume.labels.items():
        mm3 = np.count_nonzero(mask_of(volume, number)) * np.prod(volume.spacing)
        assert mm3 == pytest.approx(np.count_nonzero(masks[name]) * 2.0, rel=0.02), name
    finer = read_rtstruct(tmp_path / "RS.dcm", spacing=(0.5,), progress=False)
    assert finer.spacing[:2] == pytest.approx((0.5, 0.5))


def test_render_takes_the_structure_set_file_and_its_folder(study, tmp_path, capsys):
    from PIL import Image

    from pystipple.cli import main

    folder, _ = study
    for source, out in ((folder / "RS.dcm", tmp_path / "file.png"), (folder, tmp_path / "dir.png")):
        assert main(["render", str(source), "-o", str(out), "--size", "64", "--no-progress"]) == 0
        image = np.asarray(Image.open(out).convert("RGB")).astype(int)
        red = image[..., 0] - np.maximum(image[..., 1], image[..., 2]) > 60
        assert np.count_nonzero(red) > 50  # the GTV in its ROIDisplayColor, through the PTV
    err = capsys.readouterr().err
    assert "drawing RTSTRUCT RS.dcm" in err and "CT series" in err


def test_point_and_open_contours_are_skipped_with_a_line_each(study, tmp_path, capsys):
    from dicom_helpers import add_roi
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, _ = study
    path = tmp_path / "study"
    shutil.copytree(folder, path)
    add_roi(path / "RS.dcm", "Iso", "POINT", [[(0.0, 0.0, 114.0)]], "ISOCENTER")
    add_roi(path / "RS.dcm", "Wire", "OPEN_PLANAR", [[(0, 0, 114.0), (5, 0, 114.0), (5, 5, 114.0)]])
    volume = read_rtstruct(path / "RS.dcm", progress=False)
    assert sorted(volume.labels.values()) == ["Body", "GTV", "Kidney", "PTV", "Ring"]
    lines = [ln for ln in capsys.readouterr().err.splitlines() if "skipped ROI" in ln]
    assert len(lines) == 2 and "'Iso': POINT" in lines[0] and "'Wire': OPEN_PLANAR" in lines[1]


def test_oblique_planes_fill_in_their_own_plane_or_are_refused_on_a_series(study, tmp_path):
    from dicom_helpers import edit_contours, rotation
    from pystipple.errors import InputError
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, masks = study
    turn, pivot = rotation((1.0, 0.4, 0.0), 30.0), np.array([0.0, 0.0, 114.0])
    edit_contours(folder / "RS.dcm", lambda p: (p - pivot) @ turn.T + pivot,
                  out=tmp_path / "RS.dcm")
    volume = read_rtstruct(tmp_path / "RS.dcm", progress=False)  # no series: its own plane
    assert np.allclose(volume.direction[:, 2], turn[:, 2], atol=1e-6)
    for number, name in volume.labels.items():
        mm3 = np.count_nonzero(mask_of(volume, number)) * np.prod(volume.spacing)
        assert mm3 == pytest.approx(np.count_nonzero(masks[name]) * 2.0, rel=0.05), name
    beside = tmp_path / "with-series"
    shutil.copytree(folder, beside)
    shutil.copy(tmp_path / "RS.dcm", beside / "RS.dcm")
    with pytest.raises(InputError, match=r"RS.dcm: ROIContourSequence\[0\]\.ContourSequence\[\d+\]"
                                         r"\.ContourData: ROI '\w+': the contour does not lie in a "
                                         r"slice plane"):
        read_rtstruct(beside / "RS.dcm", progress=False)


def test_scene_init_gives_targets_the_focus_and_the_external_the_skin(study, tmp_path):
    from pystipple.scene.loader import load_scene
    from pystipple.scene.starter import write_starter_scene

    folder, _ = study
    write_starter_scene(folder / "RS.dcm", tmp_path / "s.toml")
    scene = load_scene(tmp_path / "s.toml")
    roles = {s.name: s.role for s in scene.structures}
    looks = {s.name: s.property for s in scene.structures}
    assert roles["GTV"] == "focus" and looks["GTV"].style == "shade"
    assert tuple(looks["GTV"].color) == (1.0, 0.0, 0.0) and looks["GTV"].opacity == 1.0
    assert roles["PTV"] == "focus" and looks["PTV"].opacity == 0.5  # the GTV shows through
    assert roles["Body"] == "context" and looks["Body"].opacity < 0.5  # a faint hull
    assert roles["Kidney"] == "context" and looks["Kidney"].style == "color-stipple"


def test_the_contour_image_sequence_picks_the_series_among_those_of_its_frame(study, tmp_path):
    import pydicom

    from dicom_helpers import write_ct
    from pystipple.errors import InputError
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, masks = study
    case = tmp_path / "two"
    shutil.copytree(folder, case)
    ds = pydicom.dcmread(str(case / "RS.dcm"))
    frame = str(ds.ReferencedFrameOfReferenceSequence[0].FrameOfReferenceUID)
    for f in ds.ReferencedFrameOfReferenceSequence:  # no series named: only the slices say
        del f.RTReferencedStudySequence
    ds.save_as(str(case / "RS.dcm"))
    write_ct(case / "x", np.zeros((10, 10, 4)), origin=(-20, -18, 100), frame=frame)
    for p in (case / "x").iterdir():
        p.rename(case / f"other-{p.name}")
    volume = read_rtstruct(case / "RS.dcm", progress=False)
    assert volume.shape == masks["GTV"].shape
    for item in ds.ROIContourSequence:  # without the contour image sequence: ambiguous
        for contour in item.ContourSequence:
            del contour.ContourImageSequence
    ds.save_as(str(case / "RS.dcm"))
    with pytest.raises(InputError, match=r"RS.dcm: FrameOfReferenceUID: 2 series share the "
                                         r"structure set's frame of reference; choose one with "
                                         r"--series"):
        read_rtstruct(case / "RS.dcm", progress=False)


def test_names_decide_where_the_type_says_nothing(tmp_path):
    """TotalSegmentator's RTSTRUCTs (rt-utils) leave RTROIInterpretedType empty."""
    from pystipple.scene.loader import load_scene
    from pystipple.scene.starter import write_starter_scene

    _, masks = small_study(tmp_path)
    write_rtstruct(tmp_path, tmp_path / "RS.dcm", {"kidney_cyst_left": masks["Kidney"],
                                                   "liver": masks["Ring"]},
                   types={"kidney_cyst_left": "", "liver": "ORGAN"})
    write_starter_scene(tmp_path / "RS.dcm", tmp_path / "s.toml")
    roles = {s.name: s.role for s in load_scene(tmp_path / "s.toml").structures}
    assert roles["kidney_cyst_left"] == "focus" and roles["liver"] == "context"
