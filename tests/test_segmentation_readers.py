"""Segmentation readers against files written by the formats' own libraries.

NRRD files come from pynrrd, DICOM slices from pydicom, NIfTI masks and label
maps from nibabel; orientation is checked with a marker block on a known
patient side (pystipple's world is LPS: +x left, +y posterior, +z superior).
"""

import json

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.volumes.data_sets import file_labels, resolve_source
from pystipple.volumes.labels import LabelInfo

nrrd = pytest.importorskip("nrrd")  # the volumes extra; installed by .ci/setup
nibabel = pytest.importorskip("nibabel")
pydicom = pytest.importorskip("pydicom")


def marker_volume(shape=(10, 8, 6), block=(slice(7, 10), slice(0, 8), slice(0, 6))):
    data = np.zeros(shape, dtype=np.uint8)
    data[block] = 1
    return data


def marker_world(volume, value=1):
    """World centroid of the voxels equal to ``value``."""
    idx = np.argwhere(volume.data == value).mean(axis=0)
    m = volume.index_to_world()
    return m[:3, :3] @ idx + m[:3, 3]


# -- plain NRRD: orientation ------------------------------------------------------------
@pytest.mark.parametrize("space,sign", [("left-posterior-superior", (1, 1, 1)),
                                        ("right-anterior-superior", (-1, -1, 1)),
                                        ("RAS", (-1, -1, 1)),
                                        ("left-anterior-superior", (1, -1, 1))])
def test_nrrd_marker_lands_on_the_patient_side_the_space_says(tmp_path, space, sign):
    from pystipple.volumes.nrrd_files import read_nrrd

    path = tmp_path / "marker.nrrd"
    # axis i along the space's +x, 0.5 mm voxels, far from the origin
    nrrd.write(str(path), marker_volume(), {
        "space": space, "space directions": np.diag([0.5, 0.75, 2.0]),
        "space origin": np.array([-300.0, 120.0, 900.0])})
    volume = read_nrrd(path)
    centre = marker_world(volume)
    # in the file's space the block's centre is at origin + (8*0.5, 3.5*0.75, 2.5*2)
    in_file = np.array([-300.0 + 4.0, 120.0 + 2.625, 900.0 + 5.0])
    np.testing.assert_allclose(centre, in_file * np.array(sign), atol=1e-9)
    np.testing.assert_allclose(volume.spacing, [0.5, 0.75, 2.0])


def test_nrrd_right_anterior_marker_is_on_the_right_in_lps(tmp_path):
    """A block at the patient's right in a RAS file has negative x in pystipple's world."""
    from pystipple.volumes.nrrd_files import read_nrrd

    path = tmp_path / "right.nrrd"
    nrrd.write(str(path), marker_volume(), {"space": "right-anterior-superior",
                                            "space directions": np.eye(3),
                                            "space origin": np.zeros(3)})
    volume = read_nrrd(path)
    assert marker_world(volume)[0] == pytest.approx(-8.0)
    # the orientation module's independent reading of the same geometry
    from pystipple.volumes.orientation import volume_axis_codes

    assert volume_axis_codes(volume) == ("R", "A", "S")


def test_nrrd_without_space_uses_spacings(tmp_path):
    from pystipple.volumes.nrrd_files import read_nrrd

    path = tmp_path / "plain.nrrd"
    nrrd.write(str(path), marker_volume(), {"spacings": [2.0, 3.0, 4.0]})
    volume = read_nrrd(path)
    np.testing.assert_allclose(volume.spacing, [2.0, 3.0, 4.0])
    np.testing.assert_allclose(marker_world(volume), [16.0, 10.5, 10.0])


def test_nrrd_scanner_space_is_refused(tmp_path):
    from pystipple.volumes.nrrd_files import read_nrrd

    path = tmp_path / "scanner.nrrd"
    nrrd.write(str(path), marker_volume(), {"space": "scanner-xyz",
                                            "space directions": np.eye(3)})
    with pytest.raises(InputError, match=r"scanner.nrrd: space: .*not a patient frame"):
        read_nrrd(path)


