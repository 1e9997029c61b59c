"""Generated segmentations a new user brings: a TotalSegmentator-like folder of masks and an
atlas-like label map with its label table.  Used for the docs' first-picture figures
(``docs/segmentation_figures.py``) and, at a coarse spacing, by the scene-init tests.

* ``write_torso_masks(folder)``: a torso from the pelvis to the neck with 104 structures
  under TotalSegmentator's own class names (``liver``, ``vertebrae_L1``, ``rib_left_3``,
  ``iliopsoas_left``, ...), one ``NAME.nii.gz`` mask per structure as TotalSegmentator
  writes them, plus a ``liver_tumor`` (the name of its ``liver_vessels`` task).
* ``write_brain_atlas(path)``: a 116-label brain parcellation with AAL-like region names
  (``Precentral_L``, ..., ``Vermis_10``) and an ``id name`` table beside it (``atlas.txt``
  beside ``atlas.nii.gz``), as atlases ship them.

Shapes are ellipsoids and tubes at rough adult positions (mm, patient LPS: x left,
y posterior, z superior); they are meant to look like anatomy from the front, not to be
measured.  Each shape is evaluated only inside its own bounding box, so a case builds in
about a second.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


class Canvas:
    """A label grid over a world box (LPS mm) that shapes are painted into, later over
    earlier."""

    def __init__(self, low, high, spacing):
        self.low = np.asarray(low, dtype=np.float64)
        self.spacing = float(spacing)
        self.shape = tuple(int(math.ceil((h - lo) / spacing)) for lo, h in zip(low, high))
        self.data = np.zeros(self.shape, np.uint8)
        self.names = []

    def label(self, name):
        if name not in self.names:
            self.names.append(name)
        return self.names.index(name) + 1

    def _window(self, box_low, box_high):
        lo = np.floor((np.asarray(box_low) - self.low) / self.spacing).astype(int)
        hi = np.ceil((np.asarray(box_high) - self.low) / self.spacing).astype(int) + 1
        lo, hi = np.clip(lo, 0, self.shape), np.clip(hi, 0, self.shape)
        if np.any(hi <= lo):
            return None, None
        axes = [self.low[a] + self.spacing * np.arange(lo[a], hi[a]) for a in range(3)]
        points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        return tuple(slice(a, b) for a, b in zip(lo, hi)), points

    def paint(self, name, shape, only_over=None):
        """Label the voxels inside ``shape`` (``(inside(points), box_low, box_high)``);
        ``only_over``: a label name, to paint only where that label is (lobes of a lung)."""
        inside, box_low, box_high = shape
        window, points = self._window(box_low, box_high)
        if window is None:
            return
        mask = inside(points)
        if only_over is not None:
            mask &= self.data[window] == self.label(only_over)
        self.data[window][mask] = self.label(name)

    def affine_ras(self):
        """The NIfTI affine (RAS+) of this LPS grid: index i runs to the patient's left,
        j to the back, k up."""
        m = np.diag([-self.spacing, -self.spacing, self.spacing, 1.0])
        m[:3, 3] = [-self.low[0], -self.low[1], self.low[2]]
        return m


# -- shapes: (inside(points), box_low, box_high) ---------------------------------------
def ellipsoid(center, radii, where=None):
    c, r = np.asarray(center, float), np.asarray(radii, float)

    def inside(p):
        q = (p - c) / r
        mask = np.einsum("...i,...i->...", q, q) <= 1.0
        return mask & where(p) if where is not None else mask
    return inside, c - r, c + r


def tube(points, radius):
    """A polyline swept by a ball."""
    pts = np.asarray(points, float)

    def inside(p):
        mask = np.zeros(p.shape[:-1], bool)
        for a, b in zip(pts[:-1], pts[1:]):
            ab = b - a
            t = np.clip(((p - a) @ ab) / float(ab @ ab), 0.0, 1.0)
            d = p - a - t[..., None] * ab
            mask |= np.einsum("...i,...i->...", d, d) <= radius * radius
        return mask
    return inside, pts.min(axis=0) - radius, pts.max(axis=0) + radius


def box(center, half):
    c, h = np.asarray(center, float), np.asarray(half, float)

    def inside(p):
        return np.all(np.abs(p - c) <= h, axis=-1)
    return inside, c - h, c + h


def union(*shapes):
    def inside(p):
        return np.any([s[0](p) for s in shapes], axis=0)
    return (inside, np.min([s[1] for s in shapes], axis=0),
            np.max([s[2] for s in shapes], axis=0))


SIDES = (("left", 1.0), ("right", -1.0))  # LPS: the patient's left is +x


# -- the torso --------------------------------------------------------------------------
TORSO_LOW, TORSO_HIGH = (-180.0, -130.0, 0.0), (180.0, 130.0, 500.0)


def _vertebral_levels():
    """(name, z centre, body radius, body height), sacrum to C6."""
    levels = [("vertebrae_S1", 62.0, 22.0, 12.0)]
    levels += [(f"vertebrae_L{n}", 84.0 + 28.0 * (5 - n), 22.0, 23.0) for n in range(5, 0, -1)]
    levels += [(f"vertebrae_T{n}", 219.0 + 21.0 * (12 - n), 17.0, 17.0) for n in range(12, 0, -1)]
    levels += [("vertebrae_C7", 468.0, 12.0, 13.0), ("vertebrae_C6", 484.0, 11.0, 12.0)]
    return levels


def _spine_y(z):
    return 45.0 if z < 210 else 52.0 if z < 440 else 40.0


def torso_canvas(spacing=2.5):
    """The torso's label grid (names in ``canvas.names``, ids 1..N in painting order)."""
    cv = Canvas(TORSO_LOW, TORSO_HIGH, spacing)
    # soft organs first, so that vessels and bones are drawn over them where they touch
    for name, s in SIDES:
        lung = ellipsoid((s * 68, 6, 365), (48, 64, 90))
        cv.paint(f"lung_lower_lobe_{name}", lung)
    for name, s in SIDES:
        lower = f"lung_lower_lobe_{name}"
        upper = ellipsoid((s * 68, 6, 365), (50, 66, 92), lambda p: (p[..., 2] - 350)
                          - 0.9 * (p[..., 1] - 5) > 0)
        if name == "right":
            middle = ellipsoid((s * 68, 6, 365), (50, 66, 92), lambda p: p[..., 2] < 352)
            cv.paint("lung_upper_lobe_right", upper, only_over=lower)
            cv.paint("lung_middle_lobe_right", middle, only_over="lung_upper_lobe_right")
        else:
            cv.paint("lung_upper_lobe_left", upper, only_over=lower)
    cv.paint("heart", ellipsoid((22, -38, 305), (62, 50, 55)))
    cv.paint("small_bowel", ellipsoid((0, -45, 120), (72, 42, 48)))
    cv.paint("liver", union(ellipsoid((-58, -12, 262), (95, 82, 62)),
                            ellipsoid((18, -48, 272), (55, 36, 28))))
    cv.paint("liver_tumor", ellipsoid((-78, -42, 270), (19, 17, 18)))
    cv.paint("gallbladder", ellipsoid((-42, -78, 205), (14, 16, 28)))
    cv.paint("stomach", ellipsoid((58, -38, 238), (44, 34, 48)))
    cv.paint("spleen", ellipsoid((98, 38, 250), (28, 24, 48)))
    cv.paint("pancreas", tube([(-30, -12, 205), (20, -6, 212), (82, 18, 226)], 11))
    cv.paint("duodenum", tube([(-22, -40, 214), (-42, -22, 196), (-36, -14, 166),
                               (0, -12, 160), (26, -16, 182)], 10))
    cv.paint("colon", tube([(-100, -12, 78), (-106, -22, 190), (-60, -78, 196), (0, -88, 186),
                            (62, -78, 200), (102, -22, 212), (106, 0, 120), (62, -30, 62),
                            (10, 8, 46)], 17))
    for name, s, z in (("left", 1.0, 178), ("right", -1.0, 162)):
        cv.paint(f"kidney_{name}", ellipsoid((s * 75, 48, z), (26, 24, 54)))
        cv.paint(f"adrenal_gland_{name}", ellipsoid((s * 52, 42, z + 60), (11, 8, 15)))
    cv.paint("urinary_bladder", ellipsoid((0, -62, 36), (40, 30, 28)))
    cv.paint("thyroid_gland", union(ellipsoid((14, -32, 478), (9, 9, 19)),
                                    ellipsoid((-14, -32, 478), (9, 9, 19)),
                                    box((0, -36, 468), (12, 4, 5))))
    cv.paint("trachea", tube([(0, -14, 500), (0, -8, 400), (0, -2, 372)], 9))
    cv.paint("esophagus", tube([(0, 18, 500), (6, 22, 380), (18, 12, 270), (48, -22, 245)], 8))
    for name, s in SIDES:  # muscles, before the bones they attach to
        cv.paint(f"iliopsoas_{name}", tube([(s * 28, 40, 205), (s * 48, 32, 130),
                                            (s * 70, 2, 70), (s * 84, -26, 22)], 17))
        cv.paint(f"autochthon_{name}", tube([(s * 28, 80, 60), (s * 32, 90, 300),
                                             (s * 24, 76, 492)], 19))
        cv.paint(f"gluteus_maximus_{name}", ellipsoid((s * 85, 98, 52), (55, 28, 58)))
        cv.paint(f"gluteus_medius_{name}", ellipsoid((s * 112, 58, 102), (30, 30, 42)))
        cv.paint(f"gluteus_minimus_{name}", ellipsoid((s * 118, 40, 88), (18, 20, 28)))
    # vessels
    cv.paint("aorta", tube([(16, -42, 330), (12, -34, 400), (20, 4, 418), (26, 24, 382),
                            (16, 22, 262), (8, 10, 192), (5, 6, 130)], 12))
    cv.paint("inferior_vena_cava", tube([(-26, -12, 288), (-26, 10, 232), (-20, 16, 130)], 12))
    cv.paint("superior_vena_cava", tube([(-22, -26, 408), (-24, -24, 330)], 10))
    cv.paint("portal_vein_and_splenic_vein", tube([(-42, -4, 222), (0, 14, 204),
                                                   (82, 28, 222)], 7))
    cv.paint("brachiocephalic_trunk", tube([(10, -28, 420), (-14, -22, 442)], 6))
    for name, s in SIDES:
        cv.paint(f"iliac_artery_{name}", tube([(5, 6, 130), (s * 55, 2, 72), (s * 76, -20, 22)], 7))
        cv.paint(f"iliac_vena_{name}", tube([(-20, 16, 130), (s * 48, 14, 72),
                                             (s * 70, -6, 22)], 8))
        start = (-14, -22, 442) if name == "right" else (20, -12, 420)
        cv.paint(f"common_carotid_artery_{name}", tube([start, (s * 26, -6, 500)], 5))
        root = (-14, -22, 442) if name == "right" else (26, 0, 418)
        cv.paint(f"subclavian_artery_{name}", tube([root, (s * 70, 4, 452), (s * 125, 12, 446)], 5))
        cv.paint(f"brachiocephalic_vein_{name}", tube([(s * 60, -30, 440), (-22, -26, 408)], 7))
    # bones
    for name, z, radius, height in _vertebral_levels():
        y = _spine_y(z)
        parts = [ellipsoid((0, y, z), (radius, 0.85 * radius, height / 2)),
                 tube([(0, y + radius + 12, z), (0, y + radius + 34, z - 8)], 5),
                 tube([(-radius - 16, y + 0.9 * radius, z), (radius + 16, y + 0.9 * radius, z)],
                      4)]
        cv.paint(name, union(*parts))
    cv.paint("sacrum", union(ellipsoid((0, 62, 34), (42, 18, 24)),
                             ellipsoid((0, 72, 14), (24, 12, 14))))
    cv.paint("spinal_cord", tube([(0, 66, 205), (0, 74, 330), (0, 58, 500)], 6))
    sternum_y = -104.0
    cv.paint("sternum", box((0, sternum_y, 382), (14, 6, 52)))
    cartilages = []
    for k in range(1, 13):
        z0 = 219.0 + 21.0 * (12 - k)
        lateral = 95.0 + 50.0 * min(k, 7) / 7.0
        depth = 75.0 + 35.0 * min(k, 7) / 7.0
        end = 2.6 if k <= 7 else 2.3 if k <= 10 else 1.6
        theta = np.linspace(0.35, end, 14)
        for name, s in SIDES:
            y = -4.0 + depth * np.cos(theta)
            points = np.stack([s * lateral * np.sin(theta), y,
                               z0 - 48.0 * (theta - 0.35) / math.pi], axis=1)
            points = np.vstack([[s * 12.0, _spine_y(z0) + 12.0, z0], points])
            cv.paint(f"rib_{name}_{k}", tube(points, 5.0))
            if k <= 7:
                cartilages.append(tube([points[-1], (s * 14.0, sternum_y, 425.0 - 12.0 * k)], 4.0))
    cv.paint("costal_cartilages", union(*cartilages))
    for name, s in SIDES:
        cv.paint(f"hip_{name}", union(ellipsoid((s * 95, 24, 92), (18, 52, 52)),
                                      tube([(s * 88, -6, 42), (s * 22, -70, 24)], 10),
                                      ellipsoid((s * 82, 10, 40), (20, 24, 22))))
        cv.paint(f"femur_{name}", union(ellipsoid((s * 86, -14, 36), (21, 21, 21)),
                                        tube([(s * 90, -12, 30), (s * 116, -6, 20),
                                              (s * 120, -6, -10)], 14)))
        cv.paint(f"clavicula_{name}", tube([(s * 18, -88, 450), (s * 80, -72, 458),
                                            (s * 138, -30, 462)], 7))
        cv.paint(f"scapula_{name}", union(ellipsoid((s * 108, 108, 400), (42, 11, 62)),
                                          tube([(s * 80, 118, 430), (s * 140, 100, 452)], 6)))
        cv.paint(f"humerus_{name}", union(ellipsoid((s * 150, 18, 440), (22, 22, 22)),
                                          tube([(s * 156, 18, 432), (s * 168, 22, 300)], 13)))
    return cv


