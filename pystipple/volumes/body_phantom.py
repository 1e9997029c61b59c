"""A procedural whole-body label map with TotalSegmentator's 117 class names.

The benchmark case of issue 23: organs, vessels, bones and muscles from the
thighs to the vertex, at 1.5 mm a 333 x 333 x 600 grid (about 66 M voxels),
the size of a TotalSegmentator body CT.  Shapes are unions of deformed
ellipsoids, tapered tubes, rounded boxes and shells, placed after adult
anatomy and jittered by a seed; the binary labels show the stair steps of a
real segmentation.  Each part is evaluated only inside its own bounding box,
so the whole map takes seconds.  It is a load test with plausible shapes, not
an anatomical reference (``neck_phantom`` has the analytic surfaces).

World frame LPS (x = patient left, y = posterior, z = superior), mm; the
volume spans x, y in [-250, 250) and z in [0, 900).  Later structures are
painted over earlier ones (organs over muscles, vessels over organs).

``python -m pystipple.volumes.body_phantom OUT.nii.gz [--spacing MM] [--seed N]``
writes it as a NIfTI with the label table in a Caret XML header extension,
as TotalSegmentator's multilabel output does.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Callable
from xml.sax.saxutils import escape

import numpy as np

from .volume import Volume

EXTENT_MM = (499.5, 499.5, 900.0)
LOW_MM = (-249.75, -249.75, 0.0)
SPACING_MM = 1.5
SMALL_SPACING_MM = 7.5  # the tests' version: 67 x 67 x 120

# TotalSegmentator v2 "total" task, ids and names in its order.
_NAMES = (
    ["spleen", "kidney_right", "kidney_left", "gallbladder", "liver", "stomach", "pancreas",
     "adrenal_gland_right", "adrenal_gland_left", "lung_upper_lobe_left",
     "lung_lower_lobe_left", "lung_upper_lobe_right", "lung_middle_lobe_right",
     "lung_lower_lobe_right", "esophagus", "trachea", "thyroid_gland", "small_bowel",
     "duodenum", "colon", "urinary_bladder", "prostate", "kidney_cyst_left",
     "kidney_cyst_right", "sacrum", "vertebrae_S1"]
    + [f"vertebrae_L{i}" for i in range(5, 0, -1)]
    + [f"vertebrae_T{i}" for i in range(12, 0, -1)]
    + [f"vertebrae_C{i}" for i in range(7, 0, -1)]
    + ["heart", "aorta", "pulmonary_vein", "brachiocephalic_trunk", "subclavian_artery_right",
       "subclavian_artery_left", "common_carotid_artery_right", "common_carotid_artery_left",
       "brachiocephalic_vein_left", "brachiocephalic_vein_right", "atrial_appendage_left",
       "superior_vena_cava", "inferior_vena_cava", "portal_vein_and_splenic_vein",
       "iliac_artery_left", "iliac_artery_right", "iliac_vena_left", "iliac_vena_right",
       "humerus_left", "humerus_right", "scapula_left", "scapula_right", "clavicula_left",
       "clavicula_right", "femur_left", "femur_right", "hip_left", "hip_right", "spinal_cord",
       "gluteus_maximus_left", "gluteus_maximus_right", "gluteus_medius_left",
       "gluteus_medius_right", "gluteus_minimus_left", "gluteus_minimus_right",
       "autochthon_left", "autochthon_right", "iliopsoas_left", "iliopsoas_right", "brain",
       "skull"]
    + [f"rib_left_{i}" for i in range(1, 13)] + [f"rib_right_{i}" for i in range(1, 13)]
    + ["sternum", "costal_cartilages"])
LABELS = {i: name for i, name in enumerate(_NAMES, 1)}
IDS = {name: i for i, name in LABELS.items()}

# Colours by kind, for the label table (the file records them as TotalSegmentator's does).
_KIND_COLORS = {"bone": (0.93, 0.89, 0.78), "artery": (0.80, 0.15, 0.15),
                "vein": (0.20, 0.30, 0.80), "muscle": (0.72, 0.38, 0.30),
                "lung": (0.75, 0.85, 0.95), "organ": (0.85, 0.55, 0.45),
                "nerve": (0.95, 0.85, 0.35)}


def kind(name: str) -> str:
    """What a class is: bone, artery, vein, muscle, lung, nerve or organ (for colours)."""
    if name.startswith(("vertebrae", "rib", "humerus", "scapula", "clavicula", "femur", "hip",
                        "sacrum", "skull", "sternum", "costal")):
        return "bone"
    if name.startswith(("aorta", "brachiocephalic_trunk", "subclavian", "common_carotid",
                        "iliac_artery")):
        return "artery"
    if "vein" in name or "vena" in name:
        return "vein"
    if name.startswith(("gluteus", "autochthon", "iliopsoas")):
        return "muscle"
    if name.startswith("lung"):
        return "lung"
    if name == "spinal_cord":
        return "nerve"
    return "organ"


COLORS = {i: _KIND_COLORS[kind(name)] for i, name in LABELS.items()}


# -- parts: a world box and an inside test on broadcast coordinates ------------------
@dataclass(frozen=True)
class Part:
    low: np.ndarray
    high: np.ndarray
    inside: Callable  # (x, y, z) broadcastable float32 arrays -> bool array


def _v(p):
    return np.asarray(p, dtype=np.float64)


def ellipsoid(center, radii, rotation=None, bumps=()):
    """A deformed ellipsoid: |R^T (p - c) / r| < 1 + sum of low-frequency waves."""
    c, r = _v(center), _v(radii)
    rot = np.eye(3) if rotation is None else _v(rotation)
    amp = sum(b[0] for b in bumps)
    half = np.sqrt(((rot * r[None, :]) ** 2).sum(axis=1)) * (1.0 + amp)
    # Python floats keep the float32 grids float32 (NumPy scalars would promote them).
    cf, m = c.tolist(), (rot / r[None, :]).tolist()

    def inside(x, y, z):
        d = (x - cf[0], y - cf[1], z - cf[2])
        q = [d[0] * m[0][a] + d[1] * m[1][a] + d[2] * m[2][a] for a in range(3)]
        rho = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
        limit = 1.0
        for a, w, phase in bumps:
            limit = limit + a * np.sin(w[0] * q[0] + w[1] * q[1] + w[2] * q[2] + phase)
        return rho < limit
    return Part(c - half, c + half, inside)


def capsule(a, b, ra, rb=None):
    """A segment swept by a sphere whose radius goes from ``ra`` at a to ``rb`` at b."""
    a, b = _v(a), _v(b)
    rb = ra if rb is None else rb
    ab = b - a
    length2 = max(float(ab @ ab), 1e-12)
    big = max(ra, rb)
    af, abf, ra, rb = a.tolist(), ab.tolist(), float(ra), float(rb)

    def inside(x, y, z):
        d = (x - af[0], y - af[1], z - af[2])
        t = np.clip((d[0] * abf[0] + d[1] * abf[1] + d[2] * abf[2]) / length2, 0.0, 1.0)
        e = [d[i] - t * abf[i] for i in range(3)]
        radius = ra + (rb - ra) * t
        return e[0] * e[0] + e[1] * e[1] + e[2] * e[2] < radius * radius
    return Part(np.minimum(a, b) - big, np.maximum(a, b) + big, inside)


def tube(points, radii):
    """A polyline swept by a sphere (radius per point, or one for all): capsules."""
    points = [_v(p) for p in points]
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), (len(points),))
    return [capsule(p, q, ra, rb) for p, q, ra, rb in
            zip(points[:-1], points[1:], radii[:-1], radii[1:])]


def rounded_box(center, half, rounding, rotation=None):
    c, h = _v(center), _v(half)
    rot = np.eye(3) if rotation is None else _v(rotation)
    inner = h - rounding
    extent = np.abs(rot) @ h

    def inside(x, y, z):
        d = (x - c[0], y - c[1], z - c[2])
        q = [np.abs(d[0] * rot[0, a] + d[1] * rot[1, a] + d[2] * rot[2, a]) - inner[a]
             for a in range(3)]
        outside = sum(np.maximum(v, 0.0) ** 2 for v in q)
        return (outside < rounding * rounding) & (np.maximum(np.maximum(q[0], q[1]), q[2])
                                                  < rounding)
    return Part(c - extent, c + extent, inside)


def shell(center, radii, thickness, rotation=None, keep=None):
    """The wall of an ellipsoid, ``thickness`` thick; ``keep(x, y, z)`` cuts it further."""
    outer = ellipsoid(center, radii, rotation)
    inner = ellipsoid(center, _v(radii) - thickness, rotation)

    def inside(x, y, z):
        hit = outer.inside(x, y, z) & ~inner.inside(x, y, z)
        return hit if keep is None else hit & keep(x, y, z)
    return Part(outer.low, outer.high, inside)


def cut(part, point, normal):
    """``part`` where (p - point) . normal > 0."""
    p, n = _v(point), _v(normal)

    def inside(x, y, z):
        side = (x - p[0]) * n[0] + (y - p[1]) * n[1] + (z - p[2]) * n[2]
        return part.inside(x, y, z) & (side > 0.0)
    return Part(part.low, part.high, inside)


def rotation_z(degrees):
    t = np.radians(degrees)
    return np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0, 0, 1.0]])


def rotation_x(degrees):
    t = np.radians(degrees)
    return np.array([[1.0, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])


# -- the anatomy --------------------------------------------------------------------
class _Jitter:
    """Seeded small changes of place and size, and the waves that make organs lumpy."""

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)

    def at(self, p, mm=3.0):
        return _v(p) + self.rng.uniform(-mm, mm, 3)

    def size(self, r, fraction=0.05):
        return _v(r) * (1.0 + self.rng.uniform(-fraction, fraction, np.shape(r)))

    def bumps(self, count=3, amplitude=0.06):
        return tuple((float(amplitude / count * self.rng.uniform(0.5, 1.5)),
                      tuple(self.rng.normal(0, 2.5, 3).tolist()),
                      float(self.rng.uniform(0, 2 * np.pi))) for _ in range(count))


def _levels():
    """Vertebra name -> (body centre, body half size, pedicle-to-canal depth)."""
    levels = {"S1": ((0.0, 45.0, 262.0), (22.0, 16.0, 12.0))}
    for n, i in enumerate(range(5, 0, -1)):
        levels[f"L{i}"] = ((0.0, 35.0 + 2.0 * n, 296.0 + 34.0 * n), (24.0, 17.0, 13.0))
    for n, i in enumerate(range(12, 0, -1)):
        y = 48.0 + 14.0 * np.sin(np.pi * n / 11.0)  # the thoracic kyphosis
        levels[f"T{i}"] = ((0.0, y, 463.0 + 21.0 * n), (18.0 - 0.4 * n, 14.0 - 0.3 * n, 8.5))
    for n, i in enumerate(range(7, 0, -1)):
        levels[f"C{i}"] = ((0.0, 40.0 - 2.0 * n, 712.0 + 14.0 * n), (11.0, 8.0, 5.5))
    return levels


def _vertebra(center, half):
    cx, cy, cz = center
    hx, hy, hz = half
    back = cy + hy
    canal = 0.55 * hx + 4.0
    return [rounded_box(center, half, min(3.0, hz - 0.5)),
            *tube([(canal, back - 2.0, cz), (0.6 * canal, back + canal, cz),
                   (0.0, back + 1.4 * canal, cz)], 0.22 * hx + 1.5),
            *tube([(-canal, back - 2.0, cz), (-0.6 * canal, back + canal, cz),
                   (0.0, back + 1.4 * canal, cz)], 0.22 * hx + 1.5),
            capsule((0.0, back + 1.4 * canal, cz), (0.0, back + 1.4 * canal + 2.0 * hy,
                                                       cz - hz), 0.18 * hx + 1.5),
            capsule((canal, back, cz), (canal + 1.1 * hx, back + 4.0, cz), 0.15 * hx + 1.8),
            capsule((-canal, back, cz), (-canal - 1.1 * hx, back + 4.0, cz), 0.15 * hx + 1.8)]


def _rib(side, level, spine, j):
    """Rib ``level`` (1..12) on ``side`` (+1 left): an arc from the spine round the chest."""
    (_, sy, sz), (hx, _, _) = spine
    a = [62, 85, 105, 120, 130, 136, 138, 136, 132, 126, 118, 108][level - 1]
    end = [2.3, 2.4, 2.45, 2.5, 2.5, 2.5, 2.45, 2.35, 2.2, 2.05, 1.5, 1.2][level - 1]
    b = 72.0 + 3.0 * min(level, 7)
    centre_y = sy + 12.0 - b
    theta = np.linspace(0.35, end, 12)
    drop = 55.0 + 2.0 * level
    points = [j.at((side * (hx + 8.0 + a * np.sin(t) * 0.92), centre_y + b * np.cos(t),
                    sz - drop * (t - 0.35) / 2.2), 1.0) for t in theta]
    return tube(points, 4.5 + 0.05 * level), points[-1]


def anatomy(seed=0):
    """``[(label id, [Part, ...]), ...]`` in painting order (later parts win)."""
    j = _Jitter(seed)
    out = []

    def add(name, *parts):
        flat = []
        for p in parts:
            flat.extend(p if isinstance(p, list) else [p])
        out.append((IDS[name], flat))

    sides = (("left", 1.0), ("right", -1.0))
    levels = _levels()
    # muscles first: organs and bones are painted over them
    for name, s in sides:
        add(f"gluteus_maximus_{name}", ellipsoid(j.at((s * 78, 92, 165)), j.size((58, 34, 72)),
                                                  rotation_z(s * 12), j.bumps()))
        add(f"gluteus_medius_{name}", ellipsoid(j.at((s * 102, 50, 238)), j.size((36, 30, 52)),
                                                 rotation_z(-s * 20), j.bumps()))
        add(f"gluteus_minimus_{name}", ellipsoid(j.at((s * 108, 28, 214)), j.size((22, 20, 34)),
                                                  rotation_z(-s * 20), j.bumps()))
        add(f"iliopsoas_{name}", tube([j.at((s * 30, 40, 440)), j.at((s * 48, 30, 330)),
                                       j.at((s * 70, -8, 205)), j.at((s * 92, -2, 112))],
                                      [10, 17, 19, 12]))
        spine_path = [(s * 32, levels[k][0][1] + levels[k][1][1] + 38, levels[k][0][2])
                      for k in ("S1", "L4", "L2", "T12", "T9", "T6", "T3", "C7")]
        add(f"autochthon_{name}", tube([j.at(p, 2.0) for p in spine_path],
                                       [20, 24, 24, 21, 17, 15, 13, 10]))
    # lungs, carved later by the heart, vessels and airways
    for name, s in sides:
        centre = j.at((s * 78, 18, 612))
        lung = cut(ellipsoid(centre, j.size((64, 88, 128)), None, j.bumps(2, 0.04)),
                   (s * 14, 0, 0), (s, 0, 0))
        fissure = (0.0, -1.0, 1.3)  # oblique: from posterior-superior to anterior-inferior
        if s > 0:
            add("lung_lower_lobe_left", cut(lung, centre, (0.0, 1.0, -1.3)))
            add("lung_upper_lobe_left", cut(lung, centre, fissure))
        else:
            add("lung_lower_lobe_right", cut(lung, centre, (0.0, 1.0, -1.3)))
            upper = cut(lung, centre, fissure)
            add("lung_middle_lobe_right", cut(upper, centre + (0, 0, 14), (0, 0, -1)))
            add("lung_upper_lobe_right", cut(upper, centre + (0, 0, 14), (0, 0, 1)))
    # abdominal organs
    add("liver", cut(ellipsoid(j.at((-62, -8, 505)), j.size((98, 78, 72)), rotation_z(-10),
                               j.bumps(4, 0.08)), (40, 0, 420), (-0.45, 0.0, 1.0)))
    add("spleen", ellipsoid(j.at((95, 52, 505)), j.size((24, 46, 54)), rotation_z(35),
                            j.bumps()))
    for name, s in sides:
        z = 412.0 if s > 0 else 396.0
        add(f"kidney_{name}", ellipsoid(j.at((s * 74, 48, z)), j.size((28, 24, 54)),
                                        rotation_z(s * 25) @ rotation_x(-12), j.bumps(2, 0.04)))
        add(f"kidney_cyst_{name}", ellipsoid(j.at((s * 99, 52, z + 16), 1.0), (7, 7, 7)))
        add(f"adrenal_gland_{name}", ellipsoid(j.at((s * 50, 44, z + 62), 1.5), (12, 5, 17),
                                               rotation_z(s * 30)))
    add("gallbladder", ellipsoid(j.at((-48, -58, 452)), j.size((13, 13, 32)), rotation_x(30)))
    add("stomach", tube([j.at(p) for p in ((28, -8, 548), (62, -25, 515), (58, -55, 470),
                                           (22, -62, 448), (-8, -52, 452))], [28, 32, 26, 18, 12]))
    add("pancreas", tube([j.at(p) for p in ((-22, -22, 446), (18, -6, 462), (58, 20, 478),
                                            (86, 36, 490))], [15, 11, 10, 8]))
    add("duodenum", tube([j.at(p) for p in ((-8, -52, 452), (-38, -38, 446), (-46, -22, 418),
                                            (-30, -20, 398), (0, -20, 398), (22, -14, 410))], 11))
    add("colon", tube([j.at(p) for p in ((-88, -38, 248), (-96, -28, 330), (-94, -30, 405),
                                         (-78, -62, 432), (0, -98, 424), (88, -45, 460),
                                         (98, -18, 380), (94, -20, 290), (42, -58, 226),
                                         (0, -22, 198), (0, 30, 150))],
                      [24, 22, 21, 18, 17, 17, 16, 16, 15, 15, 14]))
    add("small_bowel", tube(_coil(j), 11.5))
    add("urinary_bladder", ellipsoid(j.at((0, -62, 140)), j.size((40, 30, 30)), None,
                                     j.bumps(2, 0.04)))
    add("prostate", ellipsoid(j.at((0, -36, 108)), (17, 13, 15)))
    add("esophagus", tube([j.at(p, 1.0) for p in ((0, 12, 790), (4, 22, 650), (18, 4, 560),
                                                  (28, -8, 548))], 7))
    add("trachea", tube([(0, -22, 805), (0, -10, 690), (0, -6, 655)], 9),
        tube([(0, -6, 655), (32, 2, 628)], [8, 6]), tube([(0, -6, 655), (-32, 2, 630)], [8, 6]))
    add("thyroid_gland", ellipsoid((15, -28, 762), (8, 8, 20)),
        ellipsoid((-15, -28, 762), (8, 8, 20)), capsule((15, -32, 752), (-15, -32, 752), 4))
    # the heart and great vessels
    add("heart", ellipsoid(j.at((14, -42, 588)), j.size((60, 50, 64)),
                           rotation_z(-30) @ rotation_x(20), j.bumps(2, 0.05)))
    add("atrial_appendage_left", ellipsoid((56, -48, 628), (15, 10, 12), rotation_z(20)))
    add("aorta", tube([(6, -32, 612), (2, -32, 680), (10, -2, 702), (20, 30, 684),
                       (18, 34, 600), (10, 24, 450), (4, 18, 332)], [14, 14, 13, 12, 12, 11, 10]))
    add("pulmonary_vein", tube([(55, 2, 608), (16, -8, 598), (-55, 2, 606)], 6))
    add("brachiocephalic_trunk", tube([(4, -22, 700), (-18, -12, 732)], [7, 6]))
    add("subclavian_artery_right", tube([(-18, -12, 732), (-60, -4, 748), (-125, 6, 736)], 5))
    add("subclavian_artery_left", tube([(16, 10, 704), (42, 4, 742), (125, 6, 736)], 5))
    add("common_carotid_artery_right", tube([(-18, -12, 732), (-26, -10, 830)], 4))
    add("common_carotid_artery_left", tube([(8, -6, 704), (26, -10, 830)], 4))
    add("brachiocephalic_vein_left", tube([(62, -12, 732), (12, -26, 716), (-20, -28, 700)], 7))
    add("brachiocephalic_vein_right", tube([(-52, -12, 732), (-20, -28, 700)], 7))
    add("superior_vena_cava", tube([(-20, -28, 700), (-20, -30, 628)], 10))
    add("inferior_vena_cava", tube([(-22, 18, 330), (-26, 14, 450), (-26, 2, 548),
                                    (-14, -24, 578)], [11, 12, 13, 12]))
    add("portal_vein_and_splenic_vein", tube([(-42, -12, 472), (0, 0, 464), (50, 26, 480),
                                              (88, 46, 496)], [8, 7, 6, 6]))
    for name, s in sides:
        add(f"iliac_artery_{name}", tube([(4, 18, 332), (s * 40, 4, 272), (s * 70, -18, 182),
                                          (s * 86, -28, 96)], [8, 7, 6, 5]))
        add(f"iliac_vena_{name}", tube([(-22, 26, 330), (s * 38, 18, 270), (s * 66, -4, 180),
                                        (s * 82, -16, 96)], [9, 8, 7, 6]))
    # bones
    add("sacrum", rounded_box(j.at((0, 58, 214), 1.0), (40, 16, 40), 8, rotation_x(-35)))
    for level, (centre, half) in levels.items():
        add(f"vertebrae_{level}", _vertebra(j.at(centre, 0.8), half))
    ends = {}
    for name, s in sides:
        for level in range(1, 13):
            spine = levels[f"T{level}"]
            parts, end = _rib(s, level, spine, j)
            add(f"rib_{name}_{level}", parts)
            ends[(s, level)] = end
    sternum_z = (705, 560)
    add("sternum", rounded_box((0, -98, 0.5 * sum(sternum_z)), (17, 7, 0.5 * (sternum_z[0]
                                                                          - sternum_z[1])), 5,
                               rotation_x(-12)))
    cartilage = []
    for (s, level), end in ends.items():
        if level <= 10:
            z = sternum_z[0] - (sternum_z[0] - sternum_z[1]) * min(level - 1, 7) / 7.0
            cartilage += tube([end, (s * 16.0, -96.0, z)], 4.0)
    add("costal_cartilages", cartilage)
    for name, s in sides:
        add(f"clavicula_{name}", tube([(s * 12, -48, 738), (s * 80, -36, 748), (s * 150, 4, 752)],
                                      7))
        add(f"scapula_{name}", ellipsoid(j.at((s * 112, 96, 670)), (50, 9, 72), rotation_z(s * 25),
                                         j.bumps(2, 0.05)),
            capsule((s * 100, 100, 722), (s * 150, 40, 745), 7))
        add(f"humerus_{name}", ellipsoid((s * 168, 22, 732), (24, 24, 26)),
            capsule((s * 172, 22, 720), (s * 194, 28, 470), 13, 11))
        add(f"hip_{name}", shell(j.at((s * 72, 34, 205)), (62, 56, 72), 9, rotation_z(s * 20),
                                 keep=lambda x, y, z, s=s: (z > 150.0) & (y > -10.0)),
            tube([(s * 80, 0, 150), (s * 56, -40, 138), (s * 12, -58, 130)], 10),
            tube([(s * 80, 10, 150), (s * 66, 40, 110), (s * 40, 30, 100)], 10),
            ellipsoid((s * 86, 2, 152), (30, 30, 30)))
        add(f"femur_{name}", ellipsoid((s * 88, 2, 150), (22, 22, 22)),
            capsule((s * 88, 2, 150), (s * 118, 12, 132), 14),
            capsule((s * 116, 12, 136), (s * 98, 14, -20), 15, 13))
    add("spinal_cord", tube([(0, levels[k][0][1] + levels[k][1][1] + 12, levels[k][0][2])
                             for k in ("L2", "T12", "T6", "T1", "C4", "C1")] + [(0, 34, 812)], 5))
    add("brain", ellipsoid(j.at((0, 10, 845), 1.0), (63, 80, 56), None, j.bumps(3, 0.03)))
    add("skull", shell((0, 10, 845), (71, 88, 64), 7, keep=lambda x, y, z: z > 800.0),
        rounded_box((0, -20, 792), (45, 40, 14), 8))
    return out


def _coil(j):
    """The small bowel's path: a seeded random walk folded inside the lower abdomen."""
    low, high = np.array([-72.0, -108.0, 228.0]), np.array([72.0, -34.0, 392.0])
    p = np.array([0.0, -70.0, 380.0])
    heading = np.array([1.0, 0.0, 0.0])
    points = [p.copy()]
    for _ in range(90):
        heading = heading + j.rng.normal(0.0, 0.7, 3)
        heading /= np.linalg.norm(heading)
        step = p + 16.0 * heading
        over = (step < low) | (step > high)
        heading[over] *= -1.0
        p = np.clip(p + 16.0 * heading, low, high)
        points.append(p.copy())
    return points


