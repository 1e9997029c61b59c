"""Where a scene's volumes come from: packaged data sets, the phantom, or files.

A source is named in a scene file either by a built-in name (``liver-ct:image``,
``liver-ct:labels``, ``liver-ct:derived``, ``invesalius:cranium``,
``phantom:neck``), by a file path (``.nii``, ``.nii.gz``, ``.mrc``, ``.inv3``,
``.nrrd``, ``.seg.nrrd``) or by a folder (a TotalSegmentator mask
folder or a DICOM series).
Each source can say whether its data are there, fingerprint itself for the
surface cache and list its labels without loading anything heavy.  Every
source loads as a Volume in the world frame, patient LPS; the readers say
how each format's frame is converted.
"""

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..files.cache import file_fingerprint
from ..files.formats import INPUT_FORMATS, input_format, suffix_of

# The volume formats of the registry: segmentations and intensity images.
VOLUME_FORMATS = tuple(f for f in INPUT_FORMATS if f.kind in ("segmentation", "volume"))
BUILTIN_SOURCES = ("liver-ct:image", "liver-ct:labels", "liver-ct:derived",
                   "invesalius:cranium", "phantom:neck")


@dataclass(frozen=True)
class LabelInfo:
    """One row of a label table: id -> name, and optionally colour and role; ``system``
    (a body system the file states, e.g. a structure set's EXTERNAL is the body) and
    ``meaning`` (a coded description, e.g. a SEG segment's property type) help a starter
    scene draw it."""

    name: str
    color: tuple | None = None
    role: str | None = None
    system: str | None = None
    meaning: str | None = None


def _module_file(module_name):
    import importlib

    return Path(importlib.import_module(module_name).__file__)


def volume_suffix(path):
    """The volume format suffix ``path``'s name ends with (``.seg.nrrd``, ``.nii.gz``, ...)."""
    return suffix_of(path, VOLUME_FORMATS)


@dataclass
class VolumeSource:
    """A named volume of a scene: a built-in data set or a file, plus reading options."""

    spec: str
    path: Path = None
    spacing: tuple = None
    labels: dict = None  # id -> LabelInfo, given by the scene for files
    series: str = None   # a DICOM study folder's SeriesInstanceUID to read
    # the table the file records, read once: a scene asks for it once per structure
    _file_table: dict = field(default=None, init=False, repr=False, compare=False)

    def check(self, where, field="source"):
        """Fail now, naming ``where``, if the data are missing."""
        from . import readers as vs

        if self.spec.startswith("liver-ct:"):
            try:
                vs.liver_data_dir()
            except InputError as exc:
                raise InputError(exc.reason, where, field) from None
        elif self.spec == "invesalius:cranium":
            try:
                vs.cranium_path()
            except InputError as exc:
                raise InputError(exc.reason, where, field) from None
        elif self.path is not None:
            if not self.path.exists():
                raise InputError(f"no such file: {self.path}", where, field)
            if self.path.is_dir():
                try:
                    folder_format(self.path)
                except InputError as exc:
                    raise InputError(f"{exc.reason}: {self.path}", where, field) from None
            elif not self.path.is_file():
                raise InputError(f"not a regular file: {self.path}", where, field)

    def label_table(self):
        from . import liver_structures
        from . import neck_phantom
        from . import readers as volume_source

        if self.spec == "liver-ct:labels":
            return {i: LabelInfo(n) for i, n in volume_source.LIVER_LABELS.items()}
        if self.spec == "liver-ct:derived":
            return {i: LabelInfo(n) for i, n in liver_structures.DERIVED_LABELS.items()}
        if self.spec == "phantom:neck":
            return {s.label: LabelInfo(s.name, s.color, s.role) for s in neck_phantom.STRUCTURES}
        if self.labels or self.path is None:
            return dict(self.labels or {})
        if self._file_table is None:
            self._file_table = file_labels(self.path, self.series)
        return dict(self._file_table)

    def fingerprint(self):
        """What the volume's content depends on, for the surface cache key."""
        from . import readers as vs

        parts = {"spec": self.spec, "spacing": None if self.spacing is None else list(self.spacing)}
        if self.series is not None:
            parts["series"] = self.series
        if self.spec.startswith("liver-ct:"):
            folder = vs.liver_data_dir()
            parts["files"] = [file_fingerprint(folder / "img_117.mrc"),
                              file_fingerprint(folder / "lab_117.mrc")]
            parts["code"] = [file_fingerprint(_module_file("pystipple.volumes.readers")),
                             file_fingerprint(_module_file("pystipple.volumes.liver_structures"))]
        elif self.spec == "invesalius:cranium":
            parts["files"] = [file_fingerprint(vs.cranium_path())]
            parts["code"] = [file_fingerprint(_module_file("pystipple.volumes.readers"))]
        elif self.spec == "phantom:neck":
            parts["code"] = [file_fingerprint(_module_file("pystipple.volumes.neck_phantom"))]
        else:
            # an RTSTRUCT or SEG file is filled on the grid of the series beside it
            beside = self.path.is_file() and (input_format(self.path, ("segmentation",))
                                              or VOLUME_FORMATS[0]).content is not None
            folder = self.path if self.path.is_dir() else self.path.parent if beside else None
            files = (sorted(p for p in folder.iterdir() if p.is_file())
                     if folder is not None else [self.path])
            parts["files"] = [file_fingerprint(p) for p in files]
            parts["code"] = [file_fingerprint(_module_file(m)) for m in READER_MODULES]
        return parts

    def load(self):
        from . import readers as vs

        if self.spec == "liver-ct:image":
            return vs.read_liver_ct()
        if self.spec == "liver-ct:labels":
            return vs.read_liver_labels()
        if self.spec == "liver-ct:derived":
            from .liver_structures import derive_liver_labels

            return derive_liver_labels(vs.read_liver_ct(), vs.read_liver_labels())
        if self.spec == "invesalius:cranium":
            return vs.read_inv3(vs.cranium_path())
        if self.spec == "phantom:neck":
            from .neck_phantom import neck_phantom

            return neck_phantom()
        fmt = folder_format(self.path) if self.path.is_dir() else input_format(
            self.path, ("segmentation", "volume"))
        options = {"labels": {i: info.name for i, info in self.label_table().items()},
                   "spacing": self.spacing, "series": self.series}
        return fmt.load()(self.path, **{k: options[k] for k in fmt.options})


