"""Feature lines of a triangle mesh, computed on the CPU in float64.

* creases: edges whose two faces meet at a dihedral angle above a threshold
  (view-independent, found once per mesh);
* contours: the zero set of g = n . (p - eye), linearly interpolated inside
  each triangle from smooth vertex normals.  Unlike the edges between
  front- and back-facing triangles, this set is a union of closed curves
  on a closed manifold mesh and moves smoothly as the view turns, so the
  stair steps of a marching-cubes surface cannot break it into dashes;
* suggestive contours (DeCarlo et al. 2003): the zero set of the radial
  curvature kappa_r (the normal curvature along the view direction
  projected into the tangent plane) where it grows towards the viewer
  (D_w kappa_r > 0) on front-facing surface.  They need second derivatives
  only, so on smoothed curvature tensors they stay quiet on the voxel noise
  of segmentation surfaces, where ridges and valleys (third derivatives)
  fragment; and they continue contours into the folds that contours miss.

A level set is returned as ``points`` on mesh edges (one per crossed edge,
shared by both faces of that edge, so segments join exactly) and
``segments`` (S, 2) of point indices.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..files.code_key import code_version
from .curvature import curvature_tensors, normal_curvature
from .edges import Edges, neighbour_summer
from .mesh import (coincident_vertices, column_bounds, face_cross, normal_agreement,
                   outward_faces, row_norms)


@dataclass
class LevelSet:
    points: np.ndarray      # (P, 3) float64
    segments: np.ndarray    # (S, 2) indices into points
    edge_of_point: np.ndarray  # (P,) the mesh edge each point lies on

    def lines(self):
        """(S, 2, 3) segment end points."""
        return self.points[self.segments]

    def __len__(self):
        return len(self.segments)


def face_normals(vertices, faces):
    """Unit face normals (M, 3) and twice the areas (M,); zero normal where degenerate."""
    cross = face_cross(vertices, faces)
    length = np.linalg.norm(cross, axis=1)
    ok = length > 0
    out = np.zeros_like(cross)
    out[ok] = cross[ok] / length[ok, None]
    return out, length


def crease_edges(vertices, faces, edges, angle_degrees):
    """Indices of the edges whose two faces turn by more than ``angle_degrees``.

    Edges of degenerate (zero-area) faces, boundary and non-manifold edges
    are never creases.
    """
    normals, double_area = face_normals(vertices, faces)
    two = edges.face_count == 2
    a, b = edges.faces[:, 0], np.where(two, edges.faces[:, 1], edges.faces[:, 0])
    ok = two & (double_area[a] > 0) & (double_area[b] > 0)
    cosine = np.einsum("ij,ij->i", normals[a], normals[b])
    return np.flatnonzero(ok & (cosine < np.cos(np.radians(angle_degrees))))


# Corner-sign code of a face (bit k set: g >= 0 at corner k) -> its two crossed edges
# (edge k joins corners k and k+1); 0 and 7 cross nothing.  The segment runs from the
# edge where the face's corner order steps from g >= 0 to g < 0 to the edge where it
# steps back.  Neighbours traverse their shared edge the other way round, so on a
# consistently wound mesh each point starts one segment and ends the other: the
# curves come out head to tail (``chains`` relies on it).
_CROSSED_EDGES = np.array([[0, 0], [0, 2], [1, 0], [1, 2], [2, 1], [0, 1], [2, 0], [0, 0]])


def zero_crossings(vertices, faces, edges, values, keep_faces=None, face_ids=None):
    """The zero set of the per-vertex ``values``, linear in each triangle.

    A vertex value of exactly zero counts as positive, so the set never
    passes through a vertex and every crossed face has exactly two crossed
    edges.  ``keep_faces`` (bool, M) or ``face_ids`` limit it to some faces.
    Segments come in ascending face order, whichever faces were given.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    g = np.asarray(values, dtype=np.float64)
    positive = (g >= 0.0).view(np.uint8)
    ids = None if face_ids is None else np.asarray(face_ids)
    if keep_faces is not None:
        ids = np.flatnonzero(keep_faces) if ids is None else ids[keep_faces[ids]]
    corner = positive[f] if ids is None else positive[f[ids]]
    code = corner[:, 0] | (corner[:, 1] << 1) | (corner[:, 2] << 2)
    mixed = np.flatnonzero((code != 0) & (code != 7))
    code = code[mixed]
    if ids is not None:
        mixed = ids[mixed]
        if len(mixed) > 1 and not np.all(mixed[1:] > mixed[:-1]):
            order = np.argsort(mixed)
            mixed, code = mixed[order], code[order]
    slots = 3 * mixed[:, None] + _CROSSED_EDGES[code]
    seg_edges = edges.of_face.reshape(-1)[slots]
    # np.unique(seg_edges, return_inverse=True), through a mark per mesh edge (no sort)
    marked = np.zeros(len(edges.vertices), dtype=bool)
    marked[seg_edges] = True
    used = np.flatnonzero(marked)
    number = np.empty(len(edges.vertices), dtype=np.int64)
    number[used] = np.arange(len(used))
    inverse = number[seg_edges]
    a, b = edges.vertices[used, 0], edges.vertices[used, 1]
    t = g[a] / (g[a] - g[b])  # signs differ, so no division by zero
    points = v[a] + t[:, None] * (v[b] - v[a])
    return LevelSet(points, inverse.reshape(-1, 2), used)


