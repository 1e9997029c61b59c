"""A DICOM study folder: a CT series with RT structure sets and segmentations beside it.

The folder's objects are told apart by Modality.  What is drawn is an
RTSTRUCT (the first by name), else a SEG; ``series`` (a SeriesInstanceUID)
chooses another object, or names the image series to read as the CT.  One
note line says what was chosen and what was skipped.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from .dicom_files import NON_IMAGE_MODALITIES, dicom_files, dicom_kind, read_dataset
from .notes import note

DRAWN_MODALITIES = ("RTSTRUCT", "SEG")




def is_rtstruct(path):
    return dicom_kind(path) == "RTSTRUCT"


def is_seg(path):
    return dicom_kind(path) == "SEG"


def study_objects(folder):
    """The RTSTRUCT and SEG files of ``folder`` (by Modality), in name order."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return [p for p in dicom_files(folder) if dicom_kind(p) in DRAWN_MODALITIES]


def undrawn_file_error(path: str | os.PathLike[str]) -> InputError | None:
    """Why a file named .dcm (or a DICOM file) is no input: an InputError naming the field,
    or None for a file that is no DICOM at all and has another suffix."""
    path = Path(path)
    kind = dicom_kind(path) if path.is_file() else None
    if kind is None:
        if path.suffix.lower() != ".dcm" or not path.is_file():
            return None
        read_dataset(path, stop_before_pixels=True)  # raises, naming what is wrong
        return InputError("not a DICOM object pystipple reads (no Modality)", path, "Modality")
    if kind not in NON_IMAGE_MODALITIES:
        return InputError(f"one {kind} slice: give its folder (the series, or the study with "
                          "its RTSTRUCT or SEG)", path, "Modality")
    return InputError(f"a {kind} object; pystipple draws RTSTRUCT and SEG objects", path,
                      "Modality")


@dataclass(frozen=True)
class StudyObject:
    path: Path
    modality: str
    series: str
    description: str


def inventory(folder):
    """(objects to draw, {image series UID: slice count}) of a study folder."""
    objects, images = [], {}
    for path in dicom_files(folder):
        kind = dicom_kind(path)
        if kind in DRAWN_MODALITIES:
            ds = read_dataset(path, stop_before_pixels=True)
            objects.append(StudyObject(path, kind, str(getattr(ds, "SeriesInstanceUID", "")),
                                       str(getattr(ds, "SeriesDescription", "") or "")))
        elif kind is not None and kind not in NON_IMAGE_MODALITIES:
            from .dicom_series import is_image_slice

            ds = read_dataset(path, stop_before_pixels=True)
            if is_image_slice(ds):
                uid = str(getattr(ds, "SeriesInstanceUID", ""))
                images[uid] = images.get(uid, 0) + 1
    return objects, images


def choose(folder, series=None, quiet=False):
    """The StudyObject drawn from ``folder`` (or, where ``series`` names an image series,
    that series' UID as a string), with a note naming what was chosen and skipped."""
    folder = Path(folder)
    objects, images = inventory(folder)
    known = [o.series for o in objects] + list(images)
    if series is not None:
        picked = [o for o in objects if o.series == series]
        if not picked and series in images:
            return series
        if not picked:
            raise InputError(f"no series {series!r} in the folder; it holds "
                             f"{', '.join(known) or 'none'}", folder, "SeriesInstanceUID")
        chosen = picked[0]
    else:
        if not objects:
            raise InputError("the folder holds no RTSTRUCT or SEG file", folder, "Modality")
        chosen = sorted(objects, key=lambda o: (DRAWN_MODALITIES.index(o.modality),
                                                o.path.name))[0]
    if not quiet:
        skipped = [f"{o.modality} {o.path.name} (series {o.series})" for o in objects
                   if o is not chosen]
        skipped += [f"CT series {uid} ({count} slices)"
                    for uid, count in images.items()]
        text = f"{folder}: drawing {chosen.modality} {chosen.path.name} (series {chosen.series})"
        if skipped:
            text += "; beside it " + "; ".join(skipped)
        if len(objects) > 1:
            text += "; --series UID draws another"
        note(text)
    return chosen


def read_study(folder, spacing=None, series=None, labels=None, name=None):
    """The segmentation drawn from a study folder, or its CT where ``series`` names an
    image series."""
    folder = Path(folder)
    chosen = choose(folder, series)
    if isinstance(chosen, str):
        from .dicom_series import read_dicom_series

        return read_dicom_series(folder, name=name, series=chosen)
    if chosen.modality == "RTSTRUCT":
        from .rtstruct import read_rtstruct

        return read_rtstruct(chosen.path, spacing=spacing, labels=labels, name=name)
    from .dicom_seg import read_dicom_seg

    return read_dicom_seg(chosen.path, labels=labels, name=name)


def study_labels(folder, series=None):
    """The label table of the object a study folder draws."""
    chosen = choose(folder, series, quiet=True)
    if isinstance(chosen, str):
        return {}
    return object_labels(chosen.path)


def object_labels(path):
    """The label table an RTSTRUCT or SEG file records."""
    if is_rtstruct(path):
        from .rtstruct import rtstruct_labels

        return rtstruct_labels(path)
    from .dicom_seg import seg_labels

    return seg_labels(path)


def context_series(path: str | os.PathLike[str]) -> tuple[Path, str] | None:
    """(folder, SeriesInstanceUID) of the CT beside an RTSTRUCT or SEG (a study folder, or
    such a file's folder), to draw its skin; None where there is none, or several."""
    path = Path(path)
    folder = path if path.is_dir() else path.parent
    if not (path.is_dir() and study_objects(path)) and not (
            path.is_file() and dicom_kind(path) in DRAWN_MODALITIES):
        return None
    images = inventory(folder)[1]
    return (folder, next(iter(images))) if len(images) == 1 else None
