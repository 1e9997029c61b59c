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
from .dicom_files import (NON_IMAGE_MODALITIES, check_decodable, decode_error, dicom_files,
                          read_dataset)
from .volume import Volume


def is_image_slice(ds):
    return (str(getattr(ds, "Modality", "")).upper() not in NON_IMAGE_MODALITIES
            and "ImagePositionPatient" in ds and "Rows" in ds)


def image_series(folder, files=None):
    """``{SeriesInstanceUID: [(path, header), ...]}`` of the image slices in ``folder``
    (headers only: pixels are read later)."""
    slices = {}
    for path in files if files is not None else dicom_files(folder):
        ds = read_dataset(path, stop_before_pixels=True)
        if is_image_slice(ds):
            slices.setdefault(str(getattr(ds, "SeriesInstanceUID", "")), []).append((path, ds))
    return slices


def _vector(ds, keyword, count, path):
    value = getattr(ds, keyword, None)
    try:
        vec = np.array([float(v) for v in value], dtype=np.float64)
    except (TypeError, ValueError):
        vec = np.zeros(0)
    if vec.shape != (count,) or not np.all(np.isfinite(vec)):
        raise InputError(f"expected {count} numbers, got {value!r}", path, keyword)
    return vec


class SeriesGrid:
    """The voxel grid of one series: ``placed`` (path, header) in slice order, ``shape``
    (columns, rows, slices), ``spacing``, ``origin`` and ``direction`` (LPS)."""

    def __init__(self, chosen, folder):
        first_path, first = chosen[0]
        orientation = _vector(first, "ImageOrientationPatient", 6, first_path)
        row, col = orientation[:3], orientation[3:]
        if abs(np.linalg.norm(row) - 1) > 1e-3 or abs(np.linalg.norm(col) - 1) > 1e-3 \
                or abs(np.dot(row, col)) > 1e-3:
            raise InputError(f"the row and column directions are not orthonormal: "
                             f"{orientation}", first_path, "ImageOrientationPatient")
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
        self.placed = [(path, ds) for _, _, path, ds in placed]
        self.shape = (int(first.Columns), int(first.Rows), len(placed))
        self.spacing = (float(pixel[1]), float(pixel[0]), slice_spacing)
        self.origin = placed[0][1]
        self.direction = np.column_stack([row, col, slice_dir])
        self.uid = str(getattr(first, "SeriesInstanceUID", ""))
        self.frame_of_reference = str(getattr(first, "FrameOfReferenceUID", ""))
        self.instances = {str(getattr(ds, "SOPInstanceUID", "")): k
                          for k, (_, ds) in enumerate(self.placed)}

    def index_to_world(self):
        m = np.eye(4)
        m[:3, :3] = self.direction * np.asarray(self.spacing)[None, :]
        m[:3, 3] = self.origin
        return m


def choose_series(slices, folder, series=None):
    """The slices of the one series in ``slices``, or of ``series`` (its UID)."""
    if not slices:
        raise InputError("no DICOM file holds an image slice", folder, "PixelData")
    if series is None and len(slices) > 1:
        raise InputError(f"the folder holds {len(slices)} series; keep one per folder "
                         f"({', '.join(sorted(slices))})", folder, "SeriesInstanceUID")
    chosen = slices.get(series) if series is not None else next(iter(slices.values()))
    if chosen is None:
        raise InputError(f"no series {series!r} in the folder", folder, "SeriesInstanceUID")
    return chosen


def read_dicom_series(folder, name=None, series=None):
    """Read the slices of one series (``series``: its SeriesInstanceUID, needed if several)."""
    require("pydicom", "reading DICOM series")
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("not a folder", folder, "source")
    files = dicom_files(folder)
    if not files:
        raise InputError("no DICOM files (none has the 'DICM' preamble or a DICOM header)",
                         folder, "source")
    grid = SeriesGrid(choose_series(image_series(folder, files), folder, series), folder)
    return read_grid(grid, name or folder.name, folder)


def read_grid(grid, name, source):
    """The Hounsfield volume of a SeriesGrid's slices."""
    planes, size = [], None
    for path, header in grid.placed:
        ds = read_dataset(path)
        if "PixelData" not in ds:
            raise InputError("the slice holds no pixel data", path, "PixelData")
        check_decodable(ds, path)
        try:
            plane = ds.pixel_array.astype(np.float32)
        except Exception as exc:
            raise decode_error(exc, ds, path) from None
        size = plane.shape if size is None else size
        if plane.ndim != 2 or plane.shape != size:
            raise InputError(f"expected one 2-D frame of the series' size {size}, got "
                             f"{plane.shape}", path, "PixelData")
        slope = float(getattr(ds, "RescaleSlope", 1.0) or 1.0)
        intercept = float(getattr(ds, "RescaleIntercept", 0.0) or 0.0)
        planes.append((plane * slope + intercept).T)  # (columns, rows)
    data = np.stack(planes, axis=-1)
    return Volume(data, spacing=grid.spacing, origin=grid.origin, direction=grid.direction,
                  name=name, source=str(source))