def write_torso_masks(folder, spacing=2.5):
    """Write the torso as a TotalSegmentator output folder: one uint8 ``NAME.nii.gz`` per
    structure on one grid.  Returns the folder."""
    import nibabel

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    cv = torso_canvas(spacing)
    affine = cv.affine_ras()
    for label, name in enumerate(cv.names, 1):
        image = nibabel.Nifti1Image((cv.data == label).astype(np.uint8), affine)
        image.header.set_xyzt_units("mm")
        nibabel.save(image, str(folder / f"{name}.nii.gz"))
    return folder


# -- the brain atlas --------------------------------------------------------------------
# Cortical regions and the direction (lateral, posterior, superior, on the hemisphere's
# ellipsoid) each one lies in, roughly as in an adult brain.
CORTEX = {
    "Precentral": (0.6, -0.1, 0.8), "Frontal_Sup": (0.3, -0.7, 0.6),
    "Frontal_Sup_Orb": (0.4, -0.8, -0.3), "Frontal_Mid": (0.7, -0.6, 0.3),
    "Frontal_Mid_Orb": (0.6, -0.7, -0.2), "Frontal_Inf_Oper": (0.9, -0.3, 0.1),
    "Frontal_Inf_Tri": (0.85, -0.5, 0.05), "Frontal_Inf_Orb": (0.75, -0.55, -0.3),
    "Rolandic_Oper": (0.95, -0.05, 0.05), "Supp_Motor_Area": (0.15, -0.2, 0.95),
    "Olfactory": (0.15, -0.6, -0.75), "Frontal_Sup_Medial": (0.1, -0.8, 0.5),
    "Frontal_Med_Orb": (0.1, -0.9, -0.2), "Rectus": (0.1, -0.7, -0.7),
    "Cingulum_Ant": (0.05, -0.35, 0.45), "Cingulum_Mid": (0.05, 0.05, 0.55),
    "Cingulum_Post": (0.05, 0.5, 0.4), "Calcarine": (0.1, 0.95, 0.0),
    "Cuneus": (0.1, 0.85, 0.4), "Lingual": (0.15, 0.8, -0.5),
    "Occipital_Sup": (0.35, 0.85, 0.35), "Occipital_Mid": (0.6, 0.75, 0.1),
    "Occipital_Inf": (0.5, 0.75, -0.35), "Fusiform": (0.45, 0.3, -0.85),
    "Postcentral": (0.6, 0.15, 0.8), "Parietal_Sup": (0.4, 0.5, 0.75),
    "Parietal_Inf": (0.75, 0.45, 0.5), "SupraMarginal": (0.9, 0.25, 0.35),
    "Angular": (0.8, 0.55, 0.25), "Precuneus": (0.1, 0.6, 0.7),
    "Paracentral_Lobule": (0.1, 0.05, 1.0), "Heschl": (0.8, 0.0, 0.2),
    "Temporal_Sup": (0.95, 0.05, -0.2), "Temporal_Pole_Sup": (0.7, -0.5, -0.5),
    "Temporal_Mid": (0.95, 0.25, -0.4), "Temporal_Pole_Mid": (0.6, -0.55, -0.6),
    "Temporal_Inf": (0.75, 0.2, -0.65),
}
DEEP = {"Insula": (30, -8, 4, 6, 16, 12), "Hippocampus": (26, 18, -14, 6, 16, 6),
        "ParaHippocampal": (22, 10, -20, 6, 16, 5), "Amygdala": (22, -4, -18, 6, 6, 6),
        "Caudate": (12, -6, 12, 5, 14, 8), "Putamen": (24, -2, 2, 5, 12, 9),
        "Pallidum": (18, 0, 0, 3, 6, 5), "Thalamus": (9, 14, 6, 7, 12, 8)}
