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
    from ..files.formats import INPUT_FORMATS, suffix_of  # start-up: on the path of every command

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
    """Read a triangle mesh file with the reader ``files.formats`` names for its suffix.

    Binary STL and PLY are read with NumPy, other STL, PLY, OBJ and OFF through trimesh,
    VTK and VTP through VTK (the vtk extra).

    Parameters
    ----------
    path : str or path
        A ``.stl``, ``.ply``, ``.obj``, ``.off``, ``.vtk`` or ``.vtp`` file; coordinates
        in world units (mm for medical data).

    Returns
    -------
    Mesh
        Named after the file's stem.

    Raises
    ------
    pystipple.errors.InputError
        A missing, empty or unreadable file, or another suffix (one line naming the file).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import trimesh
    >>> import pystipple as ps
    >>> path = Path(tempfile.mkdtemp()) / "ball.stl"
    >>> _ = trimesh.creation.icosphere(subdivisions=2).export(path)
    >>> ps.read_mesh(path).face_count
    320
    """
    from ..files.formats import input_format  # start-up: on the path of every command

    readable = check_readable(path)
    fmt = input_format(readable, ("mesh",))
    assert fmt is not None  # check_readable refuses every other name
    return fmt.load()(readable)


def read_stl_or_ply(path: str | os.PathLike[str]) -> Mesh:
    """An STL or PLY file as a Mesh named after the file: binary ones with NumPy
    (``binary_meshes``, the arrays trimesh gives, without its import), others by trimesh."""
    from .binary_meshes import read_binary_mesh  # start-up: on the path of every command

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
    """A ``Mesh`` from whatever holds one.

    Parameters
    ----------
    obj : Mesh, trimesh.Trimesh, VTK or pyvista data set, tuple or path
        A ``Mesh`` (returned as it is), a ``trimesh.Trimesh``, a VTK or pyvista data set
        (or VTK algorithm; the vtk extra), a ``(vertices, faces)`` or
        ``(vertices, faces, normals)`` tuple of arrays of shapes (V, 3), (F, 3), (V, 3) in
        world units, or a mesh file path (``read_mesh``).
    name : str, optional
        The mesh's name where ``obj`` has none.

    Returns
    -------
    Mesh
        Validated (finite vertices, faces that index them).

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> ps.as_mesh(trimesh.creation.box(extents=(10.0, 20.0, 30.0)), name="box").face_count
    12
    >>> tetrahedron = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> ps.as_mesh(tetrahedron).vertices.dtype.name
    'float64'
    """
    if isinstance(obj, (str, os.PathLike)):
        return read_mesh(obj)
    return mesh_from_data(obj, name)


def mesh_from_data(obj: Any, name: str = "mesh") -> Mesh:
    """A Mesh of mesh data in memory (``as_mesh`` without the file path): a Mesh, a
    trimesh.Trimesh, a VTK or pyvista data set (or VTK algorithm), a (vertices, faces[,
    normals]) tuple.  Reads no file: a path is a TypeError naming ``read_mesh``.

    Examples
    --------
    >>> import trimesh
    >>> from pystipple.geometry.mesh_files import mesh_from_data
    >>> mesh_from_data(trimesh.creation.box(), name="box").face_count
    12
    """
    from .vtk_mesh import from_vtk, is_vtk_object  # start-up: on the path of every command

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
