"""What a mesh needs before it is drawn: closedness, winding, draw order, clusters.

``StippleMapper`` (``render.mapper``) makes these from a mesh; they cost far
more than reading the mesh (a 4 M-face scene: seconds), so the surface cache
keeps them beside the surface and a warm run only reads them.  A
``DrawPreparation`` holds exactly what the mapper would compute, so the arrays
it uploads are the same byte for byte.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..files.code_key import code_version
from .cluster_culling import CLUSTER_SIZE, Clusters
from .mesh import face_cross, normal_agreement, outward_faces
from .vertex_order import locality_order

# Bump when the preparation changes what it makes from the same mesh (a stored one is
# then made again; the stored surface stays valid).
PREPARATION_FORMAT = 1
_CLUSTER_FIELDS = ("centre", "axis", "half_angle", "min_offset")


@dataclass(frozen=True, eq=False)
class DrawPreparation:
    """``closed``: watertight; ``flip_normals``: the lit side is opposite the mesh's normals;
    ``vertex_order[i]``: the mesh's vertex drawn as vertex i; ``index_data``: the triangles
    in draw order and numbering; ``clusters``: for back-face cluster culling (closed meshes)."""

    closed: bool
    flip_normals: bool
    vertex_order: np.ndarray
    index_data: np.ndarray
    clusters: Clusters | None = None

    def __post_init__(self):
        order, index = self.vertex_order, self.index_data
        where = "draw preparation"
        if not (isinstance(order, np.ndarray) and order.ndim == 1 and order.dtype == np.int64):
            raise InputError("expected a 1-D int64 array", where, "vertex_order")
        if not (isinstance(index, np.ndarray) and index.ndim == 1
                and index.dtype in (np.uint16, np.uint32) and len(index) % 3 == 0 and len(index)):
            raise InputError("expected a 1-D uint16 or uint32 array of whole triangles", where,
                             "index_data")
        if len(order) and int(index.max()) >= len(order):
            raise InputError(f"indices reach {int(index.max())}, beyond the {len(order)} "
                             "vertices", where, "index_data")
        if self.clusters is not None and self.clusters.faces != len(index) // 3:
            raise InputError(f"clusters cover {self.clusters.faces} triangles, not "
                             f"{len(index) // 3}", where, "clusters")

    def fits(self, mesh) -> bool:
        """True when this preparation can be of ``mesh`` (its vertex and face counts)."""
        return len(self.vertex_order) == len(mesh.vertices) and \
            len(self.index_data) == 3 * len(mesh.faces)

    def arrays(self) -> dict[str, np.ndarray]:
        """The preparation as named arrays (for the on-disk cache)."""
        order = self.vertex_order
        out = {"format": np.array([PREPARATION_FORMAT, int(self.closed), int(self.flip_normals)]),
               "code": np.array(code_stamp()),
               # int32 halves the file; read back as int64, the same values
               "vertex_order": order.astype(np.int32) if len(order) < 2 ** 31 else order,
               "index_data": self.index_data}
        if self.clusters is not None:
            c = self.clusters
            out.update({f"cluster_{k}": getattr(c, k) for k in _CLUSTER_FIELDS})
            out["cluster_shape"] = np.array([c.size, c.faces])
        return out

    @classmethod
    def from_arrays(cls, arrays) -> DrawPreparation | None:
        """The preparation ``arrays()`` stored, or None when it is of another format or code."""
        try:
            fmt, closed, flip = (int(v) for v in arrays["format"])
            if fmt != PREPARATION_FORMAT or str(arrays["code"]) != code_stamp():
                return None
            clusters = None
            if "cluster_shape" in arrays:
                size, faces = (int(v) for v in arrays["cluster_shape"])
                centre, axis, half_angle, min_offset = (
                    np.asarray(arrays[f"cluster_{k}"], dtype=np.float64) for k in _CLUSTER_FIELDS)
                clusters = Clusters(centre, axis, half_angle, min_offset, size, faces)
            return cls(bool(closed), bool(flip), np.asarray(arrays["vertex_order"], np.int64),
                       np.asarray(arrays["index_data"]), clusters)
        except (KeyError, ValueError, TypeError, InputError):
            return None


def code_stamp() -> str:
    """The code a preparation depends on (``files.code_key``): stored ones from other code
    are made again."""
    return code_version(__name__)


def anchor_of(mesh) -> np.ndarray:
    """The bounding-box centre, the point draw positions are relative to."""
    bounds = mesh.bounds
    return 0.5 * (bounds[0] + bounds[1])


def prepare_for_drawing(mesh, anchor=None, closed=None, volume=None) -> DrawPreparation:
    """Closedness, outward winding, lit side, draw order and clusters of ``mesh``.

    Closed meshes are wound outward and their normals turned to agree; an open
    mesh is wound so that its front is the side its normals point to.  Raises
    InputError when every face has zero area.  ``closed`` and ``volume``: what
    ``mesh.is_closed()`` and ``mesh.volume()`` give, when the caller knows it.
    """
    anchor = anchor_of(mesh) if anchor is None else np.asarray(anchor, dtype=np.float64)
    closed = mesh.is_closed() if closed is None else bool(closed)
    faces = outward_faces(mesh, closed, volume)
    normals = mesh.normals
    local = mesh.vertices - anchor
    cross = face_cross(local, faces)
    if not _has_area(local, faces, cross, float(np.abs(mesh.vertices).max())):
        raise InputError(f"all {len(faces)} faces have zero area (collinear or coincident "
                         "vertices): nothing to draw", mesh.source or mesh.name, "faces")
    flip = False
    if normal_agreement(local, faces, normals, cross) < 0.0:
        if closed:
            flip = True
        else:
            faces = faces[:, ::-1]
    # Draw order only: the Mesh keeps its own numbering.
    vertex_order, faces = locality_order(mesh.vertices, faces)
    index_type = np.uint16 if len(mesh.vertices) < 65536 else np.uint32
    index_data = np.ascontiguousarray(faces.reshape(-1), dtype=index_type)
    # Only closed meshes are back-face culled, so only they can skip clusters.
    clusters = None
    if closed and len(faces) >= 4 * CLUSTER_SIZE:
        clusters = Clusters.of(draw_positions(mesh, vertex_order, anchor), faces)
    return DrawPreparation(closed, flip, vertex_order, index_data, clusters)


def draw_positions(mesh, vertex_order, anchor) -> np.ndarray:
    """Vertex positions in draw order, relative to ``anchor``, float32."""
    return (mesh.vertices[vertex_order] - anchor).astype(np.float32)


def _has_area(local, faces, face_normals, scale, relative=1e-12, first=4096):
    """True when some triangle has a height above rounding noise.

    Noise is relative to the triangle's longest edge and to the precision of
    the input coordinates (``scale``: their largest magnitude), so a line of
    points far from the origin is still a line.  The first ``first`` triangles
    are asked first: one with area there settles it.
    """
    if len(faces) > first and _has_area(local, faces[:first], face_normals[:first], scale,
                                        relative, first):
        return True
    t = local[faces]
    longest = np.sqrt(np.max(np.stack([np.einsum("ij,ij->i", e, e) for e in
                                       (t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], t[:, 0] - t[:, 2])]),
                             axis=0))
    height = np.linalg.norm(face_normals, axis=1) / np.where(longest > 0, longest, 1.0)
    noise = np.maximum(relative * longest, 16 * np.finfo(np.float64).eps * scale)
    return bool(np.any((longest > 0) & (height > noise)))
