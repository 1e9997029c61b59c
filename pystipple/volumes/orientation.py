"""Patient frames: RAS+ (NIfTI, 3D Slicer) and LPS+ (DICOM, ITK, pystipple's world).

Both are right-handed and differ by a half turn about the superior axis:
x and y change sign, z stays.  The same 4x4 matrix therefore converts
either way (``LPS_FROM_RAS == RAS_FROM_LPS``), and converting an affine
keeps its handedness.
"""

import numpy as np

from ..errors import InputError

FRAMES = ("LPS", "RAS")
LPS_FROM_RAS = np.diag([-1.0, -1.0, 1.0, 1.0])
RAS_FROM_LPS = LPS_FROM_RAS
# The letter each world axis points towards when it increases.
AXIS_LETTERS = {"LPS": ("L", "P", "S"), "RAS": ("R", "A", "S")}
OPPOSITE = {"L": "R", "R": "L", "P": "A", "A": "P", "S": "I", "I": "S"}


def ras_to_lps(affine):
    """An index-to-RAS affine (4x4) as index-to-LPS (or the reverse)."""
    return LPS_FROM_RAS @ np.asarray(affine, dtype=np.float64)


lps_to_ras = ras_to_lps


def points_to_frame(points, source, target="LPS"):
    """(N, 3) points (or normals) given in frame ``source`` expressed in ``target``."""
    for frame in (source, target):
        if frame not in FRAMES:
            raise InputError(f"expected one of {', '.join(FRAMES)}, got {frame!r}", "frame")
    p = np.asarray(points, dtype=np.float64)
    if source == target:
        return p.copy()
    return p * np.array([-1.0, -1.0, 1.0])


def axis_codes(affine, frame="LPS"):
    """The patient direction each index axis runs towards, e.g. ``('R', 'A', 'S')``.

    ``affine`` maps indices to ``frame`` coordinates (3x3 or 4x4).  Its axes
    are first made orthonormal (the nearest rotation), then the largest
    remaining entry repeatedly pairs an index axis with a world axis; for
    RAS affines this gives nibabel's ``aff2axcodes`` letters.
    """
    if frame not in FRAMES:
        raise InputError(f"expected one of {', '.join(FRAMES)}, got {frame!r}", "frame")
    m = np.asarray(affine, dtype=np.float64)[:3, :3]
    u, _, vt = np.linalg.svd(m / np.linalg.norm(m, axis=0, keepdims=True))
    nearest = u @ vt
    free = np.abs(nearest)
    world_of = [None] * 3
    for _ in range(3):
        w, i = np.unravel_index(np.argmax(free), free.shape)
        world_of[i] = w
        free[w, :] = -1.0
        free[:, i] = -1.0
    letters = AXIS_LETTERS[frame]
    return tuple(letters[w] if nearest[w, i] > 0 else OPPOSITE[letters[w]]
                 for i, w in enumerate(world_of))


def volume_axis_codes(volume):
    """Axis codes (LPS letters) of a Volume's index-to-world map."""
    return axis_codes(volume.index_to_world(), "LPS")
