"""DICOM RT Structure Sets (RTSTRUCT): planar contours per ROI, filled into label layers.

Only CLOSED_PLANAR contours are drawn; ROIs made of POINT or OPEN_PLANAR
contours (isocentres, markers) are skipped with one line each.  Contours are
filled on the grid of the CT series they were drawn on, when the folder
holds it (the referenced series, else the one holding the slices the contour
image sequence names, else the one series in the frame of reference);
otherwise on a grid made from the contours: their planes (the slice
positions) and an in-plane spacing from ``spacing`` or the contour points'
own step.  Holes and islands follow even-odd nesting (``polygon_fill``).
Contours in planes oblique to the series' slices are refused; without a
series, a stack of parallel oblique planes is filled in its own plane.

Overlapping ROIs (a PTV around a GTV, the EXTERNAL around everything) stay
apart in the layers of a ``LayeredVolume``; a label's id is its ROINumber.
ROI names, ROIDisplayColor and RTROIInterpretedType give each label its
name, colour and role: targets (GTV, CTV, PTV, ...) are the focus, EXTERNAL
is the body surface, the rest context.  World frame: patient LPS, as DICOM
states its coordinates.
"""


from __future__ import annotations

from typing import Any
from pathlib import Path

import os
from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import InputError
from ..extras import require
from .labels import LabelInfo
from .dicom_files import read_dataset
from .notes import note
from .polygon_fill import fill_polygons
from .volume import Volume

RTSTRUCT_CLASS = "1.2.840.10008.5.1.4.1.1.481.3"
TARGET_TYPES = ("GTV", "CTV", "PTV", "TREATED_VOLUME", "IRRAD_VOLUME")
BODY_TYPES = ("EXTERNAL",)
SKIPPED_TYPES = ("POINT", "OPEN_PLANAR", "OPEN_NONPLANAR")
DEFAULT_SPACING_MM = 1.0
PLANE_TOLERANCE = 0.25    # of a slice: how far a contour may lie off its slice


def _holds_structure_set(ds):
    return str(getattr(ds, "SOPClassUID", "")) == RTSTRUCT_CLASS or \
        str(getattr(ds, "Modality", "")).upper() == "RTSTRUCT"


def _read(path):
    ds = read_dataset(path)
    if not _holds_structure_set(ds):
        raise InputError(f"not an RT Structure Set (Modality {getattr(ds, 'Modality', '?')})",
                         path, "Modality")
    return ds


class _Roi:
    def __init__(self, number, name, color, kind, frame, contours, field):
        self.number, self.name, self.color, self.kind = number, name, color, kind
        self.frame, self.contours, self.field = frame, contours, field


def _rois(ds, path):
    """Every ROI of the structure set with its contours (list of (type, data, field));
    errors name the sequence item at fault."""
    if "StructureSetROISequence" not in ds or not len(ds.StructureSetROISequence):
        raise InputError("the structure set lists no ROI", path, "StructureSetROISequence")
    contours = {}
    for n, item in enumerate(getattr(ds, "ROIContourSequence", []) or []):
        try:
            number = int(item.ReferencedROINumber)
        except (AttributeError, TypeError, ValueError):
            raise InputError("an item has no ReferencedROINumber", path,
                             f"ROIContourSequence[{n}].ReferencedROINumber") from None
        contours[number] = (n, item)
    kinds = {}
    for item in getattr(ds, "RTROIObservationsSequence", []) or []:
        try:
            kinds[int(item.ReferencedROINumber)] = str(
                getattr(item, "RTROIInterpretedType", "") or "").upper()
        except (AttributeError, TypeError, ValueError):
            continue
    rois = []
    for n, item in enumerate(ds.StructureSetROISequence):
        try:
            number = int(item.ROINumber)
        except (AttributeError, TypeError, ValueError):
            raise InputError("an ROI has no ROINumber", path,
                             f"StructureSetROISequence[{n}].ROINumber") from None
        name = str(getattr(item, "ROIName", "") or f"ROI {number}")
        at, roi_contour = contours.get(number, (None, None))
        color, found = None, []
        field = f"ROIContourSequence[{at}]" if at is not None else \
            f"StructureSetROISequence[{n}] (ROI {name!r})"
        if roi_contour is not None:
            value = getattr(roi_contour, "ROIDisplayColor", None)
            try:
                rgb = [float(v) for v in value] if value is not None else None
            except (TypeError, ValueError):
                rgb = None
            if rgb is not None and len(rgb) == 3 and all(0 <= v <= 255 for v in rgb):
                color = tuple(round(v / 255.0, 4) for v in rgb)
            for c, contour in enumerate(getattr(roi_contour, "ContourSequence", []) or []):
                where = f"{field}.ContourSequence[{c}]"
                kind = str(getattr(contour, "ContourGeometricType", "") or "").upper()
                found.append((kind, _contour_data(contour), where))
        rois.append(_Roi(number, name, color, kinds.get(number, ""),
                         str(getattr(item, "ReferencedFrameOfReferenceUID", "") or ""),
                         found, field))
    return rois


