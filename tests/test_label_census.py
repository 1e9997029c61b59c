"""The label census of ``volumes.label_census``: voxels, interior voxels and bounds in one
pass, held to a label-by-label reference (scipy's erosion and find_objects)."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.volumes.label_census import (SLAB, label_bounds, label_census, labels_in_front,
                                            world_box)
from pystipple.volumes.layered_volume import LayeredVolume
from pystipple.volumes.volume import Volume

ndimage = pytest.importorskip("scipy.ndimage")
CROSS = ndimage.generate_binary_structure(3, 1)


def reference(data):
    """Per label: voxels, voxels whose six neighbours are the same label (never those on
    the volume's faces), and the index box, label by label."""
    out = {}
    for label in np.unique(data):
        if label <= 0:
            continue
        mask = data == label
        inner = ndimage.binary_erosion(mask, CROSS, border_value=0)
        box = ndimage.find_objects(mask.astype(np.uint8))[0]
        out[int(label)] = (int(mask.sum()), int(inner.sum()), box)
    return out


def random_labels(rng, shape, count):
    """Blobs of ``count`` labels: a coarse random grid upsampled, so labels have insides."""
    coarse = rng.integers(0, count + 1, size=tuple(max(1, n // 3) for n in shape))
    data = np.kron(coarse, np.ones((3, 3, 3), np.int64))
    return data[tuple(slice(0, n) for n in shape)]


@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("dtype", [np.uint8, np.int16, np.uint16, np.int64])
def test_census_equals_the_label_by_label_reference(order, dtype):
    rng = np.random.default_rng(3)
    data = np.asarray(random_labels(rng, (2 * SLAB + 5, 23, 17), 9), dtype=dtype, order=order)
    volume = Volume(data, spacing=(0.5, 2.0, 1.25), origin=(1e5, -1e5, 3.0))
    census = label_census(volume)
    ref = reference(data)
    assert census.present == sorted(ref)
    assert census.voxels == {k: v[0] for k, v in ref.items()}
    assert census.interior == {k: v[1] for k, v in ref.items()}
    whole = [(min(v[2][a].start for v in ref.values()), max(v[2][a].stop for v in ref.values()))
             for a in range(3)]
    np.testing.assert_allclose(census.bounds, world_box(volume, whole), rtol=0, atol=1e-9)


def test_thin_shapes_have_no_interior_and_thick_ones_do():
    data = np.zeros((20, 20, 20), np.uint8)
    data[2:18, 3, 3] = 1            # a rod one voxel thin
    data[2:4, 8:10, 8:10] = 2       # a 2-voxel cube
    data[10:13, 10:13, 10:13] = 3   # a 3-voxel cube: one interior voxel
    data[2:18, 14:16, 14:16] = 4    # a 2 x 2 rod
    census = label_census(Volume(data))
    assert census.interior == {1: 0, 2: 0, 3: 1, 4: 0}
    assert not census.thick([1], 0.02) and not census.thick([2], 0.02)
    assert census.thick([3], 0.02) and not census.thick([3], 0.05)
    assert census.thick([1, 3], 0.02)          # 1 of 16 + 27 voxels


def test_extreme_volumes():
    # one slice, one voxel, nothing labelled, a label value past the dense range
    flat = Volume(np.ones((5, 7, 1), np.uint8))
    census = label_census(flat)
    assert census.voxels == {1: 35} and census.interior == {1: 0}
    np.testing.assert_allclose(census.bounds, [[-0.5, -0.5, -0.5], [4.5, 6.5, 0.5]])
    assert label_census(Volume(np.ones((1, 1, 1), bool))).voxels == {1: 1}
    empty = label_census(Volume(np.zeros((4, 4, 4), np.int16)))
    assert empty.present == [] and empty.bounds is None
    big = np.zeros((6, 6, 6), np.int64)
    big[1:5, 1:5, 1:5] = 3_000_000_000
    big[0, 0, 0] = 7
    big[5, 5, 5] = -4                      # negative values are no label
    census = label_census(Volume(big))
    assert census.voxels == {7: 1, 3_000_000_000: 64}
    assert census.interior == {7: 0, 3_000_000_000: 8}


def test_whole_float_labels_are_read_and_fractional_ones_refused():
    data = np.zeros((6, 6, 6), np.float32)
    data[1:5, 1:5, 1:5] = 2.0
    assert label_census(Volume(data)).voxels == {2: 64}
    data[0, 0, 0] = 0.5
    with pytest.raises(InputError, match="fractional ones"):
        label_census(Volume(data, source="ct.nii.gz"))


def test_layered_volumes_count_overlapping_segments_apart():
    layers = np.zeros((2, 10, 10, 10), np.uint8)
    layers[0, 1:9, 1:9, 1:9] = 1          # body
    layers[1, 4:7, 4:7, 4:7] = 1          # a lesion inside it, in the second layer
    volume = LayeredVolume(data=None, layers=layers, segments={1: (0, 1), 2: (1, 1)})
    census = label_census(volume)
    assert census.voxels == {1: 512, 2: 27} and census.interior == {1: 216, 2: 1}
    np.testing.assert_allclose(label_bounds(volume, [2]), [[3.5] * 3, [6.5] * 3])


def test_labels_in_front_of_a_box_seen_from_the_front():
    """LPS: the viewer of the anterior view looks along +y; what lies at lower y is in
    front.  The grid is stored right to left and 2 mm apart to mix index and world."""
    data = np.zeros((20, 20, 20), np.uint8)
    data[8:12, 8:12, 8:12] = 1      # the focus
    data[6:14, 2:5, 6:14] = 2       # in front of it
    data[6:14, 15:18, 6:14] = 3     # behind it
    data[0:3, 0:6, 0:3] = 4         # in front, but off to the side
    volume = Volume(data, spacing=(-2.0, 2.0, 2.0), origin=(50.0, 1e5, 0.0))
    box = label_bounds(volume, [1])
    assert labels_in_front(volume, box, (0.0, 1.0, 0.0)) == {1, 2}
    assert labels_in_front(volume, box, (0.0, -1.0, 0.0)) == {1, 3}   # from behind


@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("ids", [[3], [2, 5], list(range(1, 11))])
def test_label_bounds_of_some_labels_equal_find_objects(order, ids):
    rng = np.random.default_rng(7)
    data = np.asarray(random_labels(rng, (31, 26, 40), 12), dtype=np.uint8, order=order)
    volume = Volume(data, spacing=(1.0, -0.7, 3.0), origin=(-2e4, 0.0, 1e5))
    mask = np.isin(data, ids)
    box = ndimage.find_objects(mask.astype(np.uint8))[0]
    expected = world_box(volume, [(s.start, s.stop) for s in box])
    np.testing.assert_allclose(label_bounds(volume, ids), expected, rtol=0, atol=1e-9)
    assert label_bounds(volume, [99]) is None
