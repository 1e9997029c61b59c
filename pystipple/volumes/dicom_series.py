"""A DICOM CT series (pydicom) as an intensity volume in Hounsfield units.

The slices of one series in a folder are sorted along the slice normal; the
geometry comes from ImagePositionPatient, ImageOrientationPatient and
PixelSpacing, which DICOM already states in LPS.  Array axes: i along a row
(columns), j down the columns (rows), k from slice to slice.
"""

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from .volume import Volume


def dicom_files(folder):
    """Files of ``folder`` that carry the DICOM preamble ("DICM" at byte 128)."""
    out = []
    for path in sorted(Path(folder).iterdir()):
        if path.is_file() and path.stat().st_size > 132:
            with open(path, "rb") as fh:
                fh.seek(128)
                if fh.read(4) == b"DICM":
                    out.append(path)
    return out


def _vector(ds, keyword, count, path):
    value = getattr(ds, keyword, None)
    try:
        vec = np.array([float(v) for v in value], dtype=np.float64)
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if vec.shape != (count,) or not np.all(np.isfinite(vec)):
        raise InputError(f"expected {count} numbers, got {value!r}", path, keyword)
    return vec


def read_dicom_series(folder, name=None, series=None):
    """Read the slices of one series (``series``: its SeriesInstanceUID, needed if several)."""
    pydicom = require("pydicom", "reading DICOM series")
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("not a folder", folder, "source")
    files = dicom_files(folder)
    if not files:
        raise InputError("no DICOM files (none has the 'DICM' preamble)", folder, "source")
    slices = {}
    for path in files:
        try:
            ds = pydicom.dcmread(str(path))
        except Exception as exc:  # pydicom raises InvalidDicomError and others
            raise InputError(f"cannot read the DICOM file: {exc}", path, "data") from None
        if "PixelData" not in ds:
            continue
        slices.setdefault(str(getattr(ds, "SeriesInstanceUID", "")), []).append((path, ds))
    if not slices:
        raise InputError("no DICOM file holds pixel data", folder, "PixelData")
    if series is None and len(slices) > 1:
        raise InputError(f"the folder holds {len(slices)} series; keep one per folder "
                         f"({', '.join(sorted(slices))})", folder, "SeriesInstanceUID")
    chosen = slices.get(series) if series is not None else next(iter(slices.values()))
    if chosen is None:
        raise InputError(f"no series {series!r} in the folder", folder, "SeriesInstanceUID")
    first_path, first = chosen[0]
    orientation = _vector(first, "ImageOrientationPatient", 6, first_path)
    row, col = orientation[:3], orientation[3:]
    if abs(np.linalg.norm(row) - 1) > 1e-3 or abs(np.linalg.norm(col) - 1) > 1e-3 \
            or abs(np.dot(row, col)) > 1e-3:
        raise InputError(f"the row and column directions are not orthonormal: {orientation}",
                         first_path, "ImageOrientationPatient")
    normal = np.cross(row, col)
    placed = []
    for path, ds in chosen:
        if not np.allclose(_vector(ds, "ImageOrientationPatient", 6, path), orientation,
                           atol=1e-4):
            raise InputError("the slices are not parallel (a different orientation)", path,
                             "ImageOrientationPatient")
        position = _vector(ds, "ImagePositionPatient", 3, path)
        placed.append((float(position @ normal), position, path, ds))
    placed.sort(key=lambda p: p[0])
    heights = np.array([p[0] for p in placed])
    if len(placed) > 1 and np.any(np.diff(heights) <= 1e-6):
        dup = placed[int(np.argmin(np.diff(heights))) + 1][2]
        raise InputError("two slices lie at the same position", dup, "ImagePositionPatient")
    pixel = _vector(first, "PixelSpacing", 2, first_path)  # (row spacing, column spacing)
    if np.any(pixel <= 0):
        raise InputError(f"expected positive spacings, got {list(pixel)}", first_path,
                         "PixelSpacing")
    if len(placed) > 1:
        step = placed[-1][1] - placed[0][1]
        slice_spacing = float(np.linalg.norm(step)) / (len(placed) - 1)
        slice_dir = step / np.linalg.norm(step)
        gaps = np.diff(heights)
        if np.max(np.abs(gaps - gaps.mean())) > 0.01 * gaps.mean() + 1e-3:
            raise InputError(f"the slices are unevenly spaced ({gaps.min():g} to "
                             f"{gaps.max():g} mm)", folder, "ImagePositionPatient")
    else:
        slice_spacing = float(getattr(first, "SliceThickness", 1.0) or 1.0)
        slice_dir = normal
    planes, size = [], None
    for _, _, path, ds in placed:
        try:
            plane = ds.pixel_array.astype(np.float32)
        except Exception as exc:
            raise InputError(f"cannot decode the pixel data: {exc}", path, "PixelData") from None
        size = plane.shape if size is None else size
        if plane.ndim != 2 or plane.shape != size:
            raise InputError(f"expected one 2-D frame of the series' size {size}, got "
                             f"{plane.shape}", path, "PixelData")
        slope = float(getattr(ds, "RescaleSlope", 1.0) or 1.0)
        intercept = float(getattr(ds, "RescaleIntercept", 0.0) or 0.0)
        planes.append((plane * slope + intercept).T)  # (columns, rows)
    data = np.stack(planes, axis=-1)
    direction = np.column_stack([row, col, slice_dir])
    return Volume(data, spacing=(pixel[1], pixel[0], slice_spacing), origin=placed[0][1],
                  direction=direction, name=name or folder.name, source=str(folder))
