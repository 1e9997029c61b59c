"""The surface extraction of before issue 23, on the whole volume: the reference that the
box-wise extraction must equal (same cells visited, so the same surface)."""

import numpy as np

from pystipple.errors import InputError
from pystipple.extras import require
from pystipple.geometry.mesh import Mesh
from pystipple.surfaces.extraction import label_mask, threshold_mask_level


def whole_volume_surface(volume, labels=None, threshold=None, step=1, name="surface", field=None,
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
