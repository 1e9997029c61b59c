"""Marching cubes (scikit-image) from a label set or an intensity threshold to a world-space Mesh.

The surface is made inside the structure's bounding box (its labels' boxes
from one ``find_objects`` pass, or the box of the voxels above a threshold),
padded by one voxel: of the volume's own neighbours where there are some,
of background beyond the volume's border, so a structure that touches the
border still gives a closed surface.  The cells marching cubes visits there
are the same as on the whole volume padded by one voxel, so the surface is
the same.  Vertices are mapped through the volume's spacing, direction and
origin, and the winding is flipped for mirrored geometry so normals always
point outwards.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..suggestions import listed
from ..geometry.mesh import Mesh
from ..extras import require


def label_mask(volume, labels, field="label", allow_missing=False):
    """Boolean mask of the voxels whose value is one of ``labels`` (an int or a list).

    With ``allow_missing`` (a range or pattern of a scene) ids absent from the
    volume are dropped, and only a selection with none present is an error.
    A volume of overlapping segments (``mask``/``present_ids``) answers itself.
    """
    ids = [labels] if np.isscalar(labels) else list(labels)
    where = volume.source or volume.name
    if not ids:
        raise InputError("no label ids given", where, field)
    data = volume.data
    layered = hasattr(volume, "present_ids")
    if not layered and not (np.issubdtype(data.dtype, np.integer) or data.dtype == bool):
        if not np.all(np.isfinite(data)) or np.any(data != np.round(data)):
            raise InputError("labels need an integer label volume, this one holds fractional "
                             "values (use a threshold instead)", where, field)
    present = np.asarray(volume.present_ids() if layered else np.unique(data))
    missing = [i for i in ids if i not in present]
    if allow_missing and len(missing) < len(ids):
        ids = [i for i in ids if i in present]
        missing = []
    if missing:
        shown = listed([int(v) for v in present if v != 0], "labels present", one="label present")
        raise InputError(f"label {', '.join(str(m) for m in missing)} does not occur in the "
                         f"volume ({shown})", where, field)
    return volume.mask(ids) if layered else np.isin(data, ids)


def threshold_mask_level(volume, threshold, field="threshold"):
    """Check that some voxel lies above ``threshold`` and some below it."""
    where = volume.source or volume.name
    data = volume.data
    finite = data[np.isfinite(data)] if np.issubdtype(data.dtype, np.floating) else data
    if finite.size == 0:
        raise InputError("the volume holds no finite values", where, field)
    hi, lo = float(finite.max()), float(finite.min())
    if hi <= threshold:
        raise InputError(f"no voxel lies above {threshold:g} (the volume spans "
                         f"{lo:g}..{hi:g})", where, field)


def check_present(volume, ids, boxes, field="label", allow_missing=False):
    """The ids of ``ids`` that occur (``boxes``: the volume's LabelBoxes); the error
    ``label_mask`` gives when some do not (or, with ``allow_missing``, none does)."""
    where = volume.source or volume.name
    if not ids:
        raise InputError("no label ids given", where, field)
    missing = [i for i in ids if i not in boxes.boxes]
    if allow_missing and len(missing) < len(ids):
        return [i for i in ids if i in boxes.boxes]
    if missing:
        shown = listed(boxes.present(), "labels present", one="label present")
        raise InputError(f"label {', '.join(str(m) for m in missing)} does not occur in the "
                         f"volume ({shown})", where, field)
    return list(ids)


def padded_box(box, shape, step=1):
    """``(start, stop)`` per axis of the region marching cubes needs around ``box``, in the
    coordinates of the volume padded by one voxel.

    One voxel more on each side; the start on the whole padded grid's lattice
    of ``step``, the stop where that grid's last cell over the box ends (or at
    the grid's end), so the same cells are visited as on the whole grid.
    """
    region = []
    for (a, b), n in zip(box, shape):
        start = (a // step) * step            # padded index a = voxel a - 1
        stop = start + -(-(b + 1 - start) // step) * step + 1
        region.append((start, min(stop, n + 2)))
    return tuple(region)


def _crop(data, region, fill):
    """``data`` over ``region`` (padded coordinates), ``fill`` beyond the volume."""
    shape = data.shape
    inner = tuple(slice(max(a - 1, 0), min(b - 1, n)) for (a, b), n in zip(region, shape))
    if all(a >= 1 and b <= n + 1 for (a, b), n in zip(region, shape)):
        return data[inner], False
    out = np.full(tuple(b - a for a, b in region), fill, dtype=data.dtype)
    out[tuple(slice(s.start - (a - 1), s.stop - (a - 1)) for s, (a, _) in zip(inner, region))] \
        = data[inner]
    return out, True


def _box_mask(volume, ids, region):
    """The labels ``ids`` inside ``region`` (padded coordinates), a bool mask."""
    if hasattr(volume, "layers"):
        out = np.zeros(tuple(b - a for a, b in region), dtype=bool)
        for seg_id in ids:
            layer, value = volume.segments[seg_id]
            crop, _ = _crop(volume.layers[layer], region, 0)
            out |= crop == value
        return out
    crop, _ = _crop(volume.data, region, 0)
    mask = crop == ids[0] if len(ids) == 1 else np.isin(crop, ids)
    return mask


def _threshold_box(volume, threshold):
    """The box of the voxels at or above ``threshold``, and the background value the
    whole-volume path pads with (below every voxel and the threshold)."""
    data = volume.data
    above = data >= threshold
    box = tuple(_extent_or_none(above, axis) for axis in range(3))
    if np.issubdtype(data.dtype, np.floating):
        finite = np.isfinite(data)
        low = float(np.min(data, where=finite, initial=np.inf))
        if not finite.all():
            if np.isnan(data).any():
                low = min(low, threshold - 1.0)   # NaN reads as below the threshold
            if np.isneginf(data).any():
                low = float(np.finfo(np.float32).min)
        low = float(np.float32(low))
    else:
        low = float(np.float32(data.min()))
    return box, min(low, threshold) - 1.0


def _extent_or_none(mask, axis):
    hit = np.flatnonzero(mask.any(axis=tuple(a for a in range(3) if a != axis)))
    return (int(hit[0]), int(hit[-1]) + 1)


@dataclass(frozen=True, eq=False)
class SurfaceField:
    """What marching cubes runs on: ``values`` (float32, or a bool mask of a label set) over
    a region of the padded volume starting at ``start``, the iso ``level`` and ``step``."""

    values: np.ndarray
    level: float
    start: tuple
    step: int = 1

    def __post_init__(self):
        if not (isinstance(self.values, np.ndarray) and self.values.ndim == 3
                and self.values.dtype in (np.float32, np.bool_)):
            raise InputError("expected a 3-D float32 or bool array", "surface field", "values")
        if len(self.start) != 3:
            raise InputError(f"expected three indices, got {self.start}", "surface field",
                             "start")

    @property
    def voxels(self) -> int:
        return int(self.values.size)


def surface_field(volume: Any, labels: Any = None, threshold: float | None = None, step: int = 1,
                  field: str | None = None, allow_missing: bool = False,
                  boxes: Any = None) -> Any:
    """The region of ``volume`` a structure's marching cubes needs (see ``extract_surface``)."""
    where = volume.source or volume.name
    if (labels is None) == (threshold is None):
        raise InputError("give exactly one of a label or a threshold", where, field or "label")
    if not (isinstance(step, (int, np.integer)) and 1 <= step <= 16):
        raise InputError(f"step must be an integer in [1, 16], got {step!r}", where, "step")
    if labels is not None:
        from ..volumes.label_boxes import label_boxes

        ids = [labels] if np.isscalar(labels) else list(labels)
        if boxes is None:
            boxes = label_boxes(volume, where)
        ids = check_present(volume, ids, boxes, field or "label", allow_missing)
        region = padded_box(boxes.union(ids), volume.shape, int(step))
        values = _box_mask(volume, ids, region)
        level = 0.5
    else:
        threshold = float(threshold)  # type: ignore[arg-type]  # one of labels or threshold
        threshold_mask_level(volume, threshold, field or "threshold")
        box, background = _threshold_box(volume, threshold)
        region = padded_box(box, volume.shape, int(step))
        crop, _ = _crop(volume.data, region, 0)
        values = np.nan_to_num(np.asarray(crop, dtype=np.float32), nan=threshold - 1.0)
        values, _ = _crop_fill(values, region, volume.shape, background)
        level = threshold
    return SurfaceField(np.ascontiguousarray(values), level, tuple(a for a, _ in region),
                        int(step))


def march(surface: Any, index_to_world: np.ndarray, mirrored: bool, name: str = "surface",
          where: str | None = None, field: str = "label") -> Mesh:
    """Marching cubes of a ``SurfaceField``, in world coordinates (``index_to_world``: the
    volume's 4x4 map; ``mirrored``: whether it flips handedness), wound outward."""
    measure = require("skimage.measure", "extracting a surface (marching cubes)")
    values = surface.values.astype(np.float32) if surface.values.dtype == np.bool_ \
        else surface.values
    try:
        verts, faces, _, _ = measure.marching_cubes(values, level=surface.level,
                                                    step_size=surface.step,
                                                    allow_degenerate=False)
    except (ValueError, RuntimeError) as exc:
        raise InputError(f"marching cubes found no surface: {exc}", where, field) from None
    if len(faces) == 0:
        raise InputError("marching cubes found no surface", where, field)
    # back to the volume's own indices: the region's start, less the padding
    verts = verts.astype(np.float64) + (np.asarray(surface.start, dtype=np.float64) - 1.0)
    m = np.asarray(index_to_world, dtype=np.float64)
    world = verts @ m[:3, :3].T + m[:3, 3]
    faces = faces.astype(np.int64)
    # scikit-image winds triangles inward (clockwise seen from outside) for an
    # object brighter than its surroundings; a mirrored index-to-world map turns
    # that around once more.
    if not mirrored:
        faces = faces[:, ::-1]
    return Mesh(world, np.ascontiguousarray(faces), name=name, source=where)


def extract_surface(volume, labels=None, threshold=None, step=1, name="surface", field=None,
                    allow_missing=False, boxes=None):
    """Marching cubes on ``volume``: of a binary label mask, or of the intensities at ``threshold``.

    ``step`` is scikit-image's step size in voxels (larger: coarser and faster).
    ``boxes`` (``volumes.label_boxes.LabelBoxes``), when the caller has them, saves the
    pass over the volume that finds them.
    """
    where = volume.source or volume.name
    surface = surface_field(volume, labels, threshold, step, field, allow_missing, boxes)
    return march(surface, volume.index_to_world(), volume.is_mirrored(), name, where,
                 field or "label")


def _crop_fill(values, region, shape, background):
    """``values`` with the cells beyond the volume set to ``background`` (thresholds pad
    with a value below everything, not with zero)."""
    outside = [(a < 1, b > n + 1) for (a, b), n in zip(region, shape)]
    if not any(lo or hi for lo, hi in outside):
        return values, False
    values = np.array(values, dtype=np.float32)
    for axis, (lo, hi) in enumerate(outside):
        index = [slice(None)] * 3
        if lo:
            index[axis] = slice(0, 1)
            values[tuple(index)] = background
        if hi:
            index[axis] = slice(values.shape[axis] - 1, None)
            values[tuple(index)] = background
    return values, True
