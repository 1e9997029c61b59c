"""Every file format pystipple reads and every one it writes: one table each.

Each row says which suffixes (or, for a folder, which content) name the
format, what kind of thing it holds, the function that reads or writes it
and the extra it needs.  Functions are named by module path and imported
when a file is read or written, so any layer can ask what a name means
without loading the layers (or the libraries) that handle it.  The
README's format tables are checked against these tables by a test.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError

# What an input holds.  A mesh is drawn as it is; a scene says what to draw; a
# segmentation is drawn with the starter scene ``pystipple scene init`` writes; a
# volume (an intensity image) is a scene's source.
INPUT_KINDS = ("mesh", "scene", "segmentation", "volume")
# What an output holds: one image, drawn in tiles and streamed (PNG) or from one array;
# dots and lines as vector elements; a page that draws in the reader's browser; or frames.
OUTPUT_KINDS = ("streamed image", "image", "vector", "page", "animation")


@dataclass(frozen=True)
class FileFormat:
    """One format: its ``name``, ``suffixes`` (lower case), ``kind``, ``function``
    (``"module:name"``), the pip ``extra`` it needs (None: the core install), the
    keyword ``options`` its reader takes, ``detect`` (``"module:name"`` of a test of a
    folder's content, for folder formats), ``content`` (``"module:name"`` of a test of a
    file's content, for formats that share a suffix or whose files may lack one: DICOM)
    and ``max_side`` (the most pixels an image of the format can have on a side; None: no
    limit)."""

    name: str
    suffixes: tuple
    kind: str
    function: str
    extra: str | None = None
    options: tuple = ()
    detect: str | None = None
    max_side: int | None = None
    content: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in INPUT_KINDS + OUTPUT_KINDS:
            raise ValueError(f"{self.name}: unknown kind {self.kind!r}")
        if not self.suffixes and self.detect is None:
            raise ValueError(f"{self.name}: a format needs suffixes or a content test")

    @property
    def folder(self) -> bool:
        return self.detect is not None

    @property
    def modules(self) -> tuple[str, ...]:
        """The modules of the function and the content test (for cache keys: what a
        read reaches through this row, ``files.code_key``)."""
        return tuple(dict.fromkeys(name.partition(":")[0] for name in (self.function, self.detect)
                                   if name))

    def load(self) -> Callable[..., Any]:
        """The reading or writing function."""
        return _function(self.function)

    def matches_folder(self, path: Path) -> bool:
        return self.detect is not None and bool(_function(self.detect)(path))

    def matches_file(self, path: Path) -> bool:
        """True unless the format tests content and ``path``'s content fails the test."""
        return self.content is None or bool(_function(self.content)(path))


def _function(name: str):
    module, _, attribute = name.partition(":")
    return getattr(importlib.import_module(module), attribute)


INPUT_FORMATS = (
    FileFormat("STL mesh", (".stl",), "mesh", "pystipple.geometry.mesh_files:read_stl_or_ply"),
    FileFormat("PLY mesh", (".ply",), "mesh", "pystipple.geometry.mesh_files:read_stl_or_ply"),
    FileFormat("OBJ mesh", (".obj",), "mesh", "pystipple.geometry.mesh_files:read_trimesh_file"),
    FileFormat("OFF mesh", (".off",), "mesh", "pystipple.geometry.mesh_files:read_trimesh_file"),
    FileFormat("VTK legacy mesh", (".vtk",), "mesh", "pystipple.geometry.vtk_files:read_vtk",
               "vtk"),
    FileFormat("VTK XML poly data", (".vtp",), "mesh", "pystipple.geometry.vtk_files:read_vtk",
               "vtk"),
    FileFormat("scene", (".toml",), "scene", "pystipple.scene.loader:load_scene"),
    FileFormat("3D Slicer segmentation", (".seg.nrrd",), "segmentation",
               "pystipple.volumes.nrrd_files:read_seg_nrrd", "volumes"),
    FileFormat("NRRD label map", (".nrrd",), "segmentation",
               "pystipple.volumes.nrrd_files:read_nrrd", "volumes", ("labels",)),
    FileFormat("NIfTI label map", (".nii", ".nii.gz"), "segmentation",
               "pystipple.volumes.readers:read_nifti", "volumes", ("labels",)),
    FileFormat("TotalSegmentator mask folder", (), "segmentation",
               "pystipple.volumes.totalsegmentator:read_mask_folder", "volumes",
               detect="pystipple.volumes.totalsegmentator:mask_files"),
    FileFormat("MRC volume", (".mrc", ".map"), "volume", "pystipple.volumes.readers:read_mrc",
               "volumes", ("spacing", "labels")),
    FileFormat("InVesalius project", (".inv3",), "volume", "pystipple.volumes.readers:read_inv3",
               "volumes"),
    # DICOM objects are told apart by their Modality, read from the file's first elements;
    # a file named without .dcm is recognised by its content.
    FileFormat("DICOM RT structure set", (".dcm",), "segmentation",
               "pystipple.volumes.rtstruct:read_rtstruct", "volumes",
               ("spacing", "series", "labels"), content="pystipple.volumes.dicom_study:is_rtstruct"),
    FileFormat("DICOM segmentation", (".dcm",), "segmentation",
               "pystipple.volumes.dicom_seg:read_dicom_seg", "volumes", ("labels",),
               content="pystipple.volumes.dicom_study:is_seg"),
    # A study folder: a CT series with RT structure sets or segmentations beside it.
    FileFormat("DICOM study folder", (), "segmentation",
               "pystipple.volumes.dicom_study:read_study", "volumes",
               ("spacing", "series", "labels"),
               detect="pystipple.volumes.dicom_study:study_objects"),
    FileFormat("DICOM series folder", (), "volume",
               "pystipple.volumes.dicom_series:read_dicom_series", "volumes",
               detect="pystipple.volumes.dicom_series:dicom_files"),
)

OUTPUT_FORMATS = (
    FileFormat("PNG", (".png",), "streamed image", "pystipple.output.png_stream:write_png_bands"),
    # Pillow writes these from one image in memory: at most 16384 x 16384 pixels (0.8 GB, as
    # one window), below the formats' own limits (JPEG 65500 a side; TIFF and BMP none a
    # side, 4 GiB a file: Pillow writes 140000-pixel rows); WebP's own is 16383.
    FileFormat("JPEG", (".jpg", ".jpeg"), "image", "pystipple.output.images:write_image",
               max_side=16384),
    FileFormat("TIFF", (".tif", ".tiff"), "image", "pystipple.output.images:write_image",
               max_side=16384),
    FileFormat("WebP", (".webp",), "image", "pystipple.output.images:write_image",
               max_side=16383),
    FileFormat("BMP", (".bmp",), "image", "pystipple.output.images:write_image",
               max_side=16384),
    FileFormat("SVG", (".svg",), "vector", "pystipple.output.svg:write_svg"),
    FileFormat("PDF", (".pdf",), "vector", "pystipple.output.pdf:write_pdf"),
    # One self-contained page: the stippling shaders run in the reader's browser (WebGL),
    # in one drawing buffer: 8192 a side is what WebGL gives on most GPUs and SwiftShader.
    FileFormat("HTML figure", (".html", ".htm"), "page", "pystipple.output.html:write_figure",
               max_side=8192),
    # Animations draw each frame in one window: at most 16384 pixels a side.
    FileFormat("GIF animation", (".gif",), "animation",
               "pystipple.output.images:write_animated_image", max_side=16384),
    FileFormat("WebP animation", (".webp",), "animation",
               "pystipple.output.images:write_animated_image", max_side=16383),
    FileFormat("APNG animation", (".png",), "animation",
               "pystipple.output.images:write_animated_image", max_side=16384),
    FileFormat("MP4 video (ffmpeg)", (".mp4",), "animation",
               "pystipple.analysis.animation:write_mp4", max_side=16384),
)


def suffix_of(path: str | os.PathLike, formats=INPUT_FORMATS) -> str | None:
    """The longest suffix of ``formats`` that ``path``'s name ends with (``.seg.nrrd``
    before ``.nrrd``), lower case; None when none does."""
    name = Path(path).name.lower()
    found = [s for f in formats for s in f.suffixes if name.endswith(s)]
    return max(found, key=len) if found else None


def input_format(path: str | os.PathLike, kinds=INPUT_KINDS) -> FileFormat | None:
    """The input format of ``path`` among ``kinds``: by suffix, or by content for a folder;
    None when it is none of them."""
    path = Path(path)
    formats = [f for f in INPUT_FORMATS if f.kind in kinds]
    if path.is_dir():
        return next((f for f in formats if f.matches_folder(path)), None)
    suffix = suffix_of(path, formats)
    if suffix:
        found = next((f for f in formats if suffix in f.suffixes and f.matches_file(path)),
                     None)
        if found is not None or not any(f.content for f in formats if suffix in f.suffixes):
            return found
    # no suffix, or a DICOM file of none of the kinds: by content
    return next((f for f in formats if f.content and path.is_file() and f.matches_file(path)),
                None)


def output_format(path: str | os.PathLike, kinds=OUTPUT_KINDS) -> FileFormat:
    """The output format ``path``'s extension names among ``kinds``, or a one-line error
    listing the extensions that can be written."""
    path = Path(path)
    formats = [f for f in OUTPUT_FORMATS if f.kind in kinds]
    known = ", ".join(dict.fromkeys(s for f in formats for s in f.suffixes))
    suffix = path.suffix.lower()
    what = "animation" if set(kinds) == {"animation"} else "image"
    if not suffix:
        raise InputError(f"no file extension to tell the {what} format; use one of {known}", path)
    found = next((f for f in formats if suffix in f.suffixes), None)
    if found is None:
        raise InputError(f"unsupported {what} format {path.suffix!r}; use one of {known}", path)
    return found


def suffixes(kinds, formats=None) -> tuple:
    """Every suffix of the formats of ``kinds``, in table order."""
    table = formats if formats is not None else INPUT_FORMATS + OUTPUT_FORMATS
    return tuple(dict.fromkeys(s for f in table if f.kind in kinds for s in f.suffixes))
