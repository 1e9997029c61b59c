"""A procedural neck: a label volume with an exact analytic surface for every structure.

Each structure is a union of spheres, capsules (line segments swept by a
sphere) and rounded boxes, whose signed distance functions are exact, so a
surface extracted from the voxelised labels can be compared with the true
one.  The union's distance (minimum of the parts) is exact outside and
where one part dominates; at the few junctions of parts it underestimates
the depth inside by less than the overlap.

Sizes and positions follow adult anatomy at the level C3-C7 (mm; world
x = patient left, y = posterior, z = superior, origin in the midline at the
lower end of the volume), and the grid has CT-like anisotropic spacing, so
the binary labels show the stair artefacts of a real segmentation.
"""

import sys
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .volume import Volume

SPACING_MM = (0.9, 0.9, 3.0)
ORIGIN_MM = (-63.0, -54.0, 1.5)
SHAPE = (141, 131, 36)


# -- exact signed distance functions ---------------------------------------------------
def sphere(center, radius):
    c = np.asarray(center, dtype=np.float64)

    def sdf(p):
        return np.linalg.norm(p - c, axis=-1) - radius
    return sdf


def capsule(a, b, radius):
    a = np.asarray(a, dtype=np.float64)
    ab = np.asarray(b, dtype=np.float64) - a
    length2 = float(ab @ ab)

    def sdf(p):
        t = np.clip(((p - a) @ ab) / length2, 0.0, 1.0)
        return np.linalg.norm(p - a - t[..., None] * ab, axis=-1) - radius
    return sdf


def tube(points, radius):
    """A polyline swept by a sphere: the union of its segments' capsules."""
    return union(*[capsule(p, q, radius) for p, q in zip(points[:-1], points[1:])])


def rounded_box(center, half_size, rounding):
    """A box of half extents ``half_size`` whose edges are rounded by ``rounding``."""
    c = np.asarray(center, dtype=np.float64)
    inner = np.asarray(half_size, dtype=np.float64) - rounding

    def sdf(p):
        q = np.abs(p - c) - inner
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        return outside + np.minimum(q.max(axis=-1), 0.0) - rounding
    return sdf


def union(*parts):
    def sdf(p):
        return np.min([f(p) for f in parts], axis=0)
    return sdf


def mirrored(make):
    """The union of a left-side structure ``make(s)`` with s = +1 and its mirror s = -1."""
    return union(make(1.0), make(-1.0))


# -- the anatomy --------------------------------------------------------------------
@dataclass(frozen=True)
class Structure:
    label: int
    name: str
    color: tuple
    role: str
    sdf: object


def _vertebrae():
    parts = []
    for z in (9.0, 27.0, 45.0, 63.0, 81.0, 99.0):  # C7 .. C2, 18 mm pitch
        parts += [
            rounded_box((0.0, 18.0, z), (9.0, 7.5, 6.5), 2.0),            # body
            capsule((8.0, 24.0, z), (0.0, 34.0, z), 2.5),                  # laminae
            capsule((-8.0, 24.0, z), (0.0, 34.0, z), 2.5),
            capsule((0.0, 34.0, z), (0.0, 45.0, z - 5.0), 3.0),           # spinous process
            capsule((9.0, 18.0, z), (23.0, 20.0, z), 2.8),                 # transverse processes
            capsule((-9.0, 18.0, z), (-23.0, 20.0, z), 2.8),
        ]
    return union(*parts)


def _structures():
    return [
        # The soft tissue around everything; it reaches beyond the volume at
        # both ends, so its surface is closed by the padding of marching cubes.
        Structure(1, "soft tissue", (0.95, 0.80, 0.70), "context",
                  rounded_box((0.0, 5.0, 50.0), (56.0, 50.0, 100.0), 30.0)),
        Structure(2, "vertebrae", (0.95, 0.93, 0.85), "context", _vertebrae()),
        Structure(3, "trachea", (0.70, 0.85, 0.95), "context",
                  capsule((0.0, -18.0, -20.0), (0.0, -18.0, 70.0), 8.0)),
        Structure(4, "oesophagus", (0.85, 0.55, 0.50), "context",
                  capsule((3.0, 0.0, -20.0), (3.0, 2.0, 75.0), 6.0)),
        Structure(5, "carotid arteries", (0.85, 0.10, 0.10), "focus", mirrored(lambda s: union(
            capsule((s * 27.0, -8.0, -20.0), (s * 27.5, -7.0, 75.0), 3.5),          # common
            tube([(s * 27.5, -7.0, 75.0), (s * 28.0, -3.0, 95.0), (s * 27.0, 2.0, 120.0)], 2.8),
            tube([(s * 27.5, -7.0, 75.0), (s * 24.0, -13.0, 95.0), (s * 21.0, -18.0, 120.0)],
                 2.2)))),
        Structure(6, "jugular veins", (0.20, 0.30, 0.85), "context", mirrored(
            lambda s: capsule((s * 36.0, -1.0, -20.0), (s * 36.5, 1.0, 120.0), 5.5))),
        Structure(7, "thyroid", (0.80, 0.35, 0.45), "context", union(
            capsule((15.0, -14.0, 18.0), (15.5, -15.0, 50.0), 6.0),
            capsule((-15.0, -14.0, 18.0), (-15.5, -15.0, 50.0), 6.0),
            tube([(-14.0, -20.0, 26.0), (-7.0, -30.0, 26.0), (7.0, -30.0, 26.0),
                  (14.0, -20.0, 26.0)], 3.5))),
        Structure(8, "submandibular glands", (0.85, 0.65, 0.30), "context", mirrored(
            lambda s: capsule((s * 40.0, -28.0, 86.0), (s * 34.0, -20.0, 94.0), 8.0))),
        Structure(9, "sternocleidomastoid", (0.75, 0.30, 0.25), "context", mirrored(
            lambda s: tube([(s * 48.0, 20.0, 110.0), (s * 47.0, -14.0, 55.0),
                            (s * 16.0, -38.0, -10.0)], 5.0))),
        Structure(10, "deep neck muscles", (0.70, 0.35, 0.30), "context", mirrored(
            lambda s: union(capsule((s * 18.0, 40.0, -20.0), (s * 18.0, 40.0, 120.0), 10.0),
                            capsule((s * 36.0, 24.0, -20.0), (s * 35.0, 20.0, 120.0), 5.0)))),
        Structure(11, "lymph nodes", (0.95, 0.75, 0.10), "focus", union(
            *[sphere(c, r) for c, r in (((-45.0, 6.0, 18.0), 3.5), ((-46.0, 6.0, 34.0), 4.5),
                                        ((-45.0, 5.0, 48.0), 4.0), ((-33.0, -16.0, 54.0), 3.0),
                                        ((-14.0, -36.0, 84.0), 4.0), ((45.0, 6.0, 30.0), 3.0))])),
        Structure(12, "tumour", (0.90, 0.15, 0.60), "focus", union(
            sphere((-30.0, -28.0, 68.0), 9.0), sphere((-24.0, -32.0, 78.0), 6.0))),
    ]


