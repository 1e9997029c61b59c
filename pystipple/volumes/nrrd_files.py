"""NRRD volumes (pynrrd): plain label maps or images, and 3D Slicer segmentations (``.seg.nrrd``).

The geometry comes from ``space``, ``space directions`` and ``space origin``
and is turned into pystipple's LPS world: a file in ``right-anterior-superior``
space has its x and y negated.  A file without ``space`` is taken as LPS with
its ``spacings``.  A Slicer segmentation stores its segments in the
``Segment{N}_*`` fields: ``Name``, ``Color`` (three values in [0, 1]),
``LabelValue`` and ``Layer`` (the index along the first, list axis of a 4-D
file when segments overlap).
"""

import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from .labels import LabelInfo
from .volume import Volume

# NRRD space -> sign of each axis in LPS.
SPACE_TO_LPS = {
    "left-posterior-superior": (1.0, 1.0, 1.0), "lps": (1.0, 1.0, 1.0),
    "right-anterior-superior": (-1.0, -1.0, 1.0), "ras": (-1.0, -1.0, 1.0),
    "left-anterior-superior": (1.0, -1.0, 1.0), "las": (1.0, -1.0, 1.0),
}
SEGMENT_FIELD = re.compile(r"^Segment(\d+)_(\w+)$")


def _nrrd():
    return require("nrrd", "reading NRRD volumes")


def read_header(path):
    from .readers import _check_file

    path = _check_file(path, "source")
    nrrd = _nrrd()
    try:
        return nrrd.read_header(str(path))
    except Exception as exc:  # pynrrd raises NRRDError, ValueError, ... on bad headers
        raise InputError(f"cannot read the NRRD header: {exc}", path, "header") from None


def geometry(header, path, spatial_axes):
    """(spacing, origin, direction) in LPS for the spatial axes (indices into the header)."""
    space = header.get("space")
    if space is None:
        spacings = header.get("spacings")
        spacing = (np.ones(3) if spacings is None
                   else np.asarray(spacings, dtype=np.float64)[spatial_axes])
        if not np.all(np.isfinite(spacing)) or np.any(spacing == 0):
            raise InputError(f"expected finite non-zero spacings, got {spacings}", path,
                             "spacings")
        return spacing, np.zeros(3), np.eye(3)
    key = str(space).lower()
    if key not in SPACE_TO_LPS:
        raise InputError(f"space {space!r} is not a patient frame pystipple can place (use "
                         "left-posterior-superior, right-anterior-superior or "
                         "left-anterior-superior)", path, "space")
    sign = np.asarray(SPACE_TO_LPS[key])
    directions = header.get("space directions")
    if directions is None:
        raise InputError("the header has a space but no space directions", path,
                         "space directions")
    axes = np.asarray(directions, dtype=np.float64)[spatial_axes]  # rows: one per axis
    if axes.shape != (3, 3) or not np.all(np.isfinite(axes)):
        raise InputError(f"expected three finite direction vectors, got {directions}", path,
                         "space directions")
    origin = np.asarray(header.get("space origin", np.zeros(3)), dtype=np.float64)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise InputError(f"expected three finite values, got {origin}", path, "space origin")
    columns = axes.T * sign[:, None]
    spacing = np.linalg.norm(columns, axis=0)
    if np.any(spacing == 0):
        raise InputError("a space direction has length 0", path, "space directions")
    return spacing, origin * sign, columns / spacing


def _read(path):
    from .readers import _check_file

    path = _check_file(path, "source")
    nrrd = _nrrd()
    try:
        data, header = nrrd.read(str(path), index_order="F")
    except Exception as exc:
        raise InputError(f"cannot read the file as NRRD: {exc}", path, "data") from None
    return path, np.asarray(data), header


def read_nrrd(path, name=None, labels=None):
    """A 3-D NRRD image or label map, in LPS."""
    path, data, header = _read(path)
    if data.ndim != 3:
        raise InputError(f"expected a 3-D volume, got shape {data.shape} (a 4-D Slicer "
                         "segmentation should be named .seg.nrrd)", path, "sizes")
    spacing, origin, direction = geometry(header, path, [0, 1, 2])
    return Volume(data, spacing=spacing, origin=origin, direction=direction,
                  name=name or path.name.split(".")[0], source=str(path),
                  labels=dict(labels or {}))