def _contour_data(contour):
    """ContourData as its raw bytes where pydicom has not parsed it yet (NumPy parses the
    decimal strings about 30 x faster than pydicom's per-value objects), else the values."""
    if "ContourData" not in contour:
        return None
    value = getattr(contour.get_item("ContourData"), "value", None)
    return value if isinstance(value, (bytes, bytearray)) else contour.ContourData


def _points(data, path, where, name):
    try:
        if isinstance(data, (bytes, bytearray)):
            text = bytes(data).decode("ascii").strip("\x00 ")
            values = np.array(text.split("\\") if text else [], dtype=np.float64)
        else:
            values = np.asarray([float(v) for v in data], dtype=np.float64)
    except (TypeError, ValueError, UnicodeDecodeError):
        raise InputError(f"ROI {name!r}: the contour data are not numbers", path,
                         f"{where}.ContourData") from None
    if values.size % 3 or not np.all(np.isfinite(values)):
        raise InputError(f"ROI {name!r}: expected finite x, y, z triples, got "
                         f"{values.size} values", path, f"{where}.ContourData")
    points = values.reshape(-1, 3)
    if not len(points):
        raise InputError(f"ROI {name!r}: the contour has no points", path,
                         f"{where}.ContourData")
    return points


def _drawable(rois, path, quiet=False):
    """The ROIs with closed planar contours; the others named on one line each."""
    kept = []
    for roi in rois:
        kinds = {k for k, *_ in roi.contours}
        if not roi.contours:
            if not quiet:
                note(f"{path}: skipped ROI {roi.name!r}: no contours ({roi.field})")
            continue
        if not kinds & {"CLOSED_PLANAR"}:
            if not quiet:
                note(f"{path}: skipped ROI {roi.name!r}: {', '.join(sorted(kinds))} contours "
                     "(only CLOSED_PLANAR ones are drawn)")
            continue
        other = kinds - {"CLOSED_PLANAR"}
        if other and not quiet:
            note(f"{path}: ROI {roi.name!r}: skipped its {', '.join(sorted(other))} contours")
        kept.append(roi)
    if not kept:
        raise InputError("no ROI has closed planar contours to draw", path, "ROIContourSequence")
    return kept


def role_of(kind):
    """(role, system) of an RT ROI Interpreted Type; (None, None) leaves both to the name:
    ORGAN, AVOIDANCE and the empty type rt-utils writes say nothing a name does not."""
    if kind in TARGET_TYPES:
        return "focus", "focus"
    if kind in BODY_TYPES:
        return "context", "body"
    return None, None


def rtstruct_labels(path):
    """``{ROINumber: LabelInfo}`` of the drawable ROIs (names, colours, roles)."""
    require("pydicom", "reading DICOM RT structure sets")
    ds = _read(path)
    return {r.number: LabelInfo(r.name, r.color, *role_of(r.kind))
            for r in _drawable(_rois(ds, path), path, quiet=True)}


