"""Triangle meshes as plain NumPy arrays, validated once on creation."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from .edges import edge_keys

# Far beyond any scanner's field, and small enough that extents, areas and
# volumes stay finite in float64 and anchor-relative positions in float32.
MAX_COORDINATE = 1e30


def face_cross(vertices: npt.ArrayLike, faces: npt.ArrayLike) -> np.ndarray:
    """(M, 3) cross products of each triangle's edges from its first corner: twice its
    area, along the normal its winding gives (counter-clockwise seen from the front)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    return np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])


def outward_faces(mesh: Mesh, closed: bool, volume: float | None = None) -> np.ndarray:
    """``mesh.faces``, wound so a closed mesh encloses a positive volume (the winding's
    normals point out); an open mesh's faces as they are.  ``volume``: ``mesh.volume()``,
    when known."""
    if not closed:
        return mesh.faces
    volume = mesh.volume() if volume is None else volume
    return mesh.faces[:, ::-1] if volume < 0.0 else mesh.faces


def normal_agreement(vertices: npt.ArrayLike, faces: np.ndarray, normals: npt.ArrayLike,
                     cross: np.ndarray | None = None) -> float:
    """Area-weighted agreement of vertex ``normals`` with the winding of ``faces``: positive
    where they point to the side the winding calls front (``cross``: ``face_cross``)."""
    cross = face_cross(vertices, faces) if cross is None else cross
    n, f = np.asarray(normals), np.asarray(faces)
    # the corners' sum, in the order normals[faces].sum(axis=1) adds them, without the
    # (M, 3, 3) gather
    corners = n[f[:, 0]] + n[f[:, 1]]
    corners += n[f[:, 2]]
    return float(np.einsum("ij,ij->", cross, corners))


def vertex_normals(vertices: npt.ArrayLike, faces: npt.ArrayLike) -> np.ndarray:
    """Area-weighted vertex normals; vertices no face touches get +z."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    face_n = face_cross(v, f)
    # bincount adds in input order, as np.add.at over corner 0, 1, 2 did (the same sums,
    # bit for bit), at a fraction of its cost
    corners = f.T.reshape(-1)
    normals = np.empty_like(v)
    for axis in range(3):
        normals[:, axis] = np.bincount(corners, weights=np.tile(face_n[:, axis], 3),
                                       minlength=len(v))
    return _normalized(normals)


def row_norms(a: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(a, axis=1)`` of (N, 3) ``a``, the same values (the squares summed in
    the same order), without its temporaries: four times faster."""
    x, y, z = a[:, 0], a[:, 1], a[:, 2]
    return np.sqrt(x * x + y * y + z * z)


def _normalized(normals: np.ndarray) -> np.ndarray:
    length = row_norms(normals)
    bad = ~np.isfinite(length) | (length < 1e-300)
    out = np.empty_like(normals)
    out[~bad] = normals[~bad] / length[~bad, None]
    # A defined fallback keeps the cube-side choice deterministic.
    out[bad] = (0.0, 0.0, 1.0)
    return out


def column_bounds(points: npt.ArrayLike) -> np.ndarray:
    """(2, 3) minimum and maximum of each column of (N, 3) ``points``, a column at a time:
    the values ``min(axis=0)`` and ``max(axis=0)`` give, ten times faster on long arrays."""
    p = np.asarray(points)
    return np.array([[p[:, k].min() for k in range(p.shape[1])],
                     [p[:, k].max() for k in range(p.shape[1])]])


def _largest_magnitude(values: np.ndarray) -> float:
    """``np.abs(values).max()`` without the (N, 3) copy."""
    return max(-float(values.min()), float(values.max()))


def may_repeat_rows(vertices: npt.ArrayLike) -> bool:
    """False when no two rows of ``vertices`` are equal (as np.unique compares them: -0.0
    equals 0.0): one sort of a hash of each row instead of sorting the rows; equal hashes
    (a repeat, or a rare collision) say True."""
    v = np.ascontiguousarray(vertices, dtype=np.float64) + 0.0  # -0.0 becomes 0.0
    if len(v) < 2:
        return False
    bits = v.view(np.uint64)
    h = np.zeros(len(v), dtype=np.uint64)
    for axis in range(3):  # splitmix64's finaliser over the three words in turn
        h ^= bits[:, axis]
        h ^= h >> np.uint64(30)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(27)
        h *= np.uint64(0x94D049BB133111EB)
        h ^= h >> np.uint64(31)
    h.sort()
    return bool(np.any(h[1:] == h[:-1]))


def coincident_vertices(vertices: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray] | None:
    """Rows of ``vertices`` that are exactly equal (-0.0 equal to 0.0) as ``(first, inverse)``:
    the first row of each group, groups in lexicographic row order (``np.unique(axis=0)``'s
    unique rows are ``vertices[first]``), and each row's group; None when no two are equal."""
    v = np.asarray(vertices)
    if not may_repeat_rows(v):
        return None
    order = np.lexsort(v.T[::-1])  # stable: each group's first row has its lowest index
    step = np.any(v[order[1:]] != v[order[:-1]], axis=1)
    if step.all():
        return None
    group = np.concatenate([[0], np.cumsum(step)])
    inverse = np.empty(len(v), dtype=np.int64)
    inverse[order] = group
    return order[np.concatenate([[True], step])], inverse