# -- 3D Slicer segmentations ----------------------------------------------------------
def segment_fields(header, path):
    """The ``Segment{N}_*`` fields by segment index; an error when there are none."""
    segments = {}
    for key, value in header.items():
        m = SEGMENT_FIELD.match(key)
        if m:
            segments.setdefault(int(m.group(1)), {})[m.group(2)] = str(value).strip()
    if not segments:
        raise InputError("no Segment0_* fields: not a 3D Slicer segmentation (read a plain "
                         "label map with a .nrrd name)", path, "Segment0_Name")
    return dict(sorted(segments.items()))


def _segments(header, path, layer_count):
    """Per segment: (index, name, colour, layer, value)."""
    out = []
    for index, f in segment_fields(header, path).items():
        field = f"Segment{index}_"
        name = f.get("Name") or f.get("ID")
        if not name:
            raise InputError("the segment has no name", path, field + "Name")
        color = None
        if f.get("Color"):
            try:
                color = tuple(float(v) for v in f["Color"].split())
            except ValueError:
                color = ()
            if len(color) != 3 or not all(0.0 <= c <= 1.0 for c in color):
                raise InputError(f"expected three values in [0, 1], got {f['Color']!r}", path,
                                 field + "Color")
        try:
            # Files from before label values and layers: one binary layer per segment.
            value = int(f.get("LabelValue", 1))
            layer = int(f.get("Layer", index if layer_count > 1 else 0))
        except ValueError as exc:
            raise InputError(f"expected an integer: {exc}", path, field + "LabelValue") from None
        if value <= 0:
            raise InputError(f"label values must be positive, got {value}", path,
                             field + "LabelValue")
        if not 0 <= layer < layer_count:
            raise InputError(f"layer {layer} does not exist (the file has {layer_count})", path,
                             field + "Layer")
        out.append((index, name, color, layer, value))
    pairs = [(layer, value) for _, _, _, layer, value in out]
    if len(set(pairs)) != len(pairs):
        raise InputError("two segments share a layer and a label value", path, "Segment*_Layer")
    return out


def _segment_ids(segments):
    """Label values when they tell segments apart, else segment index + 1."""
    values = [value for *_, value in segments]
    if len(set(values)) == len(values):
        return values
    return [index + 1 for index, *_ in segments]


def _layer_count(header):
    sizes = list(header.get("sizes", []))
    return int(sizes[0]) if len(sizes) == 4 else 1


def seg_nrrd_labels(path):
    """``{id: LabelInfo}`` of a ``.seg.nrrd`` from its header alone."""
    header = read_header(path)
    segments = _segments(header, Path(path), _layer_count(header))
    return {seg_id: LabelInfo(name, color) for seg_id, (_, name, color, _, _) in
            zip(_segment_ids(segments), segments)}


def read_seg_nrrd(path, name=None):
    """A 3D Slicer segmentation: a label Volume, or a LayeredVolume when segments overlap."""
    from .layered_volume import LayeredVolume

    path, data, header = _read(path)
    if data.size == 1:
        raise InputError("the segmentation holds no voxels (Slicer saves an empty one as a "
                         "single voxel)", path, "sizes")
    if data.ndim == 3:
        layers = data[None]
    elif data.ndim == 4:
        layers = data
    else:
        raise InputError(f"expected 3 spatial axes and at most one layer axis, got shape "
                         f"{data.shape}", path, "sizes")
    if not (np.issubdtype(layers.dtype, np.integer) or layers.dtype == bool):
        raise InputError(f"expected integer label values, got {layers.dtype}", path, "type")
    segments = _segments(header, path, layers.shape[0])
    ids = _segment_ids(segments)
    spatial = [0, 1, 2] if data.ndim == 3 else [1, 2, 3]
    spacing, origin, direction = geometry(header, path, spatial)
    names = {seg_id: seg[1] for seg_id, seg in zip(ids, segments)}
    common = dict(spacing=spacing, origin=origin, direction=direction,
                  name=name or path.name.split(".")[0], source=str(path), labels=names)
    if layers.shape[0] == 1 and all(seg_id == seg[4] for seg_id, seg in zip(ids, segments)):
        return Volume(layers[0], **common)
    return LayeredVolume(None, layers=layers,
                         segments={seg_id: (seg[3], seg[4]) for seg_id, seg in zip(ids, segments)},
                         **common)
