"""Broken clinical DICOM: each case is one line naming the file and the field, exit status
2, no traceback and no output written.  Files without the DICM preamble are read."""

import shutil

import numpy as np
import pytest

from dicom_helpers import (add_roi, edit_contours, mask_of, small_study, write_ct,
                           write_rtstruct, write_seg)

pytest.importorskip("rt_utils")
pytest.importorskip("highdicom")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("good")
    _, masks = small_study(folder)
    write_rtstruct(folder, folder / "RS.dcm", {k: masks[k] for k in ("GTV", "Kidney")})
    write_seg(folder, folder / "SEG.dcm", {"GTV": masks["GTV"]})
    other = tmp_path_factory.mktemp("other")  # another patient's series: another frame
    write_ct(other, np.full((8, 8, 3), -1000.0), origin=(0, 0, 0))
    return folder, other, masks


def fails(source, tmp_path, capsys, *extra):
    """Render ``source``: the one error line (after asserting exit 2 and no output)."""
    from pystipple.cli import main

    out = tmp_path / "out.png"
    code = main(["render", str(source), "-o", str(out), "--size", "32", "--no-progress", *extra])
    err = [ln for ln in capsys.readouterr().err.splitlines() if "error" in ln]
    assert code == 2 and not out.exists() and len(err) == 1, err
    return err[0]


def beside(other, tmp_path, *files):
    folder = tmp_path / "case"
    shutil.copytree(other, folder)
    for f in files:
        shutil.copy(f, folder / f.name)
    return folder


def test_frame_of_reference_matching_no_series(study, tmp_path, capsys):
    folder, other, _ = study
    case = beside(other, tmp_path, folder / "RS.dcm")
    line = fails(case / "RS.dcm", tmp_path, capsys)
    assert "RS.dcm: FrameOfReferenceUID: the frame of reference (" in line
    assert "matches no image series in the folder" in line


def test_seg_whose_referenced_series_is_absent(study, tmp_path, capsys):
    folder, other, masks = study
    case = beside(other, tmp_path, folder / "SEG.dcm")
    line = fails(case / "SEG.dcm", tmp_path, capsys)
    assert "SEG.dcm: ReferencedSeriesSequence: the referenced series (" in line
    alone = tmp_path / "alone"  # with no series beside it, its own plane positions place it
    alone.mkdir()
    shutil.copy(folder / "SEG.dcm", alone)
    from pystipple.volumes.dicom_seg import read_dicom_seg

    volume = read_dicom_seg(alone / "SEG.dcm")
    assert np.count_nonzero(mask_of(volume, 1)) == np.count_nonzero(masks["GTV"])


@pytest.mark.parametrize("change", [
    lambda p: p[:2],  # two points
    lambda p: np.column_stack([p[:, 0], np.full(len(p), p[0, 1]), p[:, 2]]),  # zero area
])
def test_degenerate_contours(study, tmp_path, capsys, change):
    """rt-utils itself writes such contours for one- and two-pixel regions: alone they are an
    error; among others they are drawn as the pixels they pass, with one note."""
    import pydicom

    from pystipple.volumes.rtstruct import read_rtstruct

    folder, _, masks = study
    case = beside(folder, tmp_path)
    edit_contours(case / "RS.dcm", change)
    line = fails(case / "RS.dcm", tmp_path, capsys)
    assert line.endswith("RS.dcm: ROIContourSequence[0].ContourSequence[0].ContourData: every "
                         "contour has fewer than 3 points or zero area (first: ROI 'GTV')")
    ds = pydicom.dcmread(str(folder / "RS.dcm"))  # now only the first contour is degenerate
    first = ds.ROIContourSequence[0].ContourSequence[0]
    points = change(np.asarray(first.ContourData, dtype=float).reshape(-1, 3))
    first.ContourData = [float(v) for v in points.ravel()]
    ds.save_as(str(case / "RS.dcm"))
    volume = read_rtstruct(case / "RS.dcm", progress=False)
    gtv = mask_of(volume, next(n for n, v in volume.labels.items() if v == "GTV"))
    assert 0 < np.count_nonzero(masks["GTV"] & ~gtv) < 0.2 * np.count_nonzero(masks["GTV"])
    err = capsys.readouterr().err
    assert "RS.dcm: 1 of " in err and "(first: ROI 'GTV', ROIContourSequence[0].ContourSequence" \
        "[0].ContourData); drawn as the pixels they pass" in err


def test_roi_without_contours(study, tmp_path, capsys):
    from pystipple.volumes.rtstruct import read_rtstruct

    folder, _, _ = study
    case = beside(folder, tmp_path)
    add_roi(case / "RS.dcm", "Empty", "CLOSED_PLANAR", [], "ORGAN")
    volume = read_rtstruct(case / "RS.dcm", progress=False)  # drawn without it, said once
    assert sorted(volume.labels.values()) == ["GTV", "Kidney"]
    note = capsys.readouterr().err
    assert "RS.dcm: skipped ROI 'Empty': no contours (ROIContourSequence[2])" in note
    alone = tmp_path / "empty.dcm"  # a structure set with nothing to draw is an error
    edit_contours(case / "RS.dcm", lambda p: p, out=alone)
    import pydicom

    ds = pydicom.dcmread(str(alone))
    for item in ds.ROIContourSequence:
        del item.ContourSequence
    ds.save_as(str(alone))
    line = fails(alone, tmp_path, capsys)
    assert "empty.dcm: ROIContourSequence: no ROI has closed planar contours" in line


def test_unsupported_transfer_syntax_names_the_package(tmp_path, capsys):
    from pydicom.uid import JPEG2000Lossless

    write_ct(tmp_path / "ct", np.zeros((6, 6, 3)), origin=(0, 0, 0), syntax=JPEG2000Lossless)
    line = fails(tmp_path / "ct", tmp_path, capsys)
    assert "CT0000.dcm: TransferSyntaxUID: cannot decode pixel data compressed as JPEG 2000" in line
    assert "pip install pylibjpeg pylibjpeg-openjpeg" in line


def test_files_without_the_preamble_are_read(study, tmp_path, capsys):
    import pydicom

    from pystipple.volumes.rtstruct import read_rtstruct

    folder, _, masks = study
    bare = tmp_path / "bare"
    bare.mkdir()
    for path in sorted(folder.glob("*.dcm")):
        ds = pydicom.dcmread(str(path))
        ds.preamble = None  # as some exporters write: the data set from byte 0
        ds.save_as(str(bare / path.stem), enforce_file_format=False)
    assert (bare / "RS").read_bytes()[128:132] != b"DICM"
    volume = read_rtstruct(bare / "RS", progress=False)  # no suffix, no preamble
    gtv = next(n for n, v in volume.labels.items() if v == "GTV")
    assert np.array_equal(mask_of(volume, gtv), masks["GTV"])
    junk = tmp_path / "junk.dcm"
    junk.write_bytes(b"\x08\x00\x05\x00" + b"\xff" * 300)
    line = fails(junk, tmp_path, capsys)
    assert line.endswith("junk.dcm: SOPClassUID: not a DICOM file: no 'DICM' preamble and no "
                         "SOP class in the data")
    from pystipple.cli import main

    assert main(["scene", "init", str(junk), "-o", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "junk.dcm: SOPClassUID: not a DICOM file" in err[0]
    assert not (tmp_path / "s.toml").exists()
