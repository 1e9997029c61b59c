"""TotalSegmentator output: a folder of one NIfTI mask per structure, or its multilabel file.

In a folder, a structure's name is its file's name (``liver.nii.gz`` ->
``liver``); ids number the masks in name order from 1.  Empty masks are
skipped with a note.  A multilabel file (``--ml``) records its class names in
a NIfTI header extension (code 0) holding a Caret XML ``LabelTable`` of
``<Label Key="id" Red= Green= Blue=>name</Label>`` rows.
"""

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from .labels import LabelInfo
from .notes import note

NIFTI_SUFFIXES = (".nii.gz", ".nii")


def _stem(path):
    name = path.name
    for suffix in NIFTI_SUFFIXES:
        if name.lower().endswith(suffix):
            return name[:-len(suffix)]
    return None


def mask_files(folder):
    """``{name: path}`` of the NIfTI files in ``folder``, in name order."""
    folder = Path(folder)
    return {_stem(p): p for p in sorted(folder.iterdir())
            if p.is_file() and _stem(p) is not None}


def folder_labels(folder):
    """``{id: LabelInfo}`` from the file names alone (nothing is read)."""
    files = mask_files(folder)
    if not files:
        raise InputError("no NIfTI masks (.nii.gz, .nii) in the folder", folder, "source")
    return {i: LabelInfo(name) for i, name in enumerate(files, 1)}


def read_mask_folder(folder, name=None, progress=True):
    """The masks of a folder as one segmentation (a LayeredVolume where masks overlap)."""
    from .layered_volume import LayeredVolume, stack_masks
    from .readers import read_nifti
    from .volume import Volume

    folder = Path(folder)
    labels = folder_labels(folder)
    files = mask_files(folder)
    kept, empty = {}, []
    items = list(zip(labels, files.items()))
    if progress and len(items) > 8:
        from ..files.progress import progress_bar

        items = progress_bar(items, desc="reading masks", unit="mask")
    grid = {}

    def masks():
        for seg_id, (mask_name, path) in items:
            volume = read_nifti(path)
            data = volume.data
            # min/max, not np.unique: a whole-body mask has 10^8 voxels
            low, high = data.min(), data.max()
            binary = low >= 0 and high <= 1 and (np.issubdtype(data.dtype, np.integer)
                                                 or data.dtype == bool
                                                 or bool(np.all((data == 0) | (data == 1))))
            if not binary:
                shown = ", ".join(f"{v:g}" for v in np.unique(data)[:6])
                raise InputError(f"not a binary mask (values {shown}, ...); a label map is "
                                 "read on its own, not in a mask folder", path, "data")
            reference = grid.setdefault("reference", volume)
            if volume.shape != reference.shape or not np.allclose(
                    volume.index_to_world(), reference.index_to_world(), atol=1e-4):
                raise InputError(f"the mask's grid differs from {reference.source}'s "
                                 f"({volume.shape} vs {reference.shape})", path, "affine")
            if high == 0:
                empty.append(mask_name)
                continue
            kept[seg_id] = mask_name
            yield seg_id, data == 1

    layers, segments = stack_masks(masks(), max(labels))
    if empty:
        note(f"{folder}: skipped {len(empty)} empty mask{'s' if len(empty) > 1 else ''}: "
             f"{', '.join(empty)}")
    if layers is None:
        raise InputError("every mask in the folder is empty", folder, "source")
    reference = grid["reference"]
    common = dict(spacing=reference.spacing, origin=reference.origin,
                  direction=reference.direction, name=name or folder.name, source=str(folder),
                  labels=kept)
    if layers.shape[0] == 1:
        return Volume(layers[0], **common)
    return LayeredVolume(None, layers=layers, segments=segments, **common)


def multilabel_names(path, cache=True):
    """``{id: LabelInfo}`` recorded in a NIfTI's Caret XML extension, or {} when there is none.

    The answer is kept in the cache folder under the file's fingerprint, so a
    scene that names its labels does not load nibabel (and the packages it
    imports, half a second) again until the file changes.
    """
    if not cache:
        return _read_multilabel_names(path)
    from ..files.atomic import atomic_output
    from ..files.cache import default_cache_dir

    try:
        key = multilabel_key(path)
    except OSError:  # unreadable: the reader says why
        return _read_multilabel_names(path)
    kept = default_cache_dir() / "labels" / f"{key}.json"
    try:
        rows = json.loads(kept.read_text(encoding="utf-8"))
        return {int(i): LabelInfo(name, tuple(color) if color else None)
                for i, name, color in rows}
    except (OSError, ValueError, TypeError):
        pass
    table = _read_multilabel_names(path)
    try:
        kept.parent.mkdir(parents=True, exist_ok=True)
        with atomic_output(kept) as tmp:
            tmp.write_text(json.dumps([[i, info.name, info.color] for i, info in table.items()]),
                           encoding="utf-8")
    except (OSError, InputError):  # a read-only cache: read the header again next time
        pass
    return table


def multilabel_key(path):
    """The cache entry of ``path``'s label names: its content and the reading code."""
    from ..files.cache import cache_key, file_fingerprint
    from ..files.code_key import code_version

    return cache_key({"nifti labels": file_fingerprint(path), "code": code_version(__name__)})


def _read_multilabel_names(path):
    nibabel = require("nibabel", "reading NIfTI volumes")
    try:
        header = nibabel.load(str(path)).header
    except Exception as exc:
        raise InputError(f"cannot read the file as NIfTI: {exc}", path, "header") from None
    for ext in getattr(header, "extensions", []):
        content = ext.get_content()
        if isinstance(content, (bytes, bytearray)) and b"LabelTable" in content:
            return _label_table_xml(bytes(content), path)
    return {}


def _label_table_xml(content, path):
    try:
        root = ET.fromstring(content.decode("utf-8", "replace").strip().rstrip("\x00"))
    except ET.ParseError as exc:
        raise InputError(f"the label table extension is not valid XML: {exc}", path,
                         "extension") from None
    table = {}
    for label in root.iter("Label"):
        try:
            key = int(label.get("Key"))
        except (TypeError, ValueError):
            raise InputError(f"a Label has no integer Key ({label.get('Key')!r})", path,
                             "extension") from None
        name = (label.text or "").strip()
        if key <= 0 or not name:
            continue
        try:
            color = tuple(float(label.get(c)) for c in ("Red", "Green", "Blue"))
        except (TypeError, ValueError):
            color = None
        if color is not None and not all(0.0 <= c <= 1.0 for c in color):
            color = None
        table[key] = LabelInfo(name, color)
    return table
