"""DICOM segmentations in: highdicom writes them on a pydicom CT series (binary and
fractional, sparse frames); pystipple reads them through highdicom, keeps overlapping
segments apart, and names and colours each segment from its description."""

import numpy as np
import pytest

from dicom_helpers import mask_of, small_study, write_seg

pytest.importorskip("highdicom")

COLORS = {"GTV": (255, 0, 0), "Kidney": (200, 100, 50)}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("seg")
    _, masks = small_study(folder)
    write_seg(folder, folder / "SEG.dcm", masks, COLORS)
    return folder, masks


def test_segments_read_back_on_the_series_grid(study):
    from pystipple.volumes.dicom_seg import read_dicom_seg

    folder, masks = study
    volume = read_dicom_seg(folder / "SEG.dcm")
    assert volume.shape == masks["Body"].shape
    assert np.allclose(volume.origin, (-20, -18, 100)) and np.allclose(volume.spacing, (1, 1, 2))
    assert set(volume.labels.values()) == set(masks)
    for number, name in volume.labels.items():  # the GTV inside the body stays apart from it
        assert np.array_equal(mask_of(volume, number), masks[name]), name


def test_labels_and_colours_from_the_segment_descriptions(study):
    from pystipple.volumes.dicom_seg import seg_labels

    folder, _ = study
    table = {info.name: info for info in seg_labels(folder / "SEG.dcm").values()}
    assert table["Kidney"].meaning == "Organ"
    for name, rgb in COLORS.items():  # highdicom's CIELab back to the sRGB it was given
        assert np.allclose(np.asarray(table[name].color) * 255, rgb, atol=1.0), name
    assert table["Body"].color is None


def test_cielab_to_srgb_matches_skimage():
    skimage_color = pytest.importorskip("skimage.color")
    from pystipple.volumes.dicom_seg import cielab_to_srgb

    rng = np.random.default_rng(3)
    for rgb in rng.uniform(0.05, 0.95, size=(20, 3)):
        lab = skimage_color.rgb2lab(rgb[None, None, :])[0, 0]
        dicom = np.rint([lab[0] * 65535 / 100, (lab[1] + 128) * 65535 / 255,
                         (lab[2] + 128) * 65535 / 255]).astype(int)
        assert np.allclose(cielab_to_srgb(dicom), rgb, atol=2e-3), rgb
    assert cielab_to_srgb((65535, 32896, 32896)) == pytest.approx((1, 1, 1), abs=2e-3)  # white
    assert cielab_to_srgb((0, 32896, 32896)) == pytest.approx((0, 0, 0), abs=1e-3)


def test_fractional_sparse_and_coded_segments(tmp_path):
    from pydicom.sr.codedict import codes

    from pystipple.scene.loader import load_scene
    from pystipple.scene.starter import write_starter_scene
    from pystipple.volumes.dicom_seg import read_dicom_seg, seg_labels

    _, masks = small_study(tmp_path)
    gappy = np.zeros_like(masks["GTV"])
    gappy[10:20, 10:20, 2:5] = True
    gappy[12:18, 12:18, 9:11] = True  # empty frames between: not stored (sparse)
    soft = masks["Kidney"] * 0.8 + (masks["GTV"] & ~masks["Kidney"]) * 0.3
    tumour = (codes.SCT.MorphologicallyAbnormalStructure, codes.SCT.Neoplasm)
    write_seg(tmp_path, tmp_path / "frac.dcm", {"soft": soft.astype(np.float32),
                                                 "1": gappy.astype(np.float32)},
              fractional=True, categories={"1": tumour})
    volume = read_dicom_seg(tmp_path / "frac.dcm")
    by_name = {name: mask_of(volume, n) for n, name in volume.labels.items()}
    assert set(by_name) == {"soft", "Neoplasm"}  # a bare number gives way to the type's meaning
    assert np.array_equal(by_name["soft"], masks["Kidney"])  # 0.8 in, 0.3 out
    assert np.array_equal(by_name["Neoplasm"], gappy)
    table = seg_labels(tmp_path / "frac.dcm")
    assert [t.role for t in table.values()] == [None, "focus"]
    write_starter_scene(tmp_path / "frac.dcm", tmp_path / "s.toml")
    roles = {s.name: s.role for s in load_scene(tmp_path / "s.toml").structures}
    assert roles == {"Neoplasm": "focus", "soft": "context", "skin (CT)": "context"}


def test_dense_frames_and_a_series_written_in_reverse_order(tmp_path):
    from pystipple.volumes.dicom_seg import read_dicom_seg

    _, masks = small_study(tmp_path, order=range(13, -1, -1))
    write_seg(tmp_path, tmp_path / "SEG.dcm", {"GTV": masks["GTV"]}, sparse=False)
    volume = read_dicom_seg(tmp_path / "SEG.dcm")
    assert np.array_equal(mask_of(volume, 1), masks["GTV"])
