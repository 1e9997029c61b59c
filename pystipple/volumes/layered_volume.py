"""Segments that may overlap: label layers stacked, each segment a (layer, value) pair.

3D Slicer stores overlapping segments in several 3-D label layers; a
TotalSegmentator folder's masks may overlap as well.  A ``LayeredVolume`` keeps
the layers and answers a segment's mask, so one voxel can belong to several
segments; ``data`` is the first layer (what the ``Volume`` checks see).
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .volume import Volume


@dataclass
class LayeredVolume(Volume):
    """``layers[l, i, j, k]`` holds label values; ``segments`` maps id -> (layer, value)."""

    layers: np.ndarray = None  # type: ignore[assignment]  # made in __post_init__
    segments: dict = field(default_factory=dict)

    def __post_init__(self):
        layers = np.asarray(self.layers)
        where = self.source or self.name
        if layers.ndim != 4 or layers.shape[0] < 1:
            raise InputError(f"expected layers of shape (L, I, J, K), got {layers.shape}", where,
                             "data")
        self.data = layers[0]
        super().__post_init__()
        self.layers = layers
        for seg_id, (layer, _value) in self.segments.items():
            if not 0 <= layer < layers.shape[0]:
                raise InputError(f"segment {seg_id} is in layer {layer}, but the file has "
                                 f"{layers.shape[0]}", where, "layer")

    def mask(self, ids):
        """Voxels that belong to any of the segments ``ids``."""
        out = np.zeros(self.layers.shape[1:], dtype=bool)
        for seg_id in ids:
            layer, value = self.segments[seg_id]
            out |= self.layers[layer] == value
        return out

    def present_ids(self):
        """Segment ids with at least one voxel."""
        return [s for s, (layer, value) in sorted(self.segments.items())
                if np.any(self.layers[layer] == value)]


def stack_masks(masks, max_id):
    """Put binary masks ((id, bool array) pairs, read one at a time) in as few label layers
    as keep them apart.

    Returns ``(layers, segments)``; a mask goes into the first layer it does
    not overlap, with its id as the value, so only the layers stay in memory.
    """
    shape = {}

    def boxed():
        for seg_id, mask in masks:
            shape.setdefault("grid", mask.shape)
            box = _bounding_box(mask)
            if box is not None:
                yield seg_id, box, mask[box]

    return stack_boxed_masks(boxed(), None, max_id, shape)


def stack_boxed_masks(masks, shape, max_id, _shape_of=None):
    """``stack_masks`` for masks given inside their boxes: (id, box slices, bool array of
    the box's shape) triples on a grid of ``shape``."""
    dtype = np.uint8 if max_id < 256 else np.uint16
    layers, segments = [], {}
    for seg_id, box, inside in masks:
        if not np.any(inside):
            continue
        for index, layer in enumerate(layers):
            part = layer[box]
            if not np.any(part[inside]):
                part[inside] = seg_id
                segments[seg_id] = (index, seg_id)
                break
        else:
            layer = np.zeros(shape if shape is not None else _shape_of["grid"], dtype=dtype)
            layer[box][inside] = seg_id
            layers.append(layer)
            segments[seg_id] = (len(layers) - 1, seg_id)
    if not layers:
        return None, {}
    return np.stack(layers), segments


def _bounding_box(mask):
    """Slices around a mask's true voxels, or None when it has none."""
    box = []
    for axis in range(3):
        hit = np.flatnonzero(mask.any(axis=tuple(a for a in range(3) if a != axis)))
        if hit.size == 0:
            return None
        box.append(slice(int(hit[0]), int(hit[-1]) + 1))
    return tuple(box)
