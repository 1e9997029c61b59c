"""Where each label lies: every label's bounding box from one pass over a label volume.

A structure's surface is made inside its labels' box (padded by what the
filters reach), so the cost grows with the surfaces, not with labels times
volume.  ``scipy.ndimage.find_objects`` visits the volume once for all labels;
a volume of overlapping segments (``LayeredVolume``) is visited once per layer.
The boxes also say which labels are present, in place of ``np.unique``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..extras import require

Box = tuple[tuple[int, int], tuple[int, int], tuple[int, int]]  # [start, stop) per axis
# Above this largest id find_objects' table of slices costs more than the pass itself.
MAX_DIRECT_ID = 1 << 20


@dataclass(frozen=True)
class LabelBoxes:
    """``boxes``: label id -> its voxels' bounding box, for the ids present in a volume."""

    shape: tuple[int, int, int]
    boxes: dict[int, Box] = field(default_factory=dict)

    def __post_init__(self):
        if len(self.shape) != 3 or min(self.shape) < 1:
            raise InputError(f"expected a 3-D shape, got {self.shape}", "label boxes", "shape")
        for label, box in self.boxes.items():
            if len(box) != 3 or any(not 0 <= a < b <= n for (a, b), n in zip(box, self.shape)):
                raise InputError(f"box {box} of label {label} is empty or leaves the volume "
                                 f"{self.shape}", "label boxes", "boxes")

    def present(self) -> list[int]:
        return sorted(self.boxes)

    def union(self, ids) -> Box | None:
        """The box around the labels ``ids`` that are present, or None when none is."""
        found = [self.boxes[i] for i in ids if i in self.boxes]
        if not found:
            return None
        return tuple((min(b[a][0] for b in found), max(b[a][1] for b in found))  # type: ignore[return-value]
                     for a in range(3))

    def voxels(self, ids) -> int:
        """How many voxels the union box of ``ids`` holds (a cost estimate)."""
        box = self.union(ids)
        return 0 if box is None else int(np.prod([b - a for a, b in box]))


def integer_labels(volume, where=None, field_name="label"):
    """The volume's label array as integers (no copy when it is integer already).

    Fractional values are refused: a label volume holds whole numbers.
    """
    data = volume.data
    where = where or volume.source or volume.name
    if data.dtype == bool:
        return data.view(np.uint8)
    if np.issubdtype(data.dtype, np.integer):
        return data
    if not np.all(np.isfinite(data)) or np.any(data != np.round(data)):
        raise InputError("labels need an integer label volume, this one holds fractional "
                         "values (use a threshold instead)", where, field_name)
    low, high = float(data.min()), float(data.max())
    for dtype in (np.uint8, np.int16, np.uint16, np.int32, np.int64):
        info = np.iinfo(dtype)
        if info.min <= low and high <= info.max:
            return data.astype(dtype)
    raise InputError(f"label values {low:g}..{high:g} do not fit a 64-bit integer", where,
                     field_name)


def _array_boxes(data, values=None) -> dict[int, Box]:
    """Boxes of the non-zero values of an integer array (of ``values`` only, if given)."""
    ndimage = require("scipy.ndimage", "finding label boxes")
    boxes = {}
    high = int(data.max())
    low = int(data.min())
    if 0 < high <= MAX_DIRECT_ID:
        positive = data if low >= 0 else np.where(data > 0, data, 0)
        # find_objects walks memory in C order; NIfTI arrays come in Fortran order, which
        # is C order of the transpose (ten times faster than striding through them)
        flip = positive.flags.f_contiguous and not positive.flags.c_contiguous
        for index, found in enumerate(ndimage.find_objects(positive.T if flip else positive,
                                                           max_label=high), 1):
            if found is not None and (values is None or index in values):
                box = tuple((s.start, s.stop) for s in found)
                boxes[index] = box[::-1] if flip else box
    # Rare: negative ids, or ids too large for find_objects' table: one pass per id.
    rest: Any = np.unique(data[(data < 0) | (data > MAX_DIRECT_ID)]) if (low < 0 or
                                                                   high > MAX_DIRECT_ID) else []
    for value in rest:
        value = int(value)
        if value == 0 or (values is not None and value not in values):
            continue
        mask = data == value
        boxes[value] = tuple(_extent(mask, axis) for axis in range(3))
    return boxes  # type: ignore[return-value]


def _extent(mask, axis):
    hit = np.flatnonzero(mask.any(axis=tuple(a for a in range(3) if a != axis)))
    return int(hit[0]), int(hit[-1]) + 1


def label_boxes(volume, where=None) -> LabelBoxes:
    """Every present label's box: one ``find_objects`` pass (per layer for overlapping
    segments)."""
    if hasattr(volume, "layers"):
        boxes = {}
        by_layer: dict[Any, Any] = {}
        for seg_id, (layer, value) in volume.segments.items():
            by_layer.setdefault(layer, {})[int(value)] = seg_id
        for layer, values in sorted(by_layer.items()):
            found = _array_boxes(volume.layers[layer], set(values))
            for value, box in found.items():
                boxes[values[value]] = box
        return LabelBoxes(tuple(volume.shape), boxes)
    return LabelBoxes(tuple(volume.shape), _array_boxes(integer_labels(volume, where)))