def body_phantom(spacing: float = SPACING_MM, seed: int = 0) -> Volume:
    """The label volume (uint8) at isotropic ``spacing`` mm, the anatomy jittered by ``seed``."""
    spacing = float(spacing)
    if not 0.2 <= spacing <= 50.0:
        raise ValueError(f"spacing must lie in [0.2, 50] mm, got {spacing}")
    shape = tuple(int(round(e / spacing)) for e in EXTENT_MM)
    origin = np.asarray(LOW_MM) + 0.5 * spacing  # voxel centres
    data = np.zeros(shape, dtype=np.uint8)
    axes = [(o + spacing * np.arange(n)).astype(np.float32) for o, n in zip(origin, shape)]
    for label, parts in anatomy(seed):
        for part in parts:
            lo = np.maximum(np.floor((part.low - origin) / spacing).astype(int), 0)
            hi = np.minimum(np.ceil((part.high - origin) / spacing).astype(int) + 1, shape)
            if np.any(hi <= lo):
                continue
            box = tuple(slice(a, b) for a, b in zip(lo, hi))
            x = axes[0][box[0], None, None]
            y = axes[1][None, box[1], None]
            z = axes[2][None, None, box[2]]
            hit = np.broadcast_to(part.inside(x, y, z), tuple(hi - lo))
            data[box][hit] = label
    return Volume(data, spacing=(spacing,) * 3, origin=origin, name="body phantom",
                  source="body phantom", labels=dict(LABELS))


