"""The procedural whole-body label map: TotalSegmentator's classes, seeded, written as NIfTI."""

import numpy as np
import pytest

from pystipple.volumes import body_phantom as bp


@pytest.fixture(scope="module")
def small():
    return bp.body_phantom(bp.SMALL_SPACING_MM)


def test_classes_are_totalsegmentators_117(small):
    assert len(bp.LABELS) == 117 and len(set(bp.LABELS.values())) == 117
    assert (bp.LABELS[1], bp.LABELS[5], bp.LABELS[51], bp.LABELS[90], bp.LABELS[117]) == (
        "spleen", "liver", "heart", "brain", "costal_cartilages")
    assert [bp.LABELS[i] for i in (26, 27, 31, 32, 43, 44, 50)] == [
        "vertebrae_S1", "vertebrae_L5", "vertebrae_L1", "vertebrae_T12", "vertebrae_T1",
        "vertebrae_C7", "vertebrae_C1"]
    assert small.data.dtype == np.uint8 and small.shape == (67, 67, 120)
    assert set(np.unique(small.data)) == set(range(118))  # every class, even at 7.5 mm


def test_full_size_grid_and_seeds():
    # the benchmark's grid without making it: the shape follows from the spacing
    assert tuple(int(round(e / bp.SPACING_MM)) for e in bp.EXTENT_MM) == (333, 333, 600)
    a, b = bp.body_phantom(10.0, seed=0), bp.body_phantom(10.0, seed=0)
    c = bp.body_phantom(10.0, seed=3)
    assert np.array_equal(a.data, b.data)
    changed = np.count_nonzero(a.data != c.data)
    assert 0.001 * a.data.size < changed < 0.2 * a.data.size  # jittered, not another body
    with pytest.raises(ValueError):
        bp.body_phantom(0.01)


def centre(volume, name):
    idx = np.argwhere(volume.data == bp.IDS[name])
    m = volume.index_to_world()
    return idx.mean(axis=0) @ m[:3, :3].T + m[:3, 3]


def test_anatomy_sits_where_it_belongs(small):
    # LPS: x = patient left, y = posterior, z = superior
    liver, spleen = centre(small, "liver"), centre(small, "spleen")
    assert liver[0] < -20.0 < 20.0 < spleen[0]                  # liver right, spleen left
    assert centre(small, "kidney_left")[0] > 0 > centre(small, "kidney_right")[0]
    assert centre(small, "brain")[2] > centre(small, "heart")[2] > liver[2] \
        > centre(small, "urinary_bladder")[2]
    assert centre(small, "vertebrae_L3")[1] > centre(small, "stomach")[1]  # spine behind
    assert centre(small, "vertebrae_C1")[2] > centre(small, "vertebrae_T1")[2] \
        > centre(small, "vertebrae_L1")[2] > centre(small, "sacrum")[2]
    femur = np.argwhere(small.data == bp.IDS["femur_left"])
    assert femur[:, 2].min() == 0   # the legs leave the volume, as in a CT


def test_written_as_nifti_with_its_label_table(tmp_path, small):
    import nibabel

    from pystipple.volumes.data_sets import file_labels
    from pystipple.volumes.readers import read_nifti

    path = tmp_path / "body.nii.gz"
    bp.write_body_phantom(path, spacing=bp.SMALL_SPACING_MM)
    image = nibabel.load(str(path))     # the format's own reader
    assert image.shape == small.shape and image.get_data_dtype() == np.uint8
    assert nibabel.aff2axcodes(image.affine) == ("L", "P", "S")  # i, j, k towards L, P, S
    assert np.array_equal(np.asanyarray(image.dataobj), small.data)
    (extension,) = image.header.extensions
    assert extension.get_code() == 0 and b"<LabelTable>" in extension.get_content()
    back = read_nifti(path)
    assert np.allclose(back.index_to_world(), small.index_to_world())
    table = file_labels(path)
    assert {i: info.name for i, info in table.items()} == bp.LABELS
    assert table[bp.IDS["aorta"]].color == bp._KIND_COLORS["artery"]


def test_command_line_writes_the_file(tmp_path):
    out = tmp_path / "b.nii"
    assert bp.main([str(out), "--spacing", "20", "--seed", "2"]) == 0
    from pystipple.volumes.readers import read_nifti

    assert np.array_equal(read_nifti(out).data, bp.body_phantom(20.0, seed=2).data)


def test_the_header_label_table_is_read_once_per_file_version(tmp_path, monkeypatch):
    from pystipple.volumes import totalsegmentator as ts

    path = tmp_path / "b.nii.gz"
    bp.write_body_phantom(path, spacing=25.0)
    reads = []
    real = ts._read_multilabel_names
    monkeypatch.setattr(ts, "_read_multilabel_names", lambda p: reads.append(p) or real(p))
    first = ts.multilabel_names(path)
    assert ts.multilabel_names(path) == first and len(reads) == 1   # kept: nibabel not asked
    assert first[bp.IDS["liver"]].name == "liver" and first[1].color == bp.COLORS[1]
    names = dict(bp.LABELS)
    names[5] = "hepar"   # the file changes: its table is read afresh
    from pystipple.volumes.readers import write_nifti

    write_nifti(bp.body_phantom(25.0), path, extensions=[(0, bp.label_table_xml(names))])
    assert ts.multilabel_names(path)[5].name == "hepar" and len(reads) == 2