def resolve_source(spec, base_dir, where, field="source"):
    """A VolumeSource for a scene's ``source`` string (paths relative to the scene file)."""
    if not isinstance(spec, str) or not spec:
        raise InputError(f"expected a built-in name or a file path, got {spec!r}", where, field)
    if ":" in spec and not Path(spec).suffix:
        key = spec.lower()
        if key not in BUILTIN_SOURCES:
            raise InputError(f"unknown data set {spec!r}; use one of {', '.join(BUILTIN_SOURCES)} "
                             "or a file path", where, field)
        return VolumeSource(key)
    path = Path(spec).expanduser()
    if not path.is_absolute():
        path = Path(base_dir) / path
    if path.is_dir():
        return VolumeSource(spec, path=path)
    # a .dcm file is read by content: one that is neither RTSTRUCT nor SEG says why
    if input_format(path, ("segmentation", "volume")) is None and (
            volume_suffix(path) is None or path.is_file()):
        from .dicom_study import undrawn_file_error

        error = undrawn_file_error(path)
        if error is not None:
            raise error
        known = ", ".join(s for f in VOLUME_FORMATS for s in f.suffixes)
        raise InputError(f"unsupported volume format {spec!r}; use one of {known}, or a folder "
                         "of masks or DICOM slices", where, field)
    return VolumeSource(spec, path=path)


READER_MODULES = ("pystipple.volumes.readers", "pystipple.volumes.nrrd_files",
                  "pystipple.volumes.totalsegmentator", "pystipple.volumes.dicom_series",
                  "pystipple.volumes.layered_volume", "pystipple.volumes.dicom_files",
                  "pystipple.volumes.dicom_study", "pystipple.volumes.rtstruct",
                  "pystipple.volumes.dicom_seg", "pystipple.volumes.polygon_fill")


def folder_format(folder):
    """The registry's folder format of ``folder``: a mask folder (TotalSegmentator) or a
    DICOM series, recognised by content."""
    found = input_format(folder, ("segmentation", "volume"))
    if found is None:
        raise InputError("the folder holds neither NIfTI masks (.nii.gz, .nii) nor DICOM "
                         "files", folder, "source")
    return found


def file_labels(path, series=None):
    """The label table a file or folder records itself (names, colours), or {}.

    Read from headers and names only: a mask folder's file names, a
    ``.seg.nrrd``'s segment fields, a NIfTI's TotalSegmentator extension, a label
    table file of the same name beside a NIfTI or NRRD (``atlas.txt`` beside
    ``atlas.nii.gz``), or the nnU-Net ``dataset.json`` beside or above it.
    """
    path = Path(path)
    if path.is_dir():
        fmt = folder_format(path)
        if fmt.function.startswith("pystipple.volumes.dicom_study:"):
            from .dicom_study import study_labels

            return study_labels(path, series)
        if fmt.kind == "segmentation":  # a mask folder: names from its files
            from .totalsegmentator import folder_labels

            return folder_labels(path)
        return {}
    fmt = input_format(path, ("segmentation", "volume")) if path.is_file() else None
    if fmt is not None and fmt.content is not None:  # an RTSTRUCT or SEG file
        from .dicom_study import object_labels

        return object_labels(path)
    suffix = volume_suffix(path)
    if suffix == ".seg.nrrd":
        from .nrrd_files import seg_nrrd_labels

        return seg_nrrd_labels(path)
    if suffix in (".nii", ".nii.gz") and path.is_file():
        from .totalsegmentator import multilabel_names

        table = multilabel_names(path)
        if table:
            return table
    beside = side_table(path)
    if beside is not None:
        from .label_tables import read_label_table

        return read_label_table(beside)
    if suffix in (".nii", ".nii.gz"):
        from .nnunet import dataset_labels, find_dataset_json

        found = find_dataset_json(path)
        return dataset_labels(found) if found else {}
    return {}


SIDE_TABLE_SUFFIXES = (".txt", ".csv", ".ctbl", ".lut", ".label")


def side_table(path):
    """A label table with the volume's name beside it (``atlas.nii.gz`` -> ``atlas.txt``)."""
    path = Path(path)
    suffix = volume_suffix(path)
    if suffix is None:
        return None
    stem = path.name[:-len(suffix)]
    for ending in SIDE_TABLE_SUFFIXES:
        candidate = path.with_name(stem + ending)
        if candidate.is_file():
            return candidate
    return None