CEREBELLUM = ("Cerebelum_Crus1", "Cerebelum_Crus2", "Cerebelum_3", "Cerebelum_4_5",
              "Cerebelum_6", "Cerebelum_7b", "Cerebelum_8", "Cerebelum_9", "Cerebelum_10")
VERMIS = ("Vermis_1_2", "Vermis_3", "Vermis_4_5", "Vermis_6", "Vermis_7", "Vermis_8",
          "Vermis_9", "Vermis_10")


def atlas_names():
    """The 116 region names in table order: cortex and deep regions _L, _R, then cerebellum
    and vermis."""
    cerebral = list(CORTEX) + list(DEEP)
    names = [f"{n}_{s}" for n in cerebral for s in ("L", "R")]
    names += [f"{n}_{s}" for n in CEREBELLUM for s in ("L", "R")]
    return names + list(VERMIS)


def brain_canvas(spacing=1.5):
    """The atlas' label grid, ids in ``atlas_names()`` order."""
    cv = Canvas((-75.0, -95.0, -60.0), (75.0, 95.0, 70.0), spacing)
    cv.names = atlas_names()
    centre, radii = np.array([0.0, 0.0, 8.0]), np.array([68.0, 86.0, 58.0])
    seeds = np.array(list(CORTEX.values()))
    seeds /= np.linalg.norm(seeds, axis=1, keepdims=True)
    window, points = cv._window(centre - radii, centre + radii)
    q = (points - centre) / radii
    inside = np.einsum("...i,...i->...", q, q) <= 1.0
    inside &= np.abs(points[..., 0]) > 1.5           # the interhemispheric fissure
    labels = np.zeros(points.shape[:-1], np.uint8)
    for s, side in ((1.0, "L"), (-1.0, "R")):
        half = inside & (np.sign(points[..., 0]) == s)
        unit = q[half] / np.linalg.norm(q[half], axis=1, keepdims=True)
        score = unit @ (seeds * [s, 1.0, 1.0]).T
        # the medial wall takes the medial regions only, the convexity the others
        medial_voxel = np.abs(unit[:, 0]) < 0.25
        score[np.equal.outer(medial_voxel, seeds[:, 0] >= 0.2)] = -2.0
        nearest = np.argmax(score, axis=1)
        ids = np.array([cv.names.index(f"{n}_{side}") + 1 for n in CORTEX], np.uint8)
        labels[half] = ids[nearest]
    cv.data[window] = labels
    for name, (x, y, z, rx, ry, rz) in DEEP.items():
        for s, side in ((1.0, "L"), (-1.0, "R")):
            cv.paint(f"{name}_{side}", ellipsoid((s * x, y, z), (rx, ry, rz)))
    cerebellum = (np.array([0.0, 62.0, -36.0]), np.array([52.0, 30.0, 22.0]))
    window, points = cv._window(cerebellum[0] - cerebellum[1], cerebellum[0] + cerebellum[1])
    q = (points - cerebellum[0]) / cerebellum[1]
    inside = np.einsum("...i,...i->...", q, q) <= 1.0
    band = np.clip(((np.arctan2(q[..., 2], q[..., 1]) + math.pi) / (2 * math.pi)
                    * len(CEREBELLUM)).astype(int), 0, len(CEREBELLUM) - 1)
    labels = cv.data[window]
    vermis = np.abs(points[..., 0]) < 8.0
    for s, side in ((1.0, "L"), (-1.0, "R")):
        half = inside & ~vermis & (np.sign(points[..., 0]) == s)
        ids = np.array([cv.names.index(f"{n}_{side}") + 1 for n in CEREBELLUM], np.uint8)
        labels[half] = ids[band[half]]
    vband = np.clip(band * len(VERMIS) // len(CEREBELLUM), 0, len(VERMIS) - 1)
    ids = np.array([cv.names.index(n) + 1 for n in VERMIS], np.uint8)
    labels[inside & vermis] = ids[vband[inside & vermis]]
    return cv


def write_brain_atlas(path, spacing=1.5):
    """Write the atlas as a NIfTI label map at ``path`` (``.nii.gz``) and its ``id name``
    table beside it (same name, ``.txt``).  Returns (label map, table)."""
    import nibabel

    path = Path(path)
    cv = brain_canvas(spacing)
    image = nibabel.Nifti1Image(cv.data, cv.affine_ras())
    image.header.set_xyzt_units("mm")
    nibabel.save(image, str(path))
    stem = path.name[:-len(".nii.gz")] if path.name.endswith(".nii.gz") else path.stem
    table = path.with_name(stem + ".txt")
    table.write_text("".join(f"{i} {n}\n" for i, n in enumerate(cv.names, 1)), encoding="utf-8")
    return path, table
