"""Binary STL and binary little-endian PLY triangle meshes read with NumPy alone.

They are what scanners, 3D Slicer and trimesh write, and reading them without
trimesh saves its import (0.8 s on the project's machine, most of a batch
worker's start-up).  Anything else (ASCII files, big-endian or polygon PLY,
extra elements) returns None here and goes to trimesh.  The arrays are the
ones ``trimesh.load(..., process=False)`` gives (tested against it).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2",
              "int16": "<i2", "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4",
              "uint": "<u4", "uint32": "<u4", "float": "<f4", "float32": "<f4",
              "double": "<f8", "float64": "<f8"}
_HEADER_LIMIT = 65536  # a PLY header longer than this is left to trimesh


def read_binary_mesh(path: str | os.PathLike[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices (N, 3) float64, faces (M, 3) int64) of a binary STL or binary little-endian
    triangle PLY with at least one triangle, or None for any other file (trimesh reads those,
    and says what is wrong with a cut or empty one)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".stl":
        return _binary_stl(path)
    if suffix == ".ply":
        return _binary_ply(path)
    return None


def _binary_stl(path: Path) -> tuple[np.ndarray, np.ndarray] | None:
    size = path.stat().st_size
    if size < 84:
        return None
    with open(path, "rb") as f:
        head = f.read(84)
        count = int(np.frombuffer(head, "<u4", 1, 80)[0])
        if size != 84 + 50 * count or count == 0:
            return None  # ASCII, or a count that does not match: trimesh decides
        record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
        rows = np.fromfile(f, record, count)
    vertices = rows["corners"].reshape(-1, 3).astype(np.float64)
    return vertices, np.arange(len(vertices), dtype=np.int64).reshape(-1, 3)


def _binary_ply(path: Path) -> tuple[np.ndarray, np.ndarray] | None:
    with open(path, "rb") as f:
        start = f.read(_HEADER_LIMIT)
        end = start.find(b"end_header\n")
        if not start.startswith(b"ply\n") or end < 0:
            return None
        lines = start[:end].decode("ascii", "replace").splitlines()[1:]
        elements = _ply_elements(lines)
        if elements is None or [name for name, _, _ in elements] != ["vertex", "face"]:
            return None
        (_, vertex_count, vertex_props), (_, face_count, face_props) = elements
        names = [name for name, _ in vertex_props]
        if any(kind is None for _, kind in vertex_props) or not {"x", "y", "z"} <= set(names):
            return None
        if len(face_props) != 1 or face_props[0][1] is not None or face_count == 0:
            return None
        count_type, index_type = face_props[0][0]
        try:
            vertex_dtype = np.dtype([(n, k) for n, k in vertex_props])
        except (TypeError, ValueError):  # a repeated property name
            return None
        face_dtype = np.dtype([("count", count_type), ("corners", index_type, 3)])
        body = end + len(b"end_header\n")
        expected = body + vertex_count * vertex_dtype.itemsize + face_count * face_dtype.itemsize
        if os.fstat(f.fileno()).st_size != expected:
            return None  # polygons other than triangles, or a cut file: trimesh decides
        f.seek(body)
        vertex_rows = np.fromfile(f, vertex_dtype, vertex_count)
        face_rows = np.fromfile(f, face_dtype, face_count)
    if np.any(face_rows["count"] != 3):
        return None
    vertices = np.stack([vertex_rows[a] for a in ("x", "y", "z")], axis=1).astype(np.float64)
    return vertices, face_rows["corners"].astype(np.int64)


def _ply_elements(lines: list[str]):
    """[(name, count, [(property, dtype) or ((count dtype, index dtype), None)])] of a binary
    little-endian header, or None for any other format or a header this does not read."""
    elements: list[Any] = []
    fmt = None
    for line in lines:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format":
            fmt = words[1:]
        elif words[0] == "element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            props = elements[-1][2]
            if len(words) == 3 and words[1] in _PLY_TYPES:
                props.append((words[2], _PLY_TYPES[words[1]]))
            elif len(words) == 5 and words[1] == "list" and words[2] in _PLY_TYPES \
                    and words[3] in _PLY_TYPES:
                props.append(((_PLY_TYPES[words[2]], _PLY_TYPES[words[3]]), None))
            else:
                return None
        else:
            return None
    if fmt != ["binary_little_endian", "1.0"]:
        return None
    return elements