class ContourCulling:
    """Groups of nearby faces with a cone of their vertex normals and a bounding sphere,
    so a frame evaluates only the groups the contour can cross (conservative test)."""

    GROUP = 64

    def __init__(self, vertices, faces, normals):
        v = np.asarray(vertices, dtype=np.float64)
        centroid = v[faces].mean(axis=1)
        order = np.argsort(_morton(centroid), kind="stable")
        self.order = order
        count = len(order)
        self.starts = np.arange(0, count, self.GROUP)
        groups = len(self.starts)
        group_of_face = np.empty(count, dtype=np.int64)
        group_of_face[order] = np.arange(count) // self.GROUP
        # Per corner: its group, its vertex; cones and spheres from the corners.
        g = np.repeat(group_of_face, 3)
        corner = faces.reshape(-1)
        n = np.asarray(normals, dtype=np.float64)[corner]
        p = v[corner]
        weight = np.bincount(g, minlength=groups)
        axis = np.stack([np.bincount(g, n[:, k], groups) for k in range(3)], axis=1)
        length = np.linalg.norm(axis, axis=1)
        ok = length > 1e-9
        axis[ok] /= length[ok, None]
        cosine = np.einsum("ij,ij->i", n, axis[g])
        # each group's corners are one run in face order: a minimum per run (exact, as
        # np.minimum.at into 1.0 was, and many times faster); likewise the maximum below
        in_order = (3 * order[:, None] + np.arange(3)).reshape(-1)
        runs = 3 * self.starts
        min_cos = np.minimum(1.0, np.minimum.reduceat(cosine[in_order], runs))
        self.cone = np.where(ok, np.arccos(np.clip(min_cos, -1.0, 1.0)), np.pi)
        self.axis = axis
        center = np.stack([np.bincount(g, p[:, k], groups) for k in range(3)], axis=1)
        self.center = center / np.maximum(weight, 1)[:, None]
        distance = row_norms(p - self.center[g])
        self.radius = np.maximum(0.0, np.maximum.reduceat(distance[in_order], runs))

    _FIELDS = ("order", "starts", "cone", "axis", "center", "radius")

    def arrays(self):
        return {f"culling_{name}": getattr(self, name) for name in self._FIELDS}

    @classmethod
    def from_arrays(cls, stored):
        self = cls.__new__(cls)
        for name in cls._FIELDS:
            setattr(self, name, stored[f"culling_{name}"])
        return self

    def candidate_faces(self, eye=None, direction=None):
        """Indices of the faces in groups where n . (p - eye) (or n . direction) may change sign."""
        if direction is not None:
            u = np.broadcast_to(np.asarray(direction, float), self.center.shape)
            distance, slack = np.ones(len(u)), np.zeros(len(u))
        else:
            u = self.center - np.asarray(eye, float)
            distance = np.linalg.norm(u, axis=1)
            u = u / np.maximum(distance, 1e-300)[:, None]
            slack = self.radius
        beta = np.arccos(np.clip(np.einsum("ij,ij->i", self.axis, u), -1.0, 1.0))
        high = distance * np.cos(np.maximum(beta - self.cone, 0.0)) + slack
        low = distance * np.cos(np.minimum(beta + self.cone, np.pi)) - slack
        # A little margin for rounding: a group at the edge of the test is kept.
        margin = 1e-9 * (distance + slack)
        maybe = (high >= -margin) & (low <= margin)
        groups = np.flatnonzero(maybe)
        if len(groups) == 0:
            return np.zeros(0, dtype=np.int64)
        picked = (self.starts[groups][:, None] + np.arange(self.GROUP)[None, :]).reshape(-1)
        return self.order[picked[picked < len(self.order)]]


