"""What a label volume holds, found in one pass: the voxels of each label, how many of them
are interior (all six neighbours in the same label: how thick it is), and the box of all
labelled voxels; and, per question, the box of some labels and the labels on the sight
lines in front of a box.

The starter scene asks these of a 10^8-voxel segmentation, so the pass runs over slabs
of the volume in its memory order (no full-size temporaries, no sort).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

SLAB = 32                  # slices per step of the pass (bounded memory)
MAX_DENSE_LABEL = 1 << 20  # larger label values are renumbered first (slow, rare)


def label_array(volume):
    """The label array of a plain volume as non-negative integers (labels > 0); raises
    for fractional values (an intensity image given as a segmentation)."""
    data = np.asarray(volume.data)
    if data.dtype == bool:
        return data.view(np.uint8)
    if not np.issubdtype(data.dtype, np.integer):
        if not np.all(np.isfinite(data)) or np.any(data != np.round(data)):
            raise InputError("a segmentation holds whole label values; this file holds "
                             "fractional ones (an intensity image? give it with --ct)",
                             volume.source, "data")
        high = float(data.max()) if data.size else 0.0
        return np.clip(data, 0, None).astype(np.uint16 if high < 1 << 16 else np.int64)
    if data.dtype.kind == "i" and data.size and data.min() < 0:
        return np.clip(data, 0, None)
    return data


def _memory_order(data):
    """``data`` viewed with its slowest-varying axis first, and the permutation used."""
    order = tuple(int(a) for a in np.argsort([-abs(s) for s in data.strides], kind="stable"))
    return data.transpose(order), order


def _pass(data):
    """(voxels per value, interior voxels per value, index box of data > 0 or None)."""
    view, order = _memory_order(data)
    high = int(view.max()) if view.size else 0
    total, inner = np.zeros(high + 1, np.int64), np.zeros(high + 1, np.int64)
    along = np.zeros(view.shape[0], bool)
    across = np.zeros(view.shape[1:], bool)
    n = view.shape[0]
    for start in range(0, n, SLAB):
        stop = min(n, start + SLAB)
        slab = view[start:stop]
        total += np.bincount(slab.reshape(-1), minlength=high + 1)
        labelled = slab > 0
        along[start:stop] = labelled.any(axis=(1, 2))
        across |= labelled.any(axis=0)
        lo, hi = max(start, 1), min(stop, n - 1)
        if hi <= lo or min(view.shape[1:]) < 3:
            continue
        c = view[lo:hi, 1:-1, 1:-1]
        same = c > 0
        equal = np.empty_like(same)
        for neighbour in (view[lo - 1:hi - 1, 1:-1, 1:-1], view[lo + 1:hi + 1, 1:-1, 1:-1],
                          view[lo:hi, :-2, 1:-1], view[lo:hi, 2:, 1:-1],
                          view[lo:hi, 1:-1, :-2], view[lo:hi, 1:-1, 2:]):
            np.equal(c, neighbour, out=equal)
            same &= equal
        inner += np.bincount(c[same], minlength=high + 1)
    if not along.any():
        return total, inner, None
    spans = [np.flatnonzero(along), np.flatnonzero(across.any(axis=1)),
             np.flatnonzero(across.any(axis=0))]
    box: list[Any] = [None] * 3
    for k, axis in enumerate(order):
        box[axis] = (int(spans[k][0]), int(spans[k][-1]) + 1)
    return total, inner, box


def world_box(volume, box):
    """World box (2, 3) of an index box ((start, stop) per axis), out to the voxels'
    outer faces."""
    low = [a - 0.5 for a, _ in box]
    high = [b - 0.5 for _, b in box]
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])])
    m = volume.index_to_world()
    world = corners @ m[:3, :3].T + m[:3, 3]
    return np.array([world.min(axis=0), world.max(axis=0)])


def _union(boxes):
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        return None
    return [(min(b[a][0] for b in boxes), max(b[a][1] for b in boxes)) for a in range(3)]


@dataclass(frozen=True)
class LabelCensus:
    """``voxels`` and ``interior`` voxels per present label id; ``bounds``: the world box
    (2, 3) of every labelled voxel (None when there is none)."""

    voxels: dict
    interior: dict
    bounds: np.ndarray | None = None

    @property
    def present(self):
        return sorted(self.voxels)

    def thick(self, ids, share):
        """Whether at least ``share`` of the voxels of ``ids`` (and one) are interior."""
        voxels = sum(self.voxels.get(i, 0) for i in ids)
        inner = sum(self.interior.get(i, 0) for i in ids)
        return inner > 0 and inner >= share * voxels


def label_census(volume: Any) -> Any:
    """The census of a label volume (a ``LayeredVolume`` layer by layer)."""
    layers = getattr(volume, "layers", None)
    if layers is not None:
        counts = [_pass(np.asarray(layer)) for layer in layers]
        voxels, interior = {}, {}
        for seg, (layer, value) in volume.segments.items():
            total, inner, _ = counts[layer]
            if 0 < value < len(total) and total[value] > 0:
                voxels[seg], interior[seg] = int(total[value]), int(inner[value])
        box = _union(c[2] for c in counts)
    else:
        data = label_array(volume)
        values = None
        if data.size and int(data.max()) > MAX_DENSE_LABEL:
            values, inverse = np.unique(data, return_inverse=True)
            data = inverse.reshape(data.shape).astype(np.int64)
        total, inner, box = _pass(data)
        voxels, interior = {}, {}
        for index in np.flatnonzero(total):
            label = int(values[index]) if values is not None else int(index)
            if label > 0:
                voxels[label], interior[label] = int(total[index]), int(inner[index])
    return LabelCensus(voxels, interior, None if box is None else world_box(volume, box))


def _mask(volume, ids):
    layers = getattr(volume, "layers", None)
    if layers is not None:
        return volume.mask(ids)
    data = label_array(volume)
    if len(ids) > 8:
        return np.isin(data, list(ids))
    mask = data == ids[0]
    for label in ids[1:]:
        mask |= data == label
    return mask


def label_bounds(volume: Any, ids: Iterable[int]) -> np.ndarray | None:
    """World box (2, 3) of the voxels of labels ``ids`` (one pass), or None."""
    view, order = _memory_order(_mask(volume, list(ids)))
    along, across = view.any(axis=(1, 2)), view.any(axis=0)
    spans = [np.flatnonzero(along), np.flatnonzero(across.any(axis=1)),
             np.flatnonzero(across.any(axis=0))]
    if spans[0].size == 0:
        return None
    box: list[Any] = [None] * 3
    for k, axis in enumerate(order):
        box[axis] = (int(spans[k][0]), int(spans[k][-1]) + 1)
    return world_box(volume, box)


def labels_in_front(volume: Any, box: Any, direction: Any) -> Any:
    """Label ids of the voxels between the viewer and ``box`` (a world box), the viewer
    looking along ``direction`` (world): sampled every half voxel along five sight lines,
    through the box's centre and halfway out to its sides."""
    direction = np.asarray(direction, dtype=np.float64)
    to_index = np.linalg.inv(volume.index_to_world())
    step = to_index[:3, :3] @ -direction          # towards the eye, in index units
    step *= 0.5 / np.abs(step).max()
    centre, half = 0.5 * (box[0] + box[1]), 0.25 * (box[1] - box[0])
    across = [a for a in range(3) if abs(direction[a]) < 0.5]
    starts = [centre]
    for a in across:
        for sign in (-1.0, 1.0):
            p = centre.copy()
            p[a] += sign * half[a]
            starts.append(p)
    shape = np.array(volume.shape)
    layers = getattr(volume, "layers", None)
    owner = ({(layer, value): seg for seg, (layer, value) in volume.segments.items()}
             if layers is not None else None)
    found: set[Any] = set()
    for start in starts:
        first = to_index[:3, :3] @ start + to_index[:3, 3]
        ijk = np.rint(first + np.arange(int(2 * shape.max()) + 2)[:, None] * step)
        ijk = ijk[np.all((ijk >= 0) & (ijk < shape), axis=1)].astype(np.int64)
        if layers is not None:
            for layer in range(layers.shape[0]):
                values = layers[layer][tuple(ijk.T)]
                found.update(owner.get((layer, int(v))) for v in np.unique(values)  # type: ignore[union-attr]
                             if v > 0)
        else:
            found.update(int(v) for v in np.unique(np.asarray(volume.data)[tuple(ijk.T)])
                         if v > 0)
    found.discard(None)
    return found
