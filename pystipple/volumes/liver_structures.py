"""More structures for the liver CT, derived from its intensities: vessels, bone, kidney.

The packaged labels give only liver and tumour.  The rest follows the
contrast-enhanced intensities (portal venous phase, Hounsfield units):

- vessels: voxels inside the (slightly dilated) liver brighter than the liver
  parenchyma by a margin, excluding the tumour; small specks are dropped;
- bone: connected regions above 250 HU that reach cortical values above
  700 HU somewhere (oral contrast in the bowel stays below that here);
- kidney: the enhancing soft-tissue region (140-300 HU, opened to cut thin
  bridges) that contains a seed point picked by inspection of this crop.
"""

import numpy as np

from ..errors import InputError
from .volume import Volume
from ..extras import require

DERIVED_LABELS = {1: "liver", 2: "tumour", 3: "vessels", 4: "bone", 5: "kidney"}
# Index of a voxel in the right kidney of img_117 (found by inspection).
KIDNEY_SEED = (51, 94, 44)


def _components(mask):
    ndimage = require("scipy.ndimage", "deriving the liver CT's structures")

    labelled, count = ndimage.label(mask)
    sizes = np.bincount(labelled.ravel())
    return labelled, count, sizes


def vessel_mask(ct, labels, margin_hu=45.0, min_voxels=40):
    ndimage = require("scipy.ndimage", "deriving the liver CT's structures")

    liver = labels == 1
    smooth = ndimage.gaussian_filter(ct.astype(np.float32), 0.7)
    parenchyma = float(np.median(smooth[liver]))
    region = ndimage.binary_dilation(labels > 0, iterations=3) & (labels != 2)
    mask = region & (smooth > parenchyma + margin_hu) & (smooth < 600.0)
    labelled, _, sizes = _components(mask)
    keep = sizes >= min_voxels
    keep[0] = False
    return keep[labelled]


def bone_mask(ct, low_hu=250.0, cortical_hu=700.0, min_voxels=100):
    ndimage = require("scipy.ndimage", "deriving the liver CT's structures")

    smooth = ndimage.gaussian_filter(ct.astype(np.float32), 0.7)
    labelled, count, sizes = _components(smooth > low_hu)
    if count == 0:
        return np.zeros(ct.shape, dtype=bool)
    peak = ndimage.maximum(smooth, labelled, index=np.arange(count + 1))
    keep = (np.asarray(peak) > cortical_hu) & (sizes >= min_voxels)
    keep[0] = False
    return keep[labelled]


def kidney_mask(ct, labels, seed=KIDNEY_SEED, low_hu=140.0, high_hu=300.0):
    ndimage = require("scipy.ndimage", "deriving the liver CT's structures")

    smooth = ndimage.gaussian_filter(ct.astype(np.float32), 0.7)
    mask = (smooth > low_hu) & (smooth < high_hu) & ~ndimage.binary_dilation(labels > 0,
                                                                              iterations=2)
    mask = ndimage.binary_opening(mask, iterations=2)
    labelled, count, _ = _components(mask)
    target = labelled[tuple(seed)]
    if target == 0:
        raise InputError(f"the kidney seed {tuple(seed)} lies outside every enhancing region",
                         "liver-ct", "kidney")
    return ndimage.binary_fill_holes(labelled == target)


def derive_liver_labels(ct, labels):
    """A label volume 1 liver, 2 tumour, 3 vessels, 4 bone, 5 kidney on the CT's grid."""
    if ct.shape != labels.shape:
        raise InputError(f"CT {ct.shape} and labels {labels.shape} differ in shape",
                         labels.source or labels.name, "data")
    hu, lab = np.asarray(ct.data, dtype=np.float32), np.asarray(labels.data)
    out = np.where(np.isin(lab, (1, 2)), lab, 0).astype(np.int16)
    out[(out == 0) & bone_mask(hu)] = 4
    out[(out == 0) & kidney_mask(hu, lab)] = 5
    # Vessels run through the liver, so they take precedence over it (not over tumour).
    out[(out != 2) & (out != 4) & vessel_mask(hu, lab)] = 3
    return Volume(out, spacing=ct.spacing, origin=ct.origin, direction=ct.direction,
                  name="liver-derived", source=labels.source, labels=dict(DERIVED_LABELS))