def read_rtstruct(path: str | os.PathLike, spacing: Sequence[float] | None = None,
                  series: str | None = None, labels: Mapping[int, str] | None = None,
                  name: str | None = None, progress: bool = True) -> Volume:
    """An RTSTRUCT file's closed contours as label layers (a Volume or LayeredVolume).

    Parameters
    ----------
    path
        The structure set; its folder may hold the CT series it was drawn on.
    spacing
        In-plane voxel size (mm; one value or more, the first two used) of the grid made
        from the contours when no series is there (default: the contour points' step).
    series
        SeriesInstanceUID of the image series to fill on (default: the one the structure
        set references, else the one in its frame of reference).
    labels
        ROINumber -> name, overriding the ROI names.
    name, progress
        The volume's name; a progress bar past 8 ROIs.

    Returns
    -------
    Volume
        Label ids are ROINumbers; overlapping ROIs lie in separate layers.

    Examples
    --------
    >>> volume = read_rtstruct("study/RS.dcm")          # doctest: +SKIP
    >>> sorted(volume.labels.values())                  # doctest: +SKIP
    ['Body', 'GTV', 'Kidney']
    """
    from .dicom_series import SeriesGrid, image_series
    from .layered_volume import LayeredVolume, stack_boxed_masks

    require("pydicom", "reading DICOM RT structure sets")
    path = Path(path)
    ds = _read(path)
    rois = _drawable(_rois(ds, path), path)
    frames = {r.frame for r in rois if r.frame} | {
        str(getattr(f, "FrameOfReferenceUID", "")) for f in
        getattr(ds, "ReferencedFrameOfReferenceSequence", []) or []}
    frames.discard("")
    slices = image_series(path.parent)
    grid: SeriesGrid | None
    if series is not None:
        if series not in slices:
            raise InputError(f"no image series {series!r} beside the structure set", path.parent,
                             "SeriesInstanceUID")
        grid = SeriesGrid(slices[series], path.parent)
    else:
        grid = _referenced_grid(ds, slices, frames, path)
    contours = [(roi, _planar(roi, path)) for roi in rois]
    _check_flat(contours, path)
    if grid is not None:
        index_of = _grid_indexer(grid)
        shape, geometry = grid.shape, dict(spacing=grid.spacing, origin=grid.origin,
                                           direction=grid.direction)
    else:
        index_of, shape, geometry = _contour_grid(contours, spacing, path)
    items: Any = contours
    if progress and len(items) > 8:
        from ..files.progress import progress_bar

        items = progress_bar(items, desc="filling contours", unit="ROI")
    names = {}

    def masks():
        for roi, polys in items:
            names[roi.number] = roi.name
            box, inner = _fill_roi(roi, polys, index_of, shape, path)
            yield roi.number, box, inner

    layers, segments = stack_boxed_masks(masks(), shape, max(r.number for r in rois))
    if layers is None:
        raise InputError("every ROI fills no voxel on the grid", path, "ROIContourSequence")
    kept = {n: labels.get(n, names[n]) if labels else names[n] for n in segments}
    common = dict(name=name or path.stem, source=str(path), labels=kept, **geometry)
    if layers.shape[0] == 1:
        return Volume(layers[0], **common)
    return LayeredVolume(None, layers=layers,  # type: ignore[arg-type]  # no data: layers
                         segments=segments, **common)


def _referenced_grid(ds, slices, frames, path):
    """The SeriesGrid the contours were drawn on, None when the folder holds no series, or an
    error when it holds series but none in the structure set's frame of reference."""
    from .dicom_series import SeriesGrid

    if not slices:
        return None
    referenced = []
    for f in getattr(ds, "ReferencedFrameOfReferenceSequence", []) or []:
        for study in getattr(f, "RTReferencedStudySequence", []) or []:
            for s in getattr(study, "RTReferencedSeriesSequence", []) or []:
                referenced.append(str(getattr(s, "SeriesInstanceUID", "")))
    for uid in referenced:
        if uid in slices:
            return SeriesGrid(slices[uid], path.parent)
    # the slices the contours were drawn on (the first contour of each ROI says)
    drawn_on = {str(getattr(image, "ReferencedSOPInstanceUID", ""))
                for item in getattr(ds, "ROIContourSequence", []) or []
                for contour in list(getattr(item, "ContourSequence", []) or [])[:1]
                for image in getattr(contour, "ContourImageSequence", []) or []}
    for uid, files in slices.items():
        if any(str(getattr(header, "SOPInstanceUID", "")) in drawn_on for _, header in files):
            return SeriesGrid(files, path.parent)
    same_frame = [uid for uid, files in slices.items()
                  if str(getattr(files[0][1], "FrameOfReferenceUID", "")) in frames]
    if len(same_frame) == 1:
        return SeriesGrid(slices[same_frame[0]], path.parent)
    if len(same_frame) > 1:
        raise InputError(f"{len(same_frame)} series share the structure set's frame of "
                         f"reference; choose one with --series ({', '.join(same_frame)})",
                         path, "FrameOfReferenceUID")
    shown = ", ".join(sorted(frames)) or "none stated"
    raise InputError(f"the frame of reference ({shown}) matches no image series in the folder "
                     f"({len(slices)} series there)", path, "FrameOfReferenceUID")


