"""DICOM Segmentation objects (SEG), read through highdicom.

BINARY and FRACTIONAL segmentations (a fractional voxel is in the segment
from one half up), sparse ones (only non-empty frames stored) and per-frame
plane positions are placed by highdicom's volume geometry, in LPS as DICOM
states it.  Every segment keeps its own mask, so overlapping segments stay
apart (the layers of a ``LayeredVolume``); a label's id is its
SegmentNumber.  A segment's name is its SegmentLabel (the segmented property
type's code meaning where the label is empty or only a number), its colour
the RecommendedDisplayCIELabValue converted to sRGB, and segments of the
"morphologically abnormal structure" category (or named as tumours) are the
focus.
"""

import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from .labels import LabelInfo
from .volume import Volume

SEG_CLASS = "1.2.840.10008.5.1.4.1.1.66.4"
ABNORMAL_CATEGORY = "49755003"  # SCT: morphologically abnormal structure
# CIE XYZ of the D65 white point (x 100), as DICOM's colour conversions (and highdicom's,
# after pixelmed) use it.
D65_WHITE = (95.047, 100.0, 108.883)
XYZ_TO_LINEAR_SRGB = np.array([[3.2404542, -1.5371385, -0.4985314],
                               [-0.9692660, 1.8760108, 0.0415560],
                               [0.0556434, -0.2040259, 1.0572252]])


def cielab_to_srgb(value: Sequence[float]) -> tuple[float, float, float]:
    """A DICOM CIELab triple (three 16-bit integers, PS3.3 C.10.7.1.1) as sRGB in [0, 1].

    L* is scaled from 0..65535 to 0..100, a* and b* to -128..127; D65 white, clipped to
    the sRGB gamut.

    Examples
    --------
    >>> cielab_to_srgb((65535, 32896, 32896))
    (1.0, 1.0, 1.0)
    """
    v = np.asarray([float(x) for x in value], dtype=np.float64)
    if v.shape != (3,) or np.any(v < 0) or np.any(v > 65535):
        raise ValueError(f"expected three integers in 0..65535, got {list(value)}")
    lightness = v[0] * 100.0 / 65535.0
    a, b = v[1:] * 255.0 / 65535.0 - 128.0
    fy = (lightness + 16.0) / 116.0
    f = np.array([fy + a / 500.0, fy, fy - b / 200.0])
    epsilon = 6.0 / 29.0
    t = np.where(f > epsilon, f ** 3, 3 * epsilon ** 2 * (f - 4.0 / 29.0))
    xyz = t * np.asarray(D65_WHITE) / 100.0
    linear = np.clip(XYZ_TO_LINEAR_SRGB @ xyz, 0.0, 1.0)
    srgb = np.where(linear > 0.0031308, 1.055 * linear ** (1 / 2.4) - 0.055, 12.92 * linear)
    red, green, blue = (float(round(c, 4)) for c in srgb)
    return red, green, blue


def _holds_segmentation(ds):
    return str(getattr(ds, "SOPClassUID", "")) == SEG_CLASS or \
        str(getattr(ds, "Modality", "")).upper() == "SEG"


def _header(path):
    from .dicom_files import read_dataset

    ds = read_dataset(path, stop_before_pixels=True)
    if not _holds_segmentation(ds):
        raise InputError(f"not a DICOM segmentation (Modality {getattr(ds, 'Modality', '?')})",
                         path, "Modality")
    if "SegmentSequence" not in ds or not len(ds.SegmentSequence):
        raise InputError("the segmentation describes no segment", path, "SegmentSequence")
    return ds


def _code(item, keyword):
    seq = getattr(item, keyword, None)
    return seq[0] if seq else None


def seg_labels(path):
    """``{SegmentNumber: LabelInfo}`` from a SEG's segment descriptions (header only)."""
    require("pydicom", "reading DICOM segmentations")
    ds = _header(path)
    table = {}
    for n, item in enumerate(ds.SegmentSequence):
        where = f"SegmentSequence[{n}]"
        try:
            number = int(item.SegmentNumber)
        except (AttributeError, TypeError, ValueError):
            raise InputError("a segment has no SegmentNumber", path,
                             f"{where}.SegmentNumber") from None
        kind = _code(item, "SegmentedPropertyTypeCodeSequence")
        category = _code(item, "SegmentedPropertyCategoryCodeSequence")
        meaning = str(getattr(kind, "CodeMeaning", "") or "")
        label = str(getattr(item, "SegmentLabel", "") or "").strip()
        name = label if label and not re.fullmatch(r"(segment\s*)?\d+", label, re.I) \
            else (meaning or label or f"segment {number}")
        color = None
        if "RecommendedDisplayCIELabValue" in item:
            try:
                color = cielab_to_srgb(item.RecommendedDisplayCIELabValue)
            except (TypeError, ValueError) as exc:
                raise InputError(str(exc), path,
                                 f"{where}.RecommendedDisplayCIELabValue") from None
        abnormal = str(getattr(category, "CodeValue", "")) == ABNORMAL_CATEGORY
        role = "focus" if abnormal else None
        table[number] = LabelInfo(name, color, role, meaning=meaning or None)
    return table


def referenced_series(ds):
    """The SeriesInstanceUIDs a SEG says it was made from."""
    return [str(getattr(s, "SeriesInstanceUID", ""))
            for s in getattr(ds, "ReferencedSeriesSequence", []) or []]


