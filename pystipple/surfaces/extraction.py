"""Marching cubes (scikit-image) from a label set or an intensity threshold to a world-space Mesh.

The volume is padded by one voxel of background first, so a structure that
touches the border still gives a closed surface; vertices are mapped through
the volume's spacing, direction and origin, and the winding is flipped for
mirrored geometry so normals always point outwards.
"""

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


def extract_surface(volume, labels=None, threshold=None, step=1, name="surface", field=None,
                    allow_missing=False):
    """Marching cubes on ``volume``: of a binary label mask, or of the intensities at ``threshold``.

    ``step`` is scikit-image's step size in voxels (larger: coarser and faster).
    """
    where = volume.source or volume.name
    if (labels is None) == (threshold is None):
        raise InputError("give exactly one of a label or a threshold", where, field or "label")
    if not (isinstance(step, (int, np.integer)) and 1 <= step <= 16):
        raise InputError(f"step must be an integer in [1, 16], got {step!r}", where, "step")
    if labels is not None:
        mask = label_mask(volume, labels, field or "label", allow_missing)
        field_values = mask.astype(np.float32)
        level, background = 0.5, 0.0
    else:
        threshold = float(threshold)
        threshold_mask_level(volume, threshold, field or "threshold")
        field_values = np.nan_to_num(np.asarray(volume.data, dtype=np.float32),
                                     nan=threshold - 1.0)
        level = threshold
        background = min(float(field_values.min()), threshold) - 1.0
    padded = np.pad(field_values, 1, mode="constant", constant_values=background)
    measure = require("skimage.measure", "extracting a surface (marching cubes)")

    try:
        verts, faces, _, _ = measure.marching_cubes(padded, level=level, step_size=int(step),
                                                    allow_degenerate=False)
    except (ValueError, RuntimeError) as exc:
        raise InputError(f"marching cubes found no surface: {exc}", where, field or "label") from None
    if len(faces) == 0:
        raise InputError("marching cubes found no surface", where, field or "label")
    verts = verts - 1.0  # undo the padding: back to the volume's own indices
    m = volume.index_to_world()
    world = verts @ m[:3, :3].T + m[:3, 3]
    faces = faces.astype(np.int64)
    # scikit-image winds triangles inward (clockwise seen from outside) for an
    # object brighter than its surroundings; a mirrored index-to-world map turns
    # that around once more.
    if not volume.is_mirrored():
        faces = faces[:, ::-1]
    return Mesh(world, np.ascontiguousarray(faces), name=name, source=where)