def _planar(roi, path):
    """The ROI's closed contours as (points (N, 3), field, flat) triples, checked; ``flat``:
    fewer than 3 points or zero area."""
    out = []
    for kind, data, where in roi.contours:
        if kind != "CLOSED_PLANAR":
            continue
        points = _points(data, path, where, roi.name)
        scale = max(float(np.ptp(points, axis=0).max()), 1e-3)
        flat = len(points) < 3 or np.linalg.norm(_newell(points)) < 1e-6 * scale ** 2
        out.append((points, where, flat))
    return out


def _check_flat(contours, path):
    """Contours of fewer than 3 points or zero area are what rt-utils (OpenCV's tracing)
    writes for one- and two-pixel regions: they are drawn as the pixels they pass, with one
    note; a structure set with nothing else is an error."""
    flat = [(roi, where) for roi, polys in contours for _, where, f in polys if f]
    if not flat:
        return
    roi, where = flat[0]
    total = sum(len(polys) for _, polys in contours)
    if len(flat) == total:
        raise InputError(f"every contour has fewer than 3 points or zero area (first: ROI "
                         f"{roi.name!r})", path, f"{where}.ContourData")
    note(f"{path}: {len(flat)} of {total} contours have fewer than 3 points or zero area "
         f"(first: ROI {roi.name!r}, {where}.ContourData); drawn as the pixels they pass")


def _newell(points):
    """Area-weighted normal (twice the area long) of a closed polygon in 3-D."""
    p, q = points, np.roll(points, -1, axis=0)
    return np.array([np.sum((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])),
                     np.sum((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])),
                     np.sum((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1]))])


def _grid_indexer(grid):
    inverse = np.linalg.inv(grid.index_to_world())
    return lambda points: points @ inverse[:3, :3].T + inverse[:3, 3]


def _contour_grid(contours, spacing, path):
    """(indexer, shape, geometry) of a grid made from the contours' planes."""
    normals = [(_newell(p), where) for _, polys in contours for p, where, flat in polys
               if not flat]
    ref = normals[0][0] / np.linalg.norm(normals[0][0])
    for n, where in normals:
        if abs(np.dot(n / np.linalg.norm(n), ref)) < 1 - 1e-3:
            raise InputError("the contour planes are not parallel, and no image series in the "
                             "folder gives a grid", path, f"{where}.ContourData")
    ref = ref if ref[np.argmax(np.abs(ref))] > 0 else -ref
    helper = np.eye(3)[0] if abs(ref[0]) < 0.9 else np.eye(3)[1]
    u = helper - np.dot(helper, ref) * ref
    u /= np.linalg.norm(u)
    v = np.cross(ref, u)
    # turn the in-plane axes onto the contours' own lattice (contours traced on a CT's
    # pixels run along its rows and columns), so that they fill back as they were traced
    turn = _lattice_angle([p @ np.column_stack([u, v]) for _, polys in contours
                           for p, _, _ in polys])
    u, v = np.cos(turn) * u + np.sin(turn) * v, -np.sin(turn) * u + np.cos(turn) * v
    frame = np.column_stack([u, v, ref])
    local = [(p @ frame, where) for _, polys in contours for p, where, _ in polys]
    heights = np.array([np.median(q[:, 2]) for q, _ in local])
    levels = np.unique(np.round(heights, 3))
    if len(levels) > 1:
        gaps = np.diff(levels)
        step = float(gaps.min())
        multiples = gaps / step
        if np.max(np.abs(multiples - np.rint(multiples))) > 0.05:
            raise InputError(f"the contour planes are unevenly spaced ({gaps.min():g} to "
                             f"{gaps.max():g} mm), and no image series in the folder gives a "
                             "grid", path, "ContourData")
    else:
        step = None
    if spacing is not None:
        values = np.asarray(spacing, dtype=np.float64).reshape(-1)
        if values.size not in (1, 2, 3) or not np.all(values > 0):
            raise InputError(f"expected one to three positive values, got {list(values)}",
                             path, "spacing")
        in_plane = (float(values[0]), float(values[min(1, values.size - 1)]))
    else:
        in_plane = (_point_step(local),) * 2
    step = step or in_plane[0]
    low = np.min([q[:, :2].min(axis=0) for q, _ in local], axis=0) - np.asarray(in_plane)
    high = np.max([q[:, :2].max(axis=0) for q, _ in local], axis=0) + np.asarray(in_plane)
    shape = (int(np.ceil((high[0] - low[0]) / in_plane[0])) + 1,
             int(np.ceil((high[1] - low[1]) / in_plane[1])) + 1,
             int(round((levels[-1] - levels[0]) / step)) + 3)
    origin_local = np.array([low[0], low[1], levels[0] - step])
    spacings = np.array([in_plane[0], in_plane[1], step])
    origin = frame @ origin_local
    geometry = dict(spacing=tuple(spacings), origin=origin, direction=frame)

    def index_of(points):
        return (points @ frame - origin_local) / spacings

    return index_of, shape, geometry


