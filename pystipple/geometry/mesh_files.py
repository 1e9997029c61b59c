"""Sources of the pipeline: a mesh file, NumPy arrays, a ``trimesh.Trimesh`` or a VTK data set."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from .mesh import Mesh

if TYPE_CHECKING:
    from ..files.formats import FileFormat


def check_readable(path: str | os.PathLike[str],
                   formats: Sequence[FileFormat] | None = None) -> Path:
    """``path`` as a Path if it names a readable, non-empty mesh file (``formats``: the
    ``files.formats`` rows allowed; default every mesh format)."""
    from ..files.formats import INPUT_FORMATS, suffix_of

    path = Path(path)
    formats = formats or [f for f in INPUT_FORMATS if f.kind == "mesh"]
    if suffix_of(path, formats) is None:
        known = ", ".join(s for f in formats for s in f.suffixes)
        raise InputError(f"unsupported mesh format {path.suffix.lower() or '(no extension)'!r}; "
                         f"use one of {known}", path)
    if not path.exists():
        raise InputError("no such file", path)
    if not path.is_file():
        raise InputError("not a regular file", path)
    if not os.access(path, os.R_OK):
        raise InputError("file is not readable (permission denied)", path)
    if path.stat().st_size == 0:
        raise InputError("file is empty", path)
    return path


def read_mesh(path: str | os.PathLike[str]) -> Mesh:
    """Read a triangle mesh file with the reader ``files.formats`` names for its suffix:
    binary STL and PLY with NumPy, other STL, PLY, OBJ and OFF through trimesh, VTK or VTP
    through VTK (the vtk extra)."""
    from ..files.formats import input_format

    readable = check_readable(path)
    fmt = input_format(readable, ("mesh",))
    assert fmt is not None  # check_readable refuses every other name
    return fmt.load()(readable)


def read_stl_or_ply(path: str | os.PathLike[str]) -> Mesh:
    """An STL or PLY file as a Mesh named after the file: binary ones with NumPy
    (``binary_meshes``, the arrays trimesh gives, without its import), others by trimesh."""
    from .binary_meshes import read_binary_mesh

    arrays = read_binary_mesh(path)
    if arrays is None:
        return read_trimesh_file(path)
    path = Path(path)
    return Mesh(arrays[0], arrays[1], name=path.stem, source=str(path))


def read_trimesh_file(path: str | os.PathLike[str]) -> Mesh:
    """A mesh file trimesh reads (STL, PLY, OBJ, OFF), as a Mesh named after the file."""
    import trimesh  # heavy: only when a mesh file is read

    path = Path(path)
    suffix = path.suffix.lower()
    try:
        loaded = trimesh.load(str(path), file_type=suffix[1:], force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise InputError(f"cannot parse the file as {suffix[1:].upper()}: {exc}".strip(),
                         path) from None
    if not hasattr(loaded, "faces") or len(loaded.faces) == 0:
        raise InputError("the file holds no triangles", path, "faces")
    return from_trimesh(loaded, name=path.stem, source=str(path))


def from_trimesh(tm: Any, name: str = "mesh", source: str | None = None) -> Mesh:
    vertices = np.asarray(tm.vertices, dtype=np.float64)
    faces = np.asarray(tm.faces, dtype=np.int64)
    return Mesh(vertices, faces, name=name, source=source)


def from_arrays(vertices: npt.ArrayLike, faces: npt.ArrayLike,
                normals: npt.ArrayLike | None = None, name: str = "mesh") -> Mesh:
    return Mesh(np.asarray(vertices), np.asarray(faces), normals, name=name)


def as_mesh(obj: Any, name: str = "mesh") -> Mesh:
    """Accept a Mesh, a trimesh.Trimesh, a VTK or pyvista data set (or VTK algorithm),
    a (vertices, faces) pair or a file path (read: the input step's)."""
    if isinstance(obj, (str, os.PathLike)):
        return read_mesh(obj)
    return mesh_from_data(obj, name)


def mesh_from_data(obj: Any, name: str = "mesh") -> Mesh:
    """A Mesh of mesh data in memory: a Mesh, a trimesh.Trimesh, a VTK or pyvista data set
    (or VTK algorithm), a (vertices, faces[, normals]) tuple.  Reads no file."""
    from .vtk_mesh import from_vtk, is_vtk_object

    if isinstance(obj, Mesh):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        raise TypeError(f"expected mesh data, got a path ({os.fspath(obj)!r}): read it with "
                        "read_mesh")
    if is_vtk_object(obj):
        return from_vtk(obj, name=name)
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):
        return from_trimesh(obj, name=name)
    if isinstance(obj, tuple) and len(obj) in (2, 3):
        return from_arrays(obj[0], obj[1], obj[2] if len(obj) == 3 else None, name=name)
    raise InputError(f"cannot make a mesh from {type(obj).__name__}", name)
