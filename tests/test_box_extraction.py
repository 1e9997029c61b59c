"""Surfaces made inside each structure's box equal those of the whole-volume path."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.surfaces.extraction import extract_surface, padded_box
from pystipple.volumes.body_phantom import IDS, SMALL_SPACING_MM, body_phantom
from pystipple.volumes.label_boxes import LabelBoxes, label_boxes
from pystipple.volumes.layered_volume import LayeredVolume
from pystipple.volumes.volume import Volume
from whole_volume_surface import whole_volume_surface


@pytest.fixture(scope="module")
def phantom():
    return body_phantom(SMALL_SPACING_MM)


def outcome(make, *args, **kwargs):
    """The mesh ``make`` returns, or the text of the InputError it raises."""
    try:
        return make(*args, **kwargs)
    except InputError as exc:
        return str(exc)


def same(a, b, atol=0.0):
    if isinstance(a, str) or isinstance(b, str):
        assert a == b
        return
    assert a.faces.shape == b.faces.shape and np.array_equal(a.faces, b.faces)
    if atol == 0.0:
        assert np.array_equal(a.vertices, b.vertices)
    else:
        assert np.allclose(a.vertices, b.vertices, rtol=0.0, atol=atol)


def oblique(degrees=25.0):
    t = np.radians(degrees)
    rz = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1.0]])
    rx = np.array([[1.0, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])
    return rz @ rx


@pytest.mark.parametrize("step", [1, 2, 3])
@pytest.mark.parametrize("labels", [
    IDS["liver"],                                            # one organ inside the body
    [IDS["kidney_left"], IDS["kidney_right"], IDS["kidney_cyst_left"]],  # several, apart
    [IDS["femur_left"], IDS["femur_right"]],                 # touching the lower border
    [IDS[f"rib_left_{i}"] for i in range(1, 13)],            # thin, many pieces
])
def test_phantom_structures_equal_the_whole_volume_path(phantom, labels, step):
    boxes = label_boxes(phantom)
    same(extract_surface(phantom, labels=labels, step=step, boxes=boxes),
         whole_volume_surface(phantom, labels=labels, step=step))


def test_rest_of_the_labels_and_allow_missing(phantom):
    # "<rest>" is the labels no other structure takes; absent ids are dropped
    rest = [i for i in range(1, 140) if i not in (IDS["liver"], IDS["spleen"])]
    same(extract_surface(phantom, labels=rest, allow_missing=True),
         whole_volume_surface(phantom, labels=rest, allow_missing=True))


@pytest.mark.parametrize("direction", [np.eye(3), np.diag([-1.0, 1.0, 1.0]), oblique(),
                                       oblique() @ np.diag([1.0, -1.0, 1.0])])
@pytest.mark.parametrize("spacing", [(1.0, 1.0, 1.0), (0.7, -1.3, 2.5)])
def test_mirrored_and_oblique_grids_far_from_the_origin(direction, spacing):
    rng = np.random.default_rng(4)
    data = np.zeros((23, 19, 17), np.int16)
    data[3:9, 2:12, 5:16] = 2
    data[10:23, 0:19, 0:17][rng.random((13, 19, 17)) < 0.4] = 5   # speckle touching 5 faces
    data[0, 0, 0] = 7                                             # one corner voxel
    data[22, 18, 16] = 7
    vol = Volume(data, spacing=spacing, origin=(1e5, -2e5, 3e5), direction=direction)
    for labels in (2, 5, 7, [2, 7]):
        for step in (1, 2):
            got = outcome(extract_surface, vol, labels=labels, step=step)
            same(got, outcome(whole_volume_surface, vol, labels=labels, step=step))
            if step == 1:  # outward normals whatever the handedness
                assert got.volume() > 0


def test_structure_filling_the_whole_volume_and_a_single_voxel():
    for shape in ((1, 1, 1), (2, 3, 1), (6, 5, 4)):
        vol = Volume(np.ones(shape, np.uint8), spacing=(0.5, 2.0, 1.0))
        same(extract_surface(vol, labels=1), whole_volume_surface(vol, labels=1))
    data = np.zeros((9, 9, 9), np.int32)
    data[4, 4, 4] = 100000
    vol = Volume(data)
    same(extract_surface(vol, labels=100000), whole_volume_surface(vol, labels=100000))


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int16, bool])
def test_label_volumes_of_any_number_type(dtype):
    data = np.zeros((12, 10, 8))
    data[2:7, 3:9, 1:5] = 1
    vol = Volume(data.astype(dtype))
    same(extract_surface(vol, labels=1), whole_volume_surface(vol, labels=1))


def test_boxes_of_c_and_fortran_ordered_volumes_agree(phantom):
    c = label_boxes(phantom)
    f = label_boxes(Volume(np.asfortranarray(phantom.data)))   # as nibabel gives NIfTI data
    assert f.boxes == c.boxes and len(c.boxes) == 117
    liver = np.argwhere(phantom.data == IDS["liver"])
    assert c.boxes[IDS["liver"]] == tuple(zip(liver.min(axis=0), liver.max(axis=0) + 1))


def test_negative_and_huge_ids_are_found():
    data = np.zeros((10, 10, 10), np.int64)
    data[1:4, 1:4, 1:4] = -3
    data[5:9, 5:9, 5:9] = 5_000_000_000
    vol = Volume(data)
    boxes = label_boxes(vol)
    assert boxes.boxes == {-3: ((1, 4), (1, 4), (1, 4)), 5_000_000_000: ((5, 9), (5, 9), (5, 9))}
    for label in (-3, 5_000_000_000):
        same(extract_surface(vol, labels=label), whole_volume_surface(vol, labels=label))


def ct_like(origin=(0.0, 0.0, 0.0), direction=None):
    rng = np.random.default_rng(7)
    g = np.stack(np.meshgrid(*[np.arange(n) for n in (30, 26, 22)], indexing="ij"), -1)
    data = 600.0 - 40.0 * np.linalg.norm(g - (12.0, 10.0, 9.0), axis=-1)
    data += rng.normal(0.0, 30.0, data.shape)
    data[25:, :, :] = 400.0 + rng.normal(0.0, 50.0, (5, 26, 22))   # bone at the border
    return data.astype(np.float32), dict(spacing=(0.8, 0.8, 1.5), origin=origin,
                                         direction=direction)


@pytest.mark.parametrize("step", [1, 2])
@pytest.mark.parametrize("where", [dict(), dict(origin=(1e5, 1e5, -1e5), direction=oblique())])
def test_thresholds_on_a_ct_equal_to_float_tolerance(step, where):
    data, geometry = ct_like(**where)
    vol = Volume(data, **geometry)
    for threshold in (250.0, 420.0):
        got = extract_surface(vol, threshold=threshold, step=step)
        # float32 vertex arithmetic differs in the last bit between a box and the whole grid
        same(got, whole_volume_surface(vol, threshold=threshold, step=step), atol=1e-4)


def test_threshold_with_nan_and_infinite_voxels():
    data, geometry = ct_like()
    data[0, :, :] = np.nan          # on the border: the padding value matters there
    data[:, 0, :] = -np.inf
    data[29, 3:8, 3:8] = np.inf
    vol = Volume(data, **geometry)
    same(extract_surface(vol, threshold=300.0),
         whole_volume_surface(vol, threshold=300.0), atol=1e-4)


def test_overlapping_segments_in_layers():
    layers = np.zeros((2, 14, 12, 10), np.uint8)
    layers[0, 2:9, 2:9, 2:9] = 4
    layers[1, 5:14, 5:12, 5:10] = 9     # overlaps segment 1 and touches three borders
    vol = LayeredVolume(None, layers=layers, segments={1: (0, 4), 2: (1, 9)})
    assert label_boxes(vol).boxes == {1: ((2, 9), (2, 9), (2, 9)),
                                      2: ((5, 14), (5, 12), (5, 10))}
    for labels in (1, 2, [1, 2]):
        same(extract_surface(vol, labels=labels), whole_volume_surface(vol, labels=labels))


def test_missing_labels_give_the_same_errors():
    data = np.zeros((6, 6, 6), np.int16)
    data[1:3, 1:3, 1:3] = 2
    vol = Volume(data, source="seg.nii")
    for labels in (7, [2, 7]):
        new = outcome(extract_surface, vol, labels=labels)
        assert new == outcome(whole_volume_surface, vol, labels=labels) == (
            "seg.nii: label: label 7 does not occur in the volume (1 label present: 2)")
    with pytest.raises(InputError, match="fractional"):
        label_boxes(Volume(data * 0.3))


def test_padded_box_keeps_the_whole_grids_lattice():
    # region start on the lattice of step, stop where the whole grid's cell over the box ends
    assert padded_box(((0, 4), (3, 4), (5, 10)), (10, 10, 10), 1) == ((0, 6), (3, 6), (5, 12))
    assert padded_box(((3, 4), (0, 10), (7, 8)), (10, 10, 10), 3) == ((3, 7), (0, 12), (6, 10))
    with pytest.raises(InputError, match="leaves the volume"):
        LabelBoxes((4, 4, 4), {1: ((0, 5), (0, 1), (0, 1))})