def referenced_grid(path, ds):
    """The SeriesGrid of the image series a SEG was made from, where its folder holds it (by
    series, else by frame of reference); None in a folder without image series; an error
    when the folder holds series but none of them."""
    from .dicom_series import SeriesGrid, image_series

    images = image_series(Path(path).parent)
    if not images:
        return None
    wanted = referenced_series(ds)
    frame = str(getattr(ds, "FrameOfReferenceUID", "") or "")
    uid = next((u for u in wanted if u in images), None) or next(
        (u for u, files in images.items()
         if frame and str(getattr(files[0][1], "FrameOfReferenceUID", "")) == frame), None)
    if uid is not None:
        return SeriesGrid(images[uid], Path(path).parent)
    raise InputError(f"the referenced series ({', '.join(wanted) or 'none stated'}) is not "
                     f"in the folder, and no series there shares the frame of reference "
                     f"({len(images)} other series there)", path, "ReferencedSeriesSequence")


def _on_grid(array, affine, grid):
    """``array`` (column, row, slice, segment) with its index-to-LPS ``affine`` placed on
    the series' grid when it is that grid's sampling (a sparse SEG stores only the
    non-empty frames, so highdicom's volume is a crop); else unchanged."""
    if grid is None:
        return array, affine
    relative = np.linalg.inv(grid.index_to_world()) @ affine
    linear = relative[:3, :3]
    signs = np.diag(linear)
    if not (np.allclose(np.abs(signs), 1, atol=1e-3)
            and np.allclose(linear - np.diag(signs), 0, atol=1e-3)):
        return array, affine
    for axis in np.flatnonzero(signs < 0):  # a slice order opposite to the series'
        array = np.flip(array, axis)
    start = relative[:3, 3] - (array.shape[:3] - np.ones(3)) * (signs < 0)
    if not np.allclose(start, np.rint(start), atol=1e-2):
        return array, affine
    start = np.rint(start).astype(int)
    out = np.zeros(tuple(grid.shape) + array.shape[3:], dtype=array.dtype)
    src = tuple(slice(max(0, -a), min(n, g - a)) for a, n, g in
                zip(start, array.shape[:3], grid.shape))
    dst = tuple(slice(s.start + a, s.stop + a) for s, a in zip(src, start))
    out[dst] = array[src]
    return out, grid.index_to_world()


def read_dicom_seg(path: str | os.PathLike, labels: Mapping[int, str] | None = None,
                   name: str | None = None) -> Volume:
    """A SEG file's segments as label layers (a Volume or LayeredVolume) in LPS.

    Parameters
    ----------
    path
        The segmentation; where its folder holds the series it references, the result
        lies on that series' grid.
    labels
        SegmentNumber -> name, overriding the segment labels.
    name
        The volume's name (default: the file's stem).

    Returns
    -------
    Volume
        Label ids are SegmentNumbers; overlapping segments lie in separate layers.

    Examples
    --------
    >>> volume = read_dicom_seg("study/SEG.dcm")        # doctest: +SKIP
    >>> volume.labels                                   # doctest: +SKIP
    {1: 'liver', 2: 'Neoplasm'}
    """
    from .dicom_files import check_decodable, read_dataset
    from .layered_volume import LayeredVolume, stack_masks

    hd = require("highdicom", "reading DICOM segmentations")
    path = Path(path)
    header = _header(path)
    grid = referenced_grid(path, header)
    kind = str(getattr(header, "SegmentationType", "") or "").upper()
    if kind not in ("BINARY", "FRACTIONAL", "LABELMAP"):
        raise InputError(f"expected BINARY, FRACTIONAL or LABELMAP, got {kind!r}", path,
                         "SegmentationType")
    check_decodable(read_dataset(path, stop_before_pixels=True), path)
    try:
        seg = hd.seg.segread(str(path))
    except Exception as exc:  # highdicom raises ValueError, AttributeError and others
        raise InputError(f"highdicom cannot read the segmentation: {exc}", path,
                         "data") from None
    numbers = [int(n) for n in seg.get_segment_numbers()]
    try:
        volume = seg.get_volume(combine_segments=False, rescale_fractional=True)
    except Exception as exc:
        raise InputError(f"the frames do not form a regular volume: {exc}", path,
                         "PerFrameFunctionalGroupsSequence") from None
    array = np.asarray(volume.array)
    if array.ndim == 3:
        array = array[..., None]
    # highdicom indexes (slice, row, column); pystipple (column, row, slice)
    array = np.transpose(array, (2, 1, 0, 3))
    affine = np.asarray(volume.affine, dtype=np.float64)[:, [2, 1, 0, 3]]
    array, affine = _on_grid(array, affine, grid)
    spacing = np.linalg.norm(affine[:3, :3], axis=0)
    table = seg_labels(path)

    def masks():
        for c, number in enumerate(numbers):
            channel = array[..., c]
            yield number, (channel >= 0.5) if kind == "FRACTIONAL" else channel > 0

    layers, segments = stack_masks(masks(), max(numbers))
    if layers is None:
        raise InputError("every segment is empty", path, "PixelData")
    kept = {n: (labels or {}).get(n) or (table[n].name if n in table else f"segment {n}")
            for n in segments}
    common = dict(spacing=spacing, origin=affine[:3, 3], direction=affine[:3, :3] / spacing,
                  name=name or path.stem, source=str(path), labels=kept)
    if layers.shape[0] == 1:
        return Volume(layers[0], **common)
    return LayeredVolume(None, layers=layers,  # type: ignore[arg-type]  # no data: layers
                         segments=segments, **common)