def label_table_xml(labels=None, colors=None) -> bytes:
    """The Caret XML ``LabelTable`` a TotalSegmentator multilabel NIfTI carries (code 0)."""
    labels = LABELS if labels is None else labels
    colors = COLORS if colors is None else colors
    rows = ['<Label Key="0" Red="0" Green="0" Blue="0" Alpha="0"><![CDATA[???]]></Label>']
    for i, name in sorted(labels.items()):
        r, g, b = colors.get(i, (0.8, 0.8, 0.8))
        rows.append(f'<Label Key="{i}" Red="{r:.3f}" Green="{g:.3f}" Blue="{b:.3f}" '
                    f'Alpha="1">{escape(name)}</Label>')
    text = ('<?xml version="1.0" encoding="UTF-8"?>\n<CaretExtension>\n'
            '<VolumeInformation Index="0">\n<LabelTable>\n' + "\n".join(rows)
            + "\n</LabelTable>\n</VolumeInformation>\n</CaretExtension>\n")
    return text.encode("utf-8")


def write_body_phantom(path, spacing: float = SPACING_MM, seed: int = 0):
    """Write the phantom as a NIfTI label map (nibabel) with its label table in the header."""
    from .readers import write_nifti

    return write_nifti(body_phantom(spacing, seed), path,
                       extensions=[(0, label_table_xml())])


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m pystipple.volumes.body_phantom",
                                description="Write the procedural whole-body label map "
                                            "(TotalSegmentator's 117 classes) as NIfTI.")
    p.add_argument("output", help="a .nii or .nii.gz file")
    p.add_argument("--spacing", type=float, default=SPACING_MM,
                   help=f"isotropic voxel size in mm (default {SPACING_MM}: 333 x 333 x 600)")
    p.add_argument("--seed", type=int, default=0, help="jitters the anatomy (default 0)")
    args = p.parse_args(argv)
    write_body_phantom(args.output, args.spacing, args.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