def _morton(points):
    """Z-order codes of points in their bounding box (spatially compact groups), 10 bits
    an axis."""
    from .vertex_order import _spread_bits

    low, high = column_bounds(points)
    q = ((points - low) / np.maximum(high - low, 1e-300) * (2 ** 10 - 1)).astype(np.int64)
    return (_spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint64(1))
            | (_spread_bits(q[:, 2]) << np.uint64(2))).astype(np.int64)


def contour_values(vertices, normals, eye=None, direction=None, offsets=None):
    """g = n . (p - eye) (perspective) or n . direction (orthographic), per vertex.

    ``offsets``, n . p per vertex (``FeatureGeometry`` keeps them), turn the
    perspective case into one matrix-vector product, g = n . p - n . eye.
    """
    n = np.asarray(normals, dtype=np.float64)
    if direction is not None:
        return _dot3(n, direction)
    if offsets is not None:
        return offsets - _dot3(n, eye)
    return np.einsum("ij,ij->i", n, np.asarray(vertices, dtype=np.float64) - np.asarray(eye))


def _dot3(n, u):
    """n @ u for (N, 3) n, written out: a BLAS call here can spin against llvmpipe's
    threads for the same cores (26 ms instead of 0.5 ms on Thorax, in a frame)."""
    u = np.asarray(u, dtype=np.float64)
    return n[:, 0] * u[0] + n[:, 1] * u[1] + n[:, 2] * u[2]


def _face_gradients(vertices, faces, values):
    """Gradient (M, 3) of the linear interpolant of per-vertex ``values`` on each face."""
    p = np.asarray(vertices, dtype=np.float64)[faces]
    k = values[faces]
    normal = face_cross(vertices, faces)
    norm2 = np.einsum("ij,ij->i", normal, normal)
    grad = np.zeros_like(normal)
    for corner in range(3):
        opposite = p[:, (corner + 2) % 3] - p[:, (corner + 1) % 3]
        grad += k[:, corner, None] * np.cross(normal, opposite)
    ok = norm2 > 0
    grad[ok] /= norm2[ok, None]
    grad[~ok] = 0.0
    return grad