def _lattice_angle(polygons):
    """The angle (radians, within +-45 degrees) of the in-plane direction most edges run
    along, modulo quarter turns; edges weighted by length."""
    d = np.concatenate([np.diff(np.vstack([q, q[:1]]), axis=0) for q in polygons])
    length = np.hypot(d[:, 0], d[:, 1])
    mean = np.sum(length * np.exp(4j * np.arctan2(d[:, 1], d[:, 0])))
    return float(np.angle(mean) / 4.0) if abs(mean) > 1e-9 * max(length.sum(), 1e-9) else 0.0


def _point_step(local):
    """The in-plane spacing when none is given: the contour points' smallest step along
    the plane's axes (contours traced on a pixel grid step by one pixel), kept within
    0.3-1 mm; else 1 mm."""
    steps = []
    for q, _ in local:
        d = np.abs(np.diff(np.vstack([q[:, :2], q[:1, :2]]), axis=0)).ravel()
        steps.append(d[d > 1e-3])
    d = np.concatenate(steps) if steps else np.zeros(0)
    if d.size:
        smallest = float(np.min(d))
        if 0.3 <= smallest <= DEFAULT_SPACING_MM:
            return smallest
    return DEFAULT_SPACING_MM


def _fill_roi(roi, polys, index_of, shape, path):
    """(box, mask inside it) of one ROI: its contours filled slice by slice."""
    by_slice = {}
    for points, where, _ in polys:
        ijk = index_of(points)
        k = np.rint(ijk[:, 2])
        if np.ptp(ijk[:, 2]) > PLANE_TOLERANCE or abs(ijk[0, 2] - k[0]) > PLANE_TOLERANCE:
            raise InputError(f"ROI {roi.name!r}: the contour does not lie in a slice plane of "
                             "the grid (oblique to the series' slices, or between them)", path,
                             f"{where}.ContourData")
        k = int(k[0])
        if not 0 <= k < shape[2]:
            raise InputError(f"ROI {roi.name!r}: the contour lies outside the series' slices "
                             f"(slice {k} of {shape[2]})", path, f"{where}.ContourData")
        by_slice.setdefault(k, []).append(ijk[:, :2])
    every = np.concatenate([p for ps in by_slice.values() for p in ps])
    lo = np.clip(np.floor(every.min(axis=0)).astype(int) - 1, 0, np.array(shape[:2]) - 1)
    hi = np.clip(np.ceil(every.max(axis=0)).astype(int) + 2, 1, np.array(shape[:2]))
    k0, k1 = min(by_slice), max(by_slice) + 1
    inner = np.zeros((hi[0] - lo[0], hi[1] - lo[1], k1 - k0), dtype=bool)
    for k, ps in by_slice.items():
        inner[:, :, k - k0] = fill_polygons([p - lo for p in ps], inner.shape[:2])
    box = (slice(int(lo[0]), int(hi[0])), slice(int(lo[1]), int(hi[1])), slice(k0, k1))
    return box, inner
