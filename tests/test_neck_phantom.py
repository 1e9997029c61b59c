import numpy as np
import pytest

from pystipple.volumes import neck_phantom as nph
from pystipple.surfaces.smoothing import smooth
from pystipple.geometry.surface_error import distance_to_sdf, summary
from pystipple.surfaces.extraction import extract_surface

# Stated bounds (mm) for marching cubes of the binary labels at 0.9 x 0.9 x 3 mm:
# half a slice (1.5 mm) is the worst a stair can be; on average far less.
RAW_MEAN_MM, RAW_P95_MM = 0.4, 1.0


@pytest.fixture(scope="module")
def phantom():
    return nph.neck_phantom()


def test_grid_is_ct_like_and_anisotropic(phantom):
    assert phantom.shape == nph.SHAPE
    assert tuple(phantom.spacing) == (0.9, 0.9, 3.0)
    assert set(np.unique(phantom.data)) == {0} | set(nph.LABELS)


def test_structures_are_disjoint_and_inside_the_neck():
    assert nph.overlap_voxels() == 0
    assert nph.outside_body_voxels() == 0


def test_anatomical_sizes(phantom):
    voxel_ml = np.prod(phantom.spacing) / 1000.0
    ml = {name: np.count_nonzero(phantom.data == i) * voxel_ml for i, name in nph.LABELS.items()}
    assert 10 < ml["thyroid"] < 30          # adult thyroid: about 10-25 ml
    assert 1 < ml["tumour"] < 6
    assert 0.1 < ml["lymph nodes"] < 2
    # The trachea is 16 mm across: its SDF is -8 mm on the axis.
    assert nph.structure("trachea").sdf(np.array([[0.0, -18.0, 30.0]]))[0] == pytest.approx(-8.0)
    neck = nph.structure("soft tissue").sdf
    assert neck(np.array([[56.0, 5.0, 50.0]]))[0] == pytest.approx(0.0)  # 112 mm wide


def test_labels_show_stair_artefacts(phantom):
    # Slices 3 mm apart: a sphere's binary label jumps in 3 mm steps along z.
    tumour = phantom.data == 12
    radii = [np.sqrt(np.count_nonzero(s) * 0.81 / np.pi) for s in np.moveaxis(tumour, 2, 0)
             if s.any()]
    assert len(radii) < 12 and max(np.abs(np.diff(radii))) > 1.0


@pytest.mark.parametrize("label", sorted(nph.LABELS))
def test_surface_error_against_analytic_shape(phantom, label):
    labels = list(nph.LABELS) if label == 1 else label  # label 1 stands for the skin
    mesh = extract_surface(phantom, labels=labels)
    truth = nph.ground_truth(label, phantom)
    raw = summary(distance_to_sdf(mesh, truth, 8000))
    assert raw["mean_mm"] < RAW_MEAN_MM and raw["p95_mm"] < RAW_P95_MM, raw
    smoothed = summary(distance_to_sdf(smooth(mesh, "taubin", 20), truth, 8000))
    assert smoothed["mean_mm"] <= raw["mean_mm"] * 1.05, (raw, smoothed)


def test_writes_nifti_label_map(tmp_path):
    from pystipple.volumes.readers import read_nifti

    assert nph.main([str(tmp_path / "neck.nii.gz")]) == 0
    back = read_nifti(tmp_path / "neck.nii.gz")
    assert np.array_equal(back.data, nph.neck_phantom().data)
    assert np.allclose(back.spacing, nph.SPACING_MM)
    assert np.allclose(back.index_to_world(), nph.neck_phantom().index_to_world())
    # other tools (nibabel's RAS world) see the tumour on the patient's right, the trachea in front
    import nibabel

    image = nibabel.load(str(tmp_path / "neck.nii.gz"))
    data = np.asarray(image.dataobj)

    def ras(key):
        ijk = np.argwhere(data == nph.structure(key).label).mean(axis=0)
        return image.affine @ np.append(ijk, 1.0)

    assert nibabel.aff2axcodes(image.affine) == ("L", "P", "S")
    assert ras("tumour")[0] > ras("vertebrae")[0] + 20  # RAS x grows to the right
    assert ras("trachea")[1] > ras("vertebrae")[1] + 20  # RAS y grows to the front