STRUCTURES = _structures()
LABELS = {s.label: s.name for s in STRUCTURES}


def structure(key):
    """A structure by label id or name."""
    for s in STRUCTURES:
        if key in (s.label, s.name):
            return s
    raise KeyError(key)


def voxel_centres(shape=SHAPE, spacing=SPACING_MM, origin=ORIGIN_MM):
    axes = [o + s * np.arange(n) for n, s, o in zip(shape, spacing, origin)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)


@lru_cache(maxsize=2)
def _inside(shape, spacing, origin):
    """Per structure, which voxel centres lie inside it (evaluated once per grid)."""
    p = voxel_centres(shape, spacing, origin)
    masks = np.stack([s.sdf(p) < 0.0 for s in STRUCTURES])
    masks.setflags(write=False)
    return masks


def neck_phantom(spacing=SPACING_MM, origin=ORIGIN_MM, shape=SHAPE):
    """The label volume: each voxel takes the label whose structure contains its centre.

    Structures are disjoint by construction, except that everything lies
    inside the soft tissue (label 1), which therefore keeps only what the
    others leave.
    """
    inside = _inside(tuple(shape), tuple(spacing), tuple(origin))
    data = np.zeros(tuple(shape), dtype=np.int16)
    for s, mask in zip(STRUCTURES, inside):  # later (inner) structures overwrite the soft tissue
        data[mask] = s.label
    return Volume(data, spacing=spacing, origin=origin, name="neck phantom",
                  source="phantom:neck", labels=dict(LABELS))


def overlap_voxels(shape=SHAPE, spacing=SPACING_MM, origin=ORIGIN_MM):
    """Voxel centres inside two structures other than the soft tissue (0 by design)."""
    inside = _inside(tuple(shape), tuple(spacing), tuple(origin))
    return int(np.count_nonzero(inside[1:].sum(axis=0) > 1))


def outside_body_voxels(shape=SHAPE, spacing=SPACING_MM, origin=ORIGIN_MM):
    """Voxel centres of a structure lying outside the soft tissue (0 by design)."""
    inside = _inside(tuple(shape), tuple(spacing), tuple(origin))
    return int(np.count_nonzero(~inside[0] & inside[1:].any(axis=0)))


def ground_truth(key, volume):
    """The analytic surface of a structure as marching cubes of ``volume`` must see it.

    Structures leaving the volume are cut where the padding closes them: at
    the outer faces of the border voxels (half a voxel beyond their centres).
    ``key`` 1 (the soft tissue) stands for the skin, the surface of all labels.
    """
    sdf = structure(key).sdf
    box = volume.world_bounds()
    half_voxel = 0.5 * np.abs(volume.spacing)
    lo, hi = box[0] - half_voxel, box[1] + half_voxel
    inside_box = rounded_box(0.5 * (lo + hi), 0.5 * (hi - lo), 0.0)

    def clipped(p):
        return np.maximum(sdf(p), inside_box(p))
    return clipped


def main(argv=None):
    """``python -m pystipple.volumes.neck_phantom OUT.nii.gz``: write the phantom as a NIfTI label map.

    The phantom is built in LPS; ``write_nifti`` stores its affine as RAS+,
    so ITK-SNAP, 3D Slicer and nibabel show the same patient sides.
    """
    from .readers import write_nifti

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m pystipple.volumes.neck_phantom OUT.nii[.gz]", file=sys.stderr)
        return 2
    write_nifti(neck_phantom(), args[0])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