def edges_paired(faces: npt.ArrayLike, vertex_count: int) -> bool:
    """True when every edge of ``faces`` belongs to exactly two of them.

    Each edge is one integer key (lower corner x ``vertex_count`` + higher);
    once sorted, the keys must come in equal pairs with each pair unlike the
    next.  One 1-D integer sort (NumPy's vectorised one), not ``np.unique``
    over rows, which sorts structured pairs and costs ten times as much.
    """
    keys = edge_keys(np.asarray(faces), vertex_count)
    keys.sort()
    if len(keys) % 2:
        return False
    return bool(np.array_equal(keys[0::2], keys[1::2])
                and not np.any(keys[1:-1:2] == keys[2::2]))


@dataclass(init=False)  # the arguments are array-likes; the fields hold the checked arrays
class Mesh:
    """A triangle mesh, validated once: vertices, faces and unit vertex normals.

    Parameters
    ----------
    vertices : array-like, shape (V, 3)
        Positions in world units (mm for medical data, patient LPS), finite; kept as
        float64.
    faces : array-like, shape (F, 3)
        Vertex indices of each triangle; kept as int64.
    normals : array-like, shape (V, 3), optional
        Vertex normals; default made from the faces.
    name : str, optional
        The structure's name in reports.
    source : str, optional
        The file it came from (error messages name it).

    Examples
    --------
    >>> import numpy as np
    >>> import pystipple as ps
    >>> vertices = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]], dtype=float)
    >>> faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> mesh = ps.Mesh(vertices, faces, name="tetrahedron")
    >>> mesh.face_count, mesh.bounds.tolist()
    (4, [[0.0, 0.0, 0.0], [10.0, 10.0, 10.0]])
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    name: str = "mesh"
    source: str | None = field(default=None, repr=False)

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike,
                 normals: npt.ArrayLike | None = None, name: str = "mesh",
                 source: str | None = None) -> None:
        self.name, self.source = name, source
        where = source or name
        v = np.asarray(vertices)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3:
            raise InputError(f"expected an (N, 3) array, got shape {v.shape}", where, "vertices")
        if f.ndim != 2 or f.shape[1] != 3:
            raise InputError(f"expected an (M, 3) array of triangles, got shape {f.shape}",
                             where, "faces")
        if len(f) == 0:
            raise InputError("the mesh has no faces", where, "faces")
        if len(v) == 0:
            raise InputError("the mesh has no vertices", where, "vertices")
        if not np.issubdtype(f.dtype, np.integer):
            if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
                raise InputError("face indices must be integers", where, "faces")
        v = v.astype(np.float64)
        f = f.astype(np.int64)
        if not np.all(np.isfinite(v)):
            bad = int(np.count_nonzero(~np.isfinite(v).all(axis=1)))
            raise InputError(f"{bad} vertices are NaN or infinite", where, "vertices")
        if _largest_magnitude(v) > MAX_COORDINATE:
            raise InputError(f"coordinates beyond +-{MAX_COORDINATE:g} cannot be rendered "
                             f"(largest {_largest_magnitude(v):.3g})", where, "vertices")
        if f.min() < 0 or f.max() >= len(v):
            raise InputError(f"face indices must lie in [0, {len(v) - 1}], "
                             f"found {f.min()}..{f.max()}", where, "faces")
        self.vertices = v
        self.faces = f
        if normals is None:
            self.normals = vertex_normals(v, f)
        else:
            n = np.asarray(normals, dtype=np.float64)
            if n.shape != v.shape:
                raise InputError(f"expected shape {v.shape}, got {n.shape}", where, "normals")
            self.normals = _normalized(np.where(np.isfinite(n), n, 0.0))

    @classmethod
    def kept(cls, vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray,
             name: str = "mesh", source: str | None = None) -> Mesh:
        """A mesh from the arrays of one made before (the surface cache's): shapes, types,
        finiteness and face indices checked, the arrays and unit normals used as they are
        (no copies, no renormalising: a kept surface reads back the same)."""
        where = source or name
        v, f, n = vertices, faces, normals
        if not (isinstance(v, np.ndarray) and v.dtype == np.float64 and v.ndim == 2
                and v.shape[1] == 3 and len(v)):
            raise InputError("expected an (N, 3) float64 array", where, "vertices")
        if not (isinstance(f, np.ndarray) and f.dtype == np.int64 and f.ndim == 2
                and f.shape[1] == 3 and len(f)):
            raise InputError("expected an (M, 3) int64 array", where, "faces")
        if not (isinstance(n, np.ndarray) and n.dtype == np.float64 and n.shape == v.shape):
            raise InputError(f"expected a float64 array of shape {v.shape}", where, "normals")
        if not (np.isfinite(v).all() and np.isfinite(n).all()):
            raise InputError("NaN or infinite values", where, "vertices")
        if _largest_magnitude(v) > MAX_COORDINATE or f.min() < 0 or f.max() >= len(v):
            raise InputError("coordinates or face indices out of range", where, "faces")
        mesh = cls.__new__(cls)
        mesh.vertices, mesh.faces, mesh.normals = v, f, n
        mesh.name, mesh.source = name, source
        return mesh

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) array: minimum and maximum corner of the bounding box."""
        return column_bounds(self.vertices)

    @property
    def center(self) -> np.ndarray:
        b = self.bounds
        return 0.5 * (b[0] + b[1])

    @property
    def face_count(self) -> int:
        return len(self.faces)

    def is_closed(self) -> bool:
        """True when every edge is shared by exactly two faces (watertight)."""
        return edges_paired(self.faces, len(self.vertices))

    def area(self) -> float:
        return 0.5 * float(np.linalg.norm(face_cross(self.vertices, self.faces), axis=1).sum())

    def volume(self) -> float:
        """Signed enclosed volume (positive for outward-facing winding)."""
        # Relative to the centre: far from the origin the triple products cancel.
        v, f = self.vertices - self.center, self.faces
        return float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0)