def test_corrupt_nrrd_is_one_line_error(tmp_path):
    from pystipple.volumes.nrrd_files import read_nrrd

    path = tmp_path / "bad.nrrd"
    path.write_bytes(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n12")
    with pytest.raises(InputError, match=r"bad.nrrd: data: cannot read the file as NRRD") as e:
        read_nrrd(path)
    assert "\n" not in str(e.value)


# -- 3D Slicer .seg.nrrd ------------------------------------------------------------------
def slicer_header(segments, space="left-posterior-superior", layered=False):
    """Header fields as 3D Slicer writes them (Segment{N}_* after the NRRD geometry)."""
    directions = np.diag([1.5, 1.5, 3.0])
    header = {"space": space, "space origin": np.array([10.0, -20.0, 30.0]),
              "Segmentation_MasterRepresentation": "Binary labelmap",
              "Segmentation_ContainedRepresentationNames": "Binary labelmap|Closed surface|"}
    if layered:
        header["space directions"] = np.vstack([np.full(3, np.nan), directions])
        header["kinds"] = ["list", "domain", "domain", "domain"]
    else:
        header["space directions"] = directions
        header["kinds"] = ["domain", "domain", "domain"]
    for n, (name, color, layer, value) in enumerate(segments):
        header[f"Segment{n}_ID"] = f"Segment_{n + 1}"
        header[f"Segment{n}_Name"] = name
        header[f"Segment{n}_Color"] = " ".join(str(c) for c in color)
        header[f"Segment{n}_Layer"] = str(layer)
        header[f"Segment{n}_LabelValue"] = str(value)
        header[f"Segment{n}_Extent"] = "0 11 0 9 0 7"
    return header


def test_seg_nrrd_single_layer_names_colours_values(tmp_path):
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    data = np.zeros((12, 10, 8), dtype=np.uint8)
    data[1:4, 1:4, 1:4] = 3       # label values need not start at 1
    data[6:10, 5:9, 2:6] = 7
    path = tmp_path / "two.seg.nrrd"
    nrrd.write(str(path), data, slicer_header([("liver", (0.8, 0.4, 0.2), 0, 3),
                                               ("left kidney", (0.1, 0.9, 0.3), 0, 7)]))
    table = file_labels(path)
    assert table == {3: LabelInfo("liver", (0.8, 0.4, 0.2)),
                     7: LabelInfo("left kidney", (0.1, 0.9, 0.3))}
    volume = read_seg_nrrd(path)
    assert volume.labels == {3: "liver", 7: "left kidney"}
    assert np.count_nonzero(volume.data == 7) == 4 * 4 * 4
    np.testing.assert_allclose(volume.spacing, [1.5, 1.5, 3.0])
    np.testing.assert_allclose(marker_world(volume, 3), [10 + 3.0, -20 + 3.0, 30 + 6.0])


def test_seg_nrrd_overlapping_segments_in_layers(tmp_path):
    from pystipple.surfaces.extraction import label_mask
    from pystipple.volumes.layered_volume import LayeredVolume
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    layers = np.zeros((2, 12, 10, 8), dtype=np.uint8)
    layers[0, 2:10, 2:8, 2:6] = 1      # organ
    layers[1, 4:7, 4:7, 3:5] = 1       # tumour inside the organ: same value, other layer
    layers[0, 10:12, 0:2, 0:2] = 2     # a third segment beside them
    path = tmp_path / "overlap.seg.nrrd"
    nrrd.write(str(path), layers, slicer_header([("organ", (1, 1, 1), 0, 1),
                                                 ("tumour", (1, 0, 0), 1, 1),
                                                 ("marker", (0, 0, 1), 0, 2)], layered=True))
    volume = read_seg_nrrd(path)
    assert isinstance(volume, LayeredVolume)
    # two segments share value 1: ids are segment index + 1
    assert volume.labels == {1: "organ", 2: "tumour", 3: "marker"}
    assert file_labels(path)[2] == LabelInfo("tumour", (1.0, 0.0, 0.0))
    organ, tumour = label_mask(volume, [1]), label_mask(volume, [2])
    assert organ.sum() == 8 * 6 * 4 and tumour.sum() == 3 * 3 * 2
    assert np.all(organ[tumour])       # the tumour's voxels are organ voxels too
    assert label_mask(volume, [1, 2, 3]).sum() == 8 * 6 * 4 + 2 * 2 * 2
    np.testing.assert_allclose(volume.spacing, [1.5, 1.5, 3.0])


def test_seg_nrrd_in_ras_space_moves_to_lps(tmp_path):
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    path = tmp_path / "ras.seg.nrrd"
    nrrd.write(str(path), marker_volume((12, 10, 8), (slice(9, 12), slice(0, 10), slice(0, 8))),
               slicer_header([("right block", (1, 0, 0), 0, 1)],
                             space="right-anterior-superior"))
    volume = read_seg_nrrd(path)
    x_ras = 10.0 + 10 * 1.5            # centre of i = 9..11
    assert marker_world(volume)[0] == pytest.approx(-x_ras)
    assert marker_world(volume)[1] == pytest.approx(20.0 - 4.5 * 1.5)


def test_seg_nrrd_without_segment_fields_is_refused(tmp_path):
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    path = tmp_path / "plain.seg.nrrd"
    nrrd.write(str(path), marker_volume(), {"space": "left-posterior-superior",
                                            "space directions": np.eye(3)})
    for call in (read_seg_nrrd, file_labels):
        with pytest.raises(InputError, match=r"plain.seg.nrrd: Segment0_Name: no Segment0_\* "
                                             r"fields: not a 3D Slicer segmentation"):
            call(path)


def test_seg_nrrd_bad_colour_and_layer_name_the_field(tmp_path):
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    path = tmp_path / "bad.seg.nrrd"
    header = slicer_header([("a", (1, 0, 0), 0, 1)])
    header["Segment0_Color"] = "1 0"
    nrrd.write(str(path), marker_volume(), header)
    with pytest.raises(InputError, match="bad.seg.nrrd: Segment0_Color: expected three values"):
        read_seg_nrrd(path)
    header = slicer_header([("a", (1, 0, 0), 3, 1)])
    nrrd.write(str(path), marker_volume(), header)
    with pytest.raises(InputError, match="Segment0_Layer: layer 3 does not exist"):
        read_seg_nrrd(path)


# -- TotalSegmentator -----------------------------------------------------------------
def write_nifti(path, data, affine=None):
    nibabel.save(nibabel.Nifti1Image(np.asarray(data), np.eye(4) if affine is None else affine),
                 str(path))


def test_totalsegmentator_folder_names_ids_overlap_and_empty_masks(tmp_path, capsys):
    from pystipple.surfaces.extraction import label_mask
    from pystipple.volumes.layered_volume import LayeredVolume

    folder = tmp_path / "segmentations"
    folder.mkdir()
    shape = (12, 10, 8)
    liver = np.zeros(shape, np.uint8)
    liver[1:6, 1:6, 1:6] = 1
    vessels = np.zeros(shape, np.uint8)
    vessels[3:5, 3:5, 0:8] = 1          # runs through the liver: overlapping masks
    spleen = np.zeros(shape, np.uint8)
    spleen[8:11, 6:9, 2:5] = 1
    affine = np.diag([0.8, 0.8, 2.5, 1.0])
    for name, data in (("liver", liver), ("liver_vessels", vessels), ("spleen", spleen),
                       ("kidney_left", np.zeros(shape, np.uint8))):
        write_nifti(folder / f"{name}.nii.gz", data, affine)
    assert file_labels(folder) == {1: LabelInfo("kidney_left"), 2: LabelInfo("liver"),
                                   3: LabelInfo("liver_vessels"), 4: LabelInfo("spleen")}
    source = resolve_source("segmentations", tmp_path, "scene")
    volume = source.load()
    note = capsys.readouterr().err
    assert "skipped 1 empty mask: kidney_left" in note
    assert isinstance(volume, LayeredVolume)
    assert volume.labels == {2: "liver", 3: "liver_vessels", 4: "spleen"}
    assert volume.shape == shape
    np.testing.assert_allclose(np.abs(volume.spacing), [0.8, 0.8, 2.5])
    assert np.array_equal(label_mask(volume, [2]), liver == 1)
    assert np.array_equal(label_mask(volume, [3]), vessels == 1)
    assert np.array_equal(label_mask(volume, [4]), spleen == 1)
    with pytest.raises(InputError, match="label 1 does not occur"):
        label_mask(volume, [1])


def test_totalsegmentator_folder_errors(tmp_path):
    from pystipple.volumes.totalsegmentator import read_mask_folder

    empty = tmp_path / "nothing"
    empty.mkdir()
    (empty / "readme.txt").write_text("no masks here")
    with pytest.raises(InputError, match=r"scene.toml: source: the folder holds neither NIfTI "
                                         r"masks .* nor DICOM files: .*nothing"):
        resolve_source("nothing", tmp_path, "scene.toml").check("scene.toml")
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    write_nifti(mixed / "a.nii.gz", np.ones((4, 4, 4), np.uint8))
    write_nifti(mixed / "b.nii.gz", np.full((4, 4, 4), 5, np.uint8))
    with pytest.raises(InputError, match=r"b.nii.gz: data: not a binary mask \(values 5, ...\)"):
        read_mask_folder(mixed)
    grids = tmp_path / "grids"
    grids.mkdir()
    write_nifti(grids / "a.nii.gz", np.ones((4, 4, 4), np.uint8))
    write_nifti(grids / "b.nii.gz", np.ones((4, 4, 5), np.uint8))
    with pytest.raises(InputError, match=r"b.nii.gz: affine: the mask's grid differs"):
        read_mask_folder(grids)


def caret_extension(names):
    """The XML label table TotalSegmentator records in a multilabel file (extension code 0)."""
    rows = "".join(f'<Label Key="{k}" Red="{c[0]}" Green="{c[1]}" Blue="{c[2]}" Alpha="1">'
                   f"<![CDATA[{n}]]></Label>\n" for k, (n, c) in names.items())
    xml = ('<?xml version="1.0" encoding="UTF-8"?><CaretExtension><VolumeInformation Index="0">'
           f"<LabelTable>{rows}</LabelTable><VolumeType><![CDATA[Label]]></VolumeType>"
           "</VolumeInformation></CaretExtension>")
    return nibabel.nifti1.Nifti1Extension(0, xml.encode())


def test_totalsegmentator_multilabel_class_names(tmp_path):
    data = np.zeros((8, 8, 8), np.uint8)
    data[1:3, 1:3, 1:3] = 1
    data[5:7, 5:7, 5:7] = 5
    image = nibabel.Nifti1Image(data, np.eye(4))
    image.header.extensions.append(caret_extension({1: ("spleen", (1, 0, 0)),
                                                    5: ("liver", (0, 0.5, 1)),
                                                    90: ("brain", (0.5, 0.5, 0.5))}))
    path = tmp_path / "s01.nii.gz"
    nibabel.save(image, str(path))
    table = file_labels(path)
    assert table == {1: LabelInfo("spleen", (1.0, 0.0, 0.0)), 5: LabelInfo("liver", (0.0, 0.5, 1.0)),
                     90: LabelInfo("brain", (0.5, 0.5, 0.5))}
    volume = resolve_source("s01.nii.gz", tmp_path, "scene").load()
    assert volume.labels == {1: "spleen", 5: "liver", 90: "brain"}
    assert volume.shape == (8, 8, 8)


# -- nnU-Net / Decathlon --------------------------------------------------------------
@pytest.mark.parametrize("labels", [
    {"background": 0, "liver": 1, "tumour": 2, "whole": [1, 2]},    # nnU-Net v2 (region left out)
    {"0": "background", "1": "liver", "2": "tumour"},               # Decathlon / nnU-Net v1
])
def test_nnunet_dataset_json_names(tmp_path, labels):
    (tmp_path / "dataset.json").write_text(json.dumps({"name": "Task03_Liver", "labels": labels}))
    (tmp_path / "labelsTr").mkdir()
    data = np.zeros((6, 6, 6), np.uint8)
    data[1:3, 1:3, 1:3] = 1
    data[3:5, 3:5, 3:5] = 2
    path = tmp_path / "labelsTr" / "liver_001.nii.gz"
    write_nifti(path, data)
    assert file_labels(path) == {1: LabelInfo("liver"), 2: LabelInfo("tumour")}
    volume = resolve_source("labelsTr/liver_001.nii.gz", tmp_path, "scene").load()
    assert volume.labels == {1: "liver", 2: "tumour"}
    assert int(np.count_nonzero(volume.data == 2)) == 8


def test_nnunet_dataset_json_without_labels(tmp_path):
    (tmp_path / "dataset.json").write_text(json.dumps({"name": "x"}))
    write_nifti(tmp_path / "case.nii.gz", np.ones((2, 2, 2), np.uint8))
    with pytest.raises(InputError, match=r"dataset.json: labels: no 'labels' table"):
        file_labels(tmp_path / "case.nii.gz")


# -- DICOM ----------------------------------------------------------------------------
def write_ct_series(folder, planes, position0, row_dir, col_dir, spacing=(0.8, 0.6),
                    slice_step=2.5, slope=1.0, intercept=-1024.0, order=None):
    """One CT series as pydicom writes it: planes[k] is (rows, columns) of stored values."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import CTImageStorage, ExplicitVRLittleEndian, generate_uid

    folder.mkdir(exist_ok=True)
    series = generate_uid()
    normal = np.cross(row_dir, col_dir)
    order = range(len(planes)) if order is None else order
    for k in order:
        meta = FileMetaDataset()
        meta.MediaStorageSOPClassUID = CTImageStorage
        meta.MediaStorageSOPInstanceUID = generate_uid()
        meta.TransferSyntaxUID = ExplicitVRLittleEndian
        ds = Dataset()
        ds.file_meta = meta
        ds.SOPClassUID, ds.SOPInstanceUID = CTImageStorage, meta.MediaStorageSOPInstanceUID
        ds.Modality, ds.SeriesInstanceUID = "CT", series
        ds.ImagePositionPatient = [float(v) for v in np.asarray(position0) + k * slice_step * normal]
        ds.ImageOrientationPatient = [float(v) for v in list(row_dir) + list(col_dir)]
        ds.PixelSpacing = [spacing[0], spacing[1]]
        ds.SliceThickness = slice_step
        ds.Rows, ds.Columns = planes[k].shape
        ds.SamplesPerPixel, ds.PhotometricInterpretation = 1, "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
        ds.RescaleSlope, ds.RescaleIntercept = slope, intercept
        ds.PixelData = planes[k].astype("<i2").tobytes()
        ds.save_as(str(folder / f"IM{k:04d}"), enforce_file_format=True)


def ct_planes(count=5, rows=6, cols=7):
    """Water (1024 stored = 0 HU) with bone (2024 stored = 1000 HU) in the last columns."""
    planes = []
    for _ in range(count):
        p = np.full((rows, cols), 1024, np.int16)
        p[:, -2:] = 2024
        planes.append(p)
    return planes


def test_dicom_series_hounsfield_and_marker_at_patient_left(tmp_path):
    from pystipple.volumes.dicom_series import read_dicom_series

    folder = tmp_path / "ct"
    # rows run towards the patient's left (+x), columns towards posterior (+y)
    write_ct_series(folder, ct_planes(), (-150.0, -120.0, 400.0), (1, 0, 0), (0, 1, 0),
                    order=[3, 0, 4, 1, 2])     # files written out of order
    volume = read_dicom_series(folder)
    assert volume.shape == (7, 6, 5)          # (columns, rows, slices)
    np.testing.assert_allclose(volume.spacing, [0.6, 0.8, 2.5])
    assert set(np.unique(volume.data)) == {0.0, 1000.0}
    bone = volume.data > 500
    idx = np.argwhere(bone).mean(axis=0)
    m = volume.index_to_world()
    centre = m[:3, :3] @ idx + m[:3, 3]
    np.testing.assert_allclose(centre, [-150.0 + 5.5 * 0.6, -120.0 + 2.5 * 0.8, 400.0 + 5.0])
    assert centre[0] > -150.0 + 3 * 0.6        # the bone lies on the patient's left side
    from pystipple.volumes.orientation import volume_axis_codes

    assert volume_axis_codes(volume) == ("L", "P", "S")


def test_dicom_series_rows_towards_the_right(tmp_path):
    from pystipple.volumes.dicom_series import read_dicom_series

    folder = tmp_path / "ct"
    write_ct_series(folder, ct_planes(), (150.0, -120.0, 400.0), (-1, 0, 0), (0, 1, 0))
    volume = read_dicom_series(folder)
    idx = np.argwhere(volume.data > 500).mean(axis=0)
    m = volume.index_to_world()
    assert (m[:3, :3] @ idx + m[:3, 3])[0] == pytest.approx(150.0 - 5.5 * 0.6)
    assert resolve_source("ct", tmp_path, "scene").load().shape == (7, 6, 5)


def test_dicom_series_errors(tmp_path):
    from pystipple.volumes.dicom_series import read_dicom_series

    uneven = tmp_path / "uneven"
    write_ct_series(uneven, ct_planes(3), (0, 0, 0), (1, 0, 0), (0, 1, 0))
    write_ct_series(uneven, ct_planes(1), (0, 0, 20.0), (1, 0, 0), (0, 1, 0))
    with pytest.raises(InputError, match="holds 2 series"):
        read_dicom_series(uneven)
    gap = tmp_path / "gap"
    write_ct_series(gap, ct_planes(5), (0, 0, 0), (1, 0, 0), (0, 1, 0), order=[0, 1, 3, 4])
    with pytest.raises(InputError, match=r"gap: ImagePositionPatient: the slices are unevenly "
                                         r"spaced \(2.5 to 5 mm\)"):
        read_dicom_series(gap)
    nothing = tmp_path / "nothing"
    nothing.mkdir()
    (nothing / "a.dcm").write_bytes(b"\0" * 200)
    with pytest.raises(InputError, match=r"nothing: source: no DICOM files"):
        read_dicom_series(nothing)


@pytest.mark.parametrize("module,call", [
    ("nrrd", lambda p: __import__("pystipple.volumes.nrrd_files", fromlist=["x"]).read_nrrd(p)),
    ("pydicom", lambda p: __import__("pystipple.volumes.dicom_series",
                                     fromlist=["x"]).read_dicom_series(p.parent)),
])
def test_missing_reader_names_the_extra(monkeypatch, tmp_path, module, call):
    import sys

    from pystipple.extras import MissingExtra

    path = tmp_path / "a.nrrd"
    path.write_bytes(b"NRRD0004\n")
    monkeypatch.setitem(sys.modules, module, None)   # import fails as if not installed
    distribution = {"nrrd": "pynrrd", "pydicom": "pydicom"}[module]
    with pytest.raises(MissingExtra, match=rf"needs {distribution}: pip install "
                                           r"'pystipple\[volumes\]'"):
        call(path)


# -- the project's own phantom through each format ----------------------------------------
@pytest.fixture(scope="module")
def phantom():
    from pystipple.volumes.neck_phantom import neck_phantom

    # a coarse grid keeps the test quick; the anatomy is the same
    return neck_phantom(spacing=(2.7, 2.7, 6.0), shape=(47, 44, 18))


def test_neck_phantom_as_seg_nrrd_in_ras_space(tmp_path, phantom):
    """Written as Slicer would in RAS (x, y negated), read back into the phantom's LPS grid."""
    from pystipple.volumes.neck_phantom import STRUCTURES
    from pystipple.volumes.nrrd_files import read_seg_nrrd

    m = phantom.index_to_world()
    flip = np.diag([-1.0, -1.0, 1.0])
    header = {"space": "right-anterior-superior", "space directions": (flip @ m[:3, :3]).T,
              "space origin": flip @ m[:3, 3]}
    for n, s in enumerate(STRUCTURES):
        header.update({f"Segment{n}_Name": s.name, f"Segment{n}_LabelValue": str(s.label),
                       f"Segment{n}_Layer": "0",
                       f"Segment{n}_Color": " ".join(str(c) for c in s.color)})
    path = tmp_path / "neck.seg.nrrd"
    nrrd.write(str(path), phantom.data.astype(np.uint8), header)
    volume = read_seg_nrrd(path)
    np.testing.assert_allclose(volume.index_to_world(), m, atol=1e-9)
    assert np.array_equal(volume.data, phantom.data)
    assert volume.labels == {s.label: s.name for s in STRUCTURES}
    assert file_labels(path) == {s.label: LabelInfo(s.name, tuple(float(c) for c in s.color))
                                 for s in STRUCTURES}


def test_neck_phantom_as_a_mask_folder(tmp_path, phantom):
    from pystipple.surfaces.extraction import label_mask
    from pystipple.volumes.neck_phantom import STRUCTURES
    from pystipple.volumes.totalsegmentator import read_mask_folder

    folder = tmp_path / "masks"
    folder.mkdir()
    for s in STRUCTURES:
        write_nifti(folder / f"{s.name.replace(' ', '_')}.nii.gz",
                    (phantom.data == s.label).astype(np.uint8), phantom.index_to_world())
    volume = read_mask_folder(folder)
    by_name = {name: seg_id for seg_id, name in volume.labels.items()}
    present = set(np.unique(phantom.data)) - {0}
    assert len(by_name) == len(present)
    for s in STRUCTURES:
        if s.label in present:
            seg_id = by_name[s.name.replace(" ", "_")]
            assert np.array_equal(label_mask(volume, [seg_id]), phantom.data == s.label)


def test_stack_masks_uses_as_few_layers_as_keep_masks_apart():
    from pystipple.volumes.layered_volume import stack_masks

    shape = (9, 9, 9)
    a, b, c, d = (np.zeros(shape, bool) for _ in range(4))
    a[0:5, 0:5, 0:5] = True
    b[3:8, 3:8, 3:8] = True          # overlaps a
    c[8, 8, 8] = True                # one voxel in the far corner, outside a and b
    d[4, 4, 4] = True                # inside both a and b
    layers, segments = stack_masks([(1, a), (2, b), (3, c), (4, d), (5, np.zeros(shape, bool))], 5)
    assert segments == {1: (0, 1), 2: (1, 2), 3: (0, 3), 4: (2, 4)}
    assert layers.shape == (3, 9, 9, 9) and layers.dtype == np.uint8
    for seg_id, mask in ((1, a), (2, b), (3, c), (4, d)):
        layer, value = segments[seg_id]
        assert np.array_equal(layers[layer] == value, mask)