def suggestive_values(vertices, normals, tensors, eye=None, direction=None):
    """(kappa_r, w): radial curvature per vertex and the view vector projected to the tangent."""
    p = np.asarray(vertices, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    view = (-np.broadcast_to(np.asarray(direction, float), p.shape) if direction is not None
            else np.asarray(eye, float) - p)  # towards the viewer
    w = view - np.einsum("ij,ij->i", view, n)[:, None] * n
    return normal_curvature(tensors, w), w, view


SUGGESTIVE_MIN_COSINE = 0.1  # faces turned further from the viewer get no suggestive lines


def suggestive_contours(vertices, faces, normals, edges, tensors, eye=None, direction=None,
                        min_derivative=0.0, min_cosine=SUGGESTIVE_MIN_COSINE, scale=1.0):
    """The suggestive contours seen from ``eye`` (or along ``direction``).

    Kept where the face is front-facing by at least ``min_cosine`` (n . view)
    and the radial curvature grows towards the viewer by more than
    ``min_derivative`` (made scale-free with ``scale``, a typical length).
    Only faces where kappa_r changes sign are tested.
    """
    f = np.asarray(faces)
    kr, w, view = suggestive_values(vertices, normals, tensors, eye, direction)
    sign = kr[f] >= 0.0
    ids = np.flatnonzero(sign.any(axis=1) & ~sign.all(axis=1))
    sub = f[ids]
    grad = _face_gradients(vertices, sub, kr)
    w_face = w[sub].mean(axis=1)
    w_len = np.linalg.norm(w_face, axis=1)
    view_face = view[sub].mean(axis=1)
    n_face = np.asarray(normals, float)[sub].mean(axis=1)
    cosine = np.einsum("ij,ij->i", n_face, view_face) / np.maximum(
        np.linalg.norm(n_face, axis=1) * np.linalg.norm(view_face, axis=1), 1e-300)
    derivative = np.einsum("ij,ij->i", grad, w_face) / np.maximum(w_len, 1e-300)
    keep = (cosine > min_cosine) & (derivative * scale * scale > min_derivative) & (w_len > 0)
    return zero_crossings(vertices, f, edges, kr, face_ids=ids[keep])


def piece_labels(level_set):
    """A label per point: points joined by segments share one.

    Vectorised hooking and pointer jumping (Shiloach-Vishkin style): each
    round hooks the larger root of every segment onto the smaller, then
    flattens the trees; a few rounds per doubling of the longest curve.
    """
    parent = np.arange(len(level_set.points))
    a, b = level_set.segments[:, 0], level_set.segments[:, 1]
    while True:
        ra, rb = parent[a], parent[b]
        differ = ra != rb
        if not differ.any():
            return parent
        low, high = np.minimum(ra[differ], rb[differ]), np.maximum(ra[differ], rb[differ])
        np.minimum.at(parent, high, low)
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped


def curves(level_set):
    """Connected pieces of a level set: (number of pieces, how many are closed loops)."""
    if len(level_set.points) == 0:
        return 0, 0
    roots = piece_labels(level_set)
    degree = np.bincount(level_set.segments.ravel(), minlength=len(roots))
    pieces = np.unique(roots)
    open_piece = np.zeros(len(roots), dtype=bool)
    open_piece[roots[degree != 2]] = True
    return len(pieces), int(np.count_nonzero(~open_piece[pieces]))


def without_short_pieces(level_set, min_length):
    """The level set less its connected pieces shorter than ``min_length`` (noise loops)."""
    if min_length <= 0 or len(level_set) == 0:
        return level_set
    roots = piece_labels(level_set)
    seg = level_set.lines()
    length = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    owner = roots[level_set.segments[:, 0]]
    total = np.bincount(owner, weights=length, minlength=len(roots))
    keep = total[owner] >= min_length
    return LevelSet(level_set.points, level_set.segments[keep], level_set.edge_of_point)


def chains(level_set: Any, min_length: float = 0.0, step: float = 0.0) -> Any:
    """The curves of ``level_set`` less the pieces shorter than ``min_length``, each
    redrawn as chords between its own points about ``step`` apart (0: every point).

    A smooth contour crosses a face every fraction of a pixel; one chord per
    ``step`` draws the same curve with far fewer line primitives.  It needs
    the curves head to tail (``zero_crossings`` on a consistently wound
    mesh); otherwise only the short pieces are removed.  Found by pointer
    doubling: the lowest point index names each cycle, which is cut open
    there; then each point's arc length from its piece's start.
    """
    count = len(level_set.points)
    if len(level_set) == 0:
        return level_set
    a, b = level_set.segments[:, 0], level_set.segments[:, 1]
    if np.bincount(a, minlength=count).max() > 1 or np.bincount(b, minlength=count).max() > 1:
        return without_short_pieces(level_set, min_length)
    idx = np.arange(count)
    nxt, prv = idx.copy(), idx.copy()
    nxt[a], prv[b] = b, a
    # The lowest index within 2^k - 1 steps either way (back only where every piece is
    # a cycle, as on a closed mesh): once a round changes nothing, it is the lowest of
    # the whole piece.
    is_start = prv == idx
    label, n, p = idx.copy(), nxt, prv
    both_ways = bool(is_start.any())
    while True:
        lower = np.minimum(label, label[p])
        if both_ways:
            lower = np.minimum(lower, label[n])
        if np.array_equal(lower, label):
            break
        label, p = lower, p[p]
        if both_ways:
            n = n[n]
    # Pieces without a start are cycles: cut each open before its lowest point.
    open_piece = np.zeros(count, dtype=bool)
    open_piece[label[is_start]] = True
    cycle_root = np.flatnonzero((label == idx) & ~open_piece)
    last_of_cycle = prv[cycle_root]
    prv_cut, nxt_cut = prv.copy(), nxt.copy()
    prv_cut[cycle_root], nxt_cut[last_of_cycle] = cycle_root, last_of_cycle
    pts = level_set.points
    arc = np.linalg.norm(pts - pts[prv_cut], axis=1)
    root = prv_cut
    while True:  # Wyllie's list ranking: arc length from the piece's start
        arc = arc + arc[root]
        root = root[root]
        if np.array_equal(root[root], root):  # every point's root is its start
            break
    ends = np.flatnonzero(nxt_cut == idx)
    closing = np.zeros(count)
    closing[last_of_cycle] = np.linalg.norm(pts[cycle_root] - pts[last_of_cycle], axis=1)
    total = np.zeros(count)
    total[root[ends]] = arc[ends] + closing[ends]
    piece_length = total[root]
    keep = piece_length >= min_length if min_length > 0 else np.ones(count, dtype=bool)
    if step > 0:
        tick = np.floor(arc / step)
        pick = (prv_cut == idx) | (nxt_cut == idx) | (tick != tick[prv_cut])
        pick |= piece_length < 4.0 * step  # a tiny loop keeps its shape
    else:
        pick = np.ones(count, dtype=bool)
    chosen = np.flatnonzero(keep & pick)
    order = chosen[np.lexsort((arc[chosen], root[chosen]))]
    sorted_root = root[order]
    follows = np.flatnonzero(sorted_root[1:] == sorted_root[:-1])
    position = np.empty(count, dtype=np.int64)
    position[order] = np.arange(len(order))
    # Each kept cycle closes from its last chosen point back to its root.
    kept_cycles = cycle_root[keep[cycle_root]]
    last = np.searchsorted(sorted_root, kept_cycles, side="right") - 1
    segments = np.concatenate([np.stack([follows, follows + 1], axis=1),
                               np.stack([last, position[kept_cycles]], axis=1)])
    return LevelSet(pts[order], segments, level_set.edge_of_point[order])


# Rounds of neighbour averaging of the normals the view-dependent lines use.
# Marching-cubes normals are noisy at the scale of one edge: on a sphere of
# radius 14 voxels the raw contour breaks into ~40 loops per view, after 6
# rounds into exactly one (bench/lines.py measures it).
NORMAL_SMOOTHING = 8
CURVATURE_SMOOTHING = 2  # rounds of averaging the curvature tensors


def smooth_normals(normals, edges, rounds):
    """Unit normals averaged with their edge neighbours ``rounds`` times."""
    n = np.asarray(normals, dtype=np.float64)
    if rounds <= 0:
        return n
    summed_over = neighbour_summer(edges.vertices[:, 0], edges.vertices[:, 1], len(n))
    # the same sums and divisions as column by column, value for value
    for _ in range(rounds):
        summed = n + summed_over(n)
        x, y, z = summed[:, 0], summed[:, 1], summed[:, 2]
        length = np.sqrt(x * x + y * y + z * z)
        ok = length > 0
        safe = np.where(ok, length, 1.0)
        n = np.where(ok[:, None], summed / safe[:, None], n)
    return n


class FeatureGeometry:
    """What the lines of one mesh need, computed once: edges, outward (smoothed) normals,
    creases, curvature tensors (only when asked for)."""

    def __init__(self, mesh: Any, smoothing: int = CURVATURE_SMOOTHING, normal_smoothing: int = NORMAL_SMOOTHING,
                 cache: Any = None) -> None:
        given, mesh = mesh, welded(mesh)
        self._start(mesh, smoothing, normal_smoothing, cache)
        self._welded_from = given if mesh is not given else None
        stored = cache.load(self._key, "base") if cache is not None else None
        if stored is not None:
            self.edges = Edges(stored["edge_vertices"], stored["of_face"], stored["edge_faces"],
                               stored["face_count"])
            self.normals = stored["normals"]
            self._culling = ContourCulling.from_arrays(stored)
        else:
            self.edges = Edges.of(mesh.faces, len(mesh.vertices))
            self.normals = smooth_normals(_outward_normals(mesh, self.edges), self.edges,
                                          normal_smoothing)
            if cache is not None:
                cache.store(self._key, "base", self._base_arrays())

    def _start(self, mesh, smoothing, normal_smoothing, cache):
        self.mesh = mesh
        self.vertices = mesh.vertices
        self.faces = mesh.faces
        self.smoothing = smoothing
        self._normal_smoothing = normal_smoothing
        self._creases = {}
        self._tensors = None
        self._culling = None
        self._culling_rest = 0  # frames left without culling
        self._offsets = None
        self._cache = cache
        self._key_value = None
        diagonal = float(np.linalg.norm(mesh.bounds[1] - mesh.bounds[0]))
        self.scale = diagonal if diagonal > 0 else 1.0

    def _base_arrays(self):
        e = self.edges
        return dict(edge_vertices=e.vertices, of_face=e.of_face, edge_faces=e.faces,
                    face_count=e.face_count, normals=self.normals, **self.culling.arrays())

    def arrays(self):
        """Everything made so far as named arrays, culling groups included (``kept`` takes
        them back); the welded mesh too when welding changed the mesh."""
        out = self._base_arrays()
        if self._tensors is not None:
            out["tensors"] = self._tensors
        out["parameters"] = np.array([self.smoothing, self._normal_smoothing])
        if self._welded_from is not None:
            out.update(welded_vertices=self.mesh.vertices, welded_faces=self.mesh.faces,
                       welded_normals=self.mesh.normals)
        return out

    @classmethod
    def kept(cls, mesh: Any, arrays: Any, cache: Any = None) -> FeatureGeometry:
        """The geometry ``arrays()`` gave for ``mesh``, made by the default parameters,
        without welding or hashing the mesh again; ``cache`` keeps what is made later
        (curvature tensors, when they were not kept)."""
        self = cls.__new__(cls)
        given = mesh
        if "welded_vertices" in arrays:
            from .mesh import Mesh

            mesh = Mesh.kept(arrays["welded_vertices"], arrays["welded_faces"],
                             arrays["welded_normals"], name=mesh.name)
        smoothing, normal_smoothing = (int(v) for v in arrays["parameters"])
        self._start(mesh, smoothing, normal_smoothing, cache)
        self._welded_from = given if mesh is not given else None
        self.edges = Edges(arrays["edge_vertices"], arrays["of_face"], arrays["edge_faces"],
                           arrays["face_count"])
        self.normals = arrays["normals"]
        self._culling = ContourCulling.from_arrays(arrays)
        if "tensors" in arrays:
            self._tensors = arrays["tensors"]
        return self

    @property
    def _key(self):
        """The feature-cache key, made on first use (kept geometry may never need it)."""
        if self._key_value is None and self._cache is not None:
            self._key_value = self._cache.key(self.mesh, [self.smoothing,
                                                          self._normal_smoothing],
                                              code_version(__name__))
        return self._key_value

    def creases(self, angle_degrees: float) -> Any:
        """(C, 2, 3) crease segments for this angle (remembered per angle)."""
        key = float(angle_degrees)
        if key not in self._creases:
            ids = crease_edges(self.vertices, self.faces, self.edges, key)
            self._creases[key] = self.vertices[self.edges.vertices[ids]]
        return self._creases[key]

    def crease_joints(self, angle_degrees: float) -> Any:
        """(J, 3) every vertex on a crease for this angle, once (the line pass's dots)."""
        key = ("joints", float(angle_degrees))
        if key not in self._creases:
            ids = crease_edges(self.vertices, self.faces, self.edges, float(angle_degrees))
            self._creases[key] = self.vertices[np.unique(self.edges.vertices[ids])]
        return self._creases[key]

    @property
    def tensors(self):
        if self._tensors is None:
            stored = self._cache.load(self._key, "tensors") if self._cache is not None else None
            if stored is not None:
                self._tensors = stored["tensors"]
            else:
                self._tensors = curvature_tensors(self.vertices, self.normals, self.edges,
                                                  self.smoothing)
                if self._cache is not None:
                    self._cache.store(self._key, "tensors", {"tensors": self._tensors})
        return self._tensors

    @property
    def culling(self):
        if self._culling is None:
            self._culling = ContourCulling(self.vertices, self.faces, self.normals)
        return self._culling

    # Culling pays where it leaves few faces (smooth meshes).  On a noisy mesh it keeps
    # most of them and costs more than it saves, so after such a frame it rests a while.
    CULLING_REST = 16

    def contours(self, eye: Any = None, direction: Any = None) -> Any:
        faces = None
        if self._culling_rest > 0:
            self._culling_rest -= 1
        else:
            faces = self.culling.candidate_faces(eye, direction)
            if 4 * len(faces) > len(self.faces):
                self._culling_rest, faces = self.CULLING_REST, None
        # g is needed at the candidates' corners only (a few per cent of a big mesh).
        if faces is not None and 3 * len(faces) < len(self.vertices):
            corners = self.faces[faces].reshape(-1)
            g = np.zeros(len(self.vertices))
            g[corners] = contour_values(self.vertices[corners], self.normals[corners], eye,
                                        direction, self.offsets[corners])
        else:
            g = self.contour_values(eye, direction)
        return zero_crossings(self.vertices, self.faces, self.edges, g, face_ids=faces)

    @property
    def offsets(self):
        """n . p per vertex (see ``contour_values``)."""
        if self._offsets is None:
            self._offsets = np.einsum("ij,ij->i", self.normals, self.vertices)
        return self._offsets

    def contour_values(self, eye=None, direction=None):
        """g of every vertex, as ``contours`` works it out."""
        return contour_values(self.vertices, self.normals, eye, direction, self.offsets)

    def suggestive(self, eye: Any = None, direction: Any = None,
                   min_derivative: float = 0.0) -> Any:
        return suggestive_contours(self.vertices, self.faces, self.normals, self.edges,
                                   self.tensors, eye, direction, min_derivative=min_derivative,
                                   scale=self.scale)


def welded(mesh):
    """``mesh`` with exactly coincident vertices merged (STL stores each corner apart),
    their normals summed; the same mesh when there are none."""
    from .mesh import Mesh

    groups = coincident_vertices(mesh.vertices)
    if groups is None:
        return mesh
    first, inverse = groups
    normals = np.zeros((len(first), 3))
    for axis in range(3):
        normals[:, axis] = np.bincount(inverse, weights=mesh.normals[:, axis],
                                       minlength=len(first))
    return Mesh(mesh.vertices[first], inverse[mesh.faces], normals, name=mesh.name)


def _outward_normals(mesh, edges):
    """The mesh's normals, flipped if they point against the (outward) winding of a closed mesh."""
    closed = bool(np.all(edges.face_count == 2))
    faces = outward_faces(mesh, closed)
    sign = 1.0 if normal_agreement(mesh.vertices, faces, mesh.normals) >= 0.0 else -1.0
    return mesh.normals * sign
