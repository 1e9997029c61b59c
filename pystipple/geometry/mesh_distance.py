"""How far two meshes lie apart: the Hausdorff distance, sampled densely or bounded.

``fast_hausdorff(a, b)`` is what the levels of detail store: the samples of
``sampled_hausdorff`` plus finer ones around the maximum, with the maximum
measured exactly but all other samples only bounded from above, by walks
over the target (``nearest_triangle``); see its text.

``sampled_hausdorff(a, b)`` is the larger of the two one-sided maxima over
dense samples of each surface (vertices, centroids and a barycentric grid
as fine as ``spacing``), with exact point-to-surface distances: Metro's
measure, and what the first levels of detail stored.  Being a maximum over
samples, it can fall short of the true supremum by at most the samples'
covering radius; on meshes small enough to bound exactly the two agree
within a few per cent (``bench/lod_simplifiers.py`` measures it).

``max_distance_bound(a, b)`` bounds the largest distance from any point of
``a``'s surface (not only its vertices) to ``b``'s surface:

* The distance to ``b`` of a point is exact (pymeshlab's nearest-point
  search; the tests hold it to a brute-force search over every triangle).
* The distance to a set is 1-Lipschitz: inside a triangle of ``a`` it exceeds
  the largest value at its corners by at most the triangle's covering radius
  (no point of a triangle is farther than longest edge / sqrt(3) from a
  corner).  Triangles whose bound could still exceed the largest distance
  seen are split in four and measured again (branch and bound), until every
  bound lies within ``tolerance`` of that largest distance.

So the result's ``bound`` is never below the true one-sided distance, and the
largest distance seen (``seen``) is a distance some point really has, with ``bound - seen <= tolerance`` unless the split
budget ran out (``converged`` says which).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..extras import require
from .mesh import Mesh

MAX_SPLITS = 14  # rounds of splitting a triangle in four (4**14 pieces at most)
MAX_POINTS = 6_000_000  # points measured while splitting, at most
CHUNK = 500_000  # points measured at once (bounds peak memory)


@dataclass(frozen=True)
class OneSided:
    """Distances from the surface of one mesh to another."""

    bound: float  # no point of the surface is farther than this (see module text)
    seen: float  # the largest distance measured at a point
    mean: float  # mean over the first mesh's vertices
    p99: float  # 99th percentile over its vertices
    converged: bool  # bound - seen <= tolerance


@dataclass(frozen=True)
class Hausdorff:
    """Both directions between a mesh and a reference; ``bound`` is the larger."""

    forward: OneSided  # mesh -> reference
    backward: OneSided  # reference -> mesh

    @property
    def bound(self) -> float:
        return max(self.forward.bound, self.backward.bound)

    @property
    def seen(self) -> float:
        return max(self.forward.seen, self.backward.seen)


class _Target:
    """Exact distance from points to a mesh's surface (pymeshlab's Hausdorff filter, which
    finds each point's nearest surface point through a uniform grid), in coordinates
    relative to ``origin`` so that float precision does not depend on where the mesh lies."""

    def __init__(self, mesh: Mesh, origin: np.ndarray | None = None) -> None:
        self.pymeshlab = require("pymeshlab", "measuring the distance between meshes")
        self.origin = mesh.center if origin is None else np.asarray(origin, dtype=np.float64)
        self.extent = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
        self.mesh = self.pymeshlab.Mesh(mesh.vertices - self.origin, mesh.faces.astype(np.int32))

    def distance(self, points: np.ndarray) -> np.ndarray:
        pymeshlab = self.pymeshlab
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not len(points):
            return np.zeros(0)
        out = np.empty(len(points))
        for start in range(0, len(points), CHUNK):
            p = points[start:start + CHUNK] - self.origin
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(p))
            ms.add_mesh(self.mesh)
            # The search reaches past the farthest point: none is left unmeasured.
            reach = self.extent + float(np.linalg.norm(np.ptp(p, axis=0))) \
                + 2.0 * float(np.abs(p).max())
            ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=True,
                                      sampleedge=False, sampleface=False, samplenum=len(p),
                                      maxdist=pymeshlab.PureValue(reach))
            out[start:start + CHUNK] = ms.mesh(0).vertex_scalar_array()
        return out


def _covering_radius(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in (b - a, c - b, a - c)], axis=0))
    return longest / math.sqrt(3.0)


def max_distance_bound(mesh: Mesh, target: Mesh | _Target, tolerance: float | None = None,
                       relative: float = 0.2, floor: float = 0.0) -> OneSided:
    """Bound the largest distance from ``mesh``'s surface to ``target``'s (see module text).

    ``tolerance`` (object units) defaults to ``relative`` times the largest
    distance at a vertex, and at least 1e-6 of the mesh's extent.  Splitting
    stops after ``MAX_POINTS`` measured points (``converged`` is then False
    and the bound is still a bound, only looser).  With ``floor``, pieces
    whose bound is below it are not split further: the result then bounds
    ``max(true distance, floor)``, which is all a caller taking the larger
    of two directions needs.
    """
    to = target if isinstance(target, _Target) else _Target(target)
    v, f = mesh.vertices, mesh.faces
    at_vertex = to.distance(v)
    extent = float(np.linalg.norm(np.ptp(v, axis=0)))
    seen = float(at_vertex.max())
    if tolerance is None:
        tolerance = relative * seen
    tolerance = max(float(tolerance), 1e-6 * extent, np.finfo(float).tiny)
    budget = MAX_POINTS
    # Each open piece: its corners and their distances.
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    da, db, dc = at_vertex[f[:, 0]], at_vertex[f[:, 1]], at_vertex[f[:, 2]]
    closed = seen  # the largest bound of a piece no longer split
    converged = False
    for _ in range(MAX_SPLITS + 1):
        upper = np.maximum(np.maximum(da, db), dc) + _covering_radius(a, b, c)
        open_ = upper > max(seen, floor) + tolerance
        if (~open_).any():
            closed = max(closed, float(upper[~open_].max()))
        if not open_.any():
            converged = True
            break
        if 3 * int(open_.sum()) > budget:
            break
        budget -= 3 * int(open_.sum())
        a, b, c, da, db, dc = (x[open_] for x in (a, b, c, da, db, dc))
        ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
        mids = to.distance(np.concatenate([ab, bc, ca]))
        n = len(a)
        dab, dbc, dca = mids[:n], mids[n:2 * n], mids[2 * n:]
        seen = max(seen, float(mids.max()))
        # Four children: three at the corners and the middle one.
        a, b, c = (np.concatenate(x) for x in ((a, ab, ca, ab), (ab, b, bc, bc), (ca, bc, c, ca)))
        da, db, dc = (np.concatenate(x) for x in ((da, dab, dca, dab), (dab, db, dbc, dbc),
                                                  (dca, dbc, dc, dca)))
    if not converged:  # the pieces still open bound themselves
        upper = np.maximum(np.maximum(da, db), dc) + _covering_radius(a, b, c)
        closed = max(closed, float(upper.max()))
    bound = max(closed, seen)
    return OneSided(bound=bound, seen=seen, mean=float(at_vertex.mean()),
                    p99=float(np.percentile(at_vertex, 99)), converged=converged)


def hausdorff_bound(mesh: Mesh, reference: Mesh, tolerance: float | None = None,
                    reference_target: _Target | None = None) -> Hausdorff:
    """Both one-sided bounds between ``mesh`` and ``reference``.

    ``reference_target`` (``distance_target(reference)``) lets a caller
    measuring many meshes against one reference build its search tree once.
    """
    # The reference is the finer mesh as a rule, so its direction converges
    # fast; the other direction need only be resolved above it.
    backward = max_distance_bound(reference, _Target(mesh, reference.center), tolerance)
    forward = max_distance_bound(mesh, reference_target or _Target(reference), tolerance,
                                 floor=backward.bound)
    return Hausdorff(forward, backward)


def surface_samples(mesh: Mesh, spacing: float) -> np.ndarray:
    """Vertices, centroids, and each triangle's barycentric grid with cells no longer
    than ``spacing`` (triangles shorter than that give their centroid alone)."""
    v, f = mesh.vertices, mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    parts = [v, (a + b + c) / 3.0]
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in (b - a, c - b, a - c)], axis=0))
    steps = np.ceil(longest / max(float(spacing), 1e-300)).astype(np.int64)
    for n in np.unique(steps[steps >= 2]):
        sel = steps == n
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        inner = (i + j <= n) & ~(((i == 0) | (i == n)) & ((j == 0) | (j == n)))
        wi, wj = i[inner] / n, j[inner] / n
        wk = 1.0 - wi - wj
        # Grid points of every selected triangle (corners are among the vertices).
        parts.append((wk[None, :, None] * a[sel][:, None] + wi[None, :, None] * b[sel][:, None]
                      + wj[None, :, None] * c[sel][:, None]).reshape(-1, 3))
    return np.concatenate(parts)


@dataclass(frozen=True)
class Sampled:
    """One-sided maxima and summaries over dense samples, both directions."""

    forward: float  # mesh -> reference, largest
    backward: float  # reference -> mesh, largest
    forward_p99: float
    backward_p99: float
    samples: int

    @property
    def distance(self) -> float:
        return max(self.forward, self.backward)


def sampled_hausdorff(mesh: Mesh, reference: Mesh, spacing: float | None = None,
                      reference_target: _Target | None = None) -> Sampled:
    """The Hausdorff distance between ``mesh`` and ``reference`` over dense samples.

    ``spacing`` defaults to the reference's median edge, so the coarser mesh
    is sampled as finely as the finer one.
    """
    if spacing is None:
        rv, rf = reference.vertices, reference.faces
        spacing = float(np.median(np.linalg.norm(rv[rf[:, 1]] - rv[rf[:, 0]], axis=1)))
    to_ref = reference_target or _Target(reference)
    forward = to_ref.distance(surface_samples(mesh, spacing))
    back_points = surface_samples(reference, spacing)
    backward = _Target(mesh, to_ref.origin).distance(back_points)
    return Sampled(float(forward.max()), float(backward.max()),
                   float(np.percentile(forward, 99)), float(np.percentile(backward, 99)),
                   len(forward) + len(back_points))


def distance_target(mesh: Mesh, origin: np.ndarray | None = None) -> _Target:
    """A reusable target for distances to ``mesh`` (coordinates taken relative to
    ``origin``, default its bounding-box centre)."""
    return _Target(mesh, origin)


# -- the fast measure: the same samples, the same maximum, far fewer searches -------
def _refined_max(points: np.ndarray, upper: np.ndarray, target, best: float) -> float:
    """The largest distance to ``target`` (a ``NearestTriangles``) over ``points``, given
    upper bounds ``upper`` of them (lowered in place where measured exactly): points are
    measured exactly in decreasing order of their bound until no bound exceeds the
    largest distance found."""
    batch = 1024
    while True:
        above = np.flatnonzero(upper > best)
        if not len(above):
            return best
        if len(above) > batch:
            above = above[np.argpartition(-upper[above], batch)[:batch]]
        # Cheaper searches first: most loose bounds fall below the maximum with them.
        upper[above] = target.tighter(points[above], upper[above])
        above = above[upper[above] > best]
        if not len(above):
            continue
        measured = target.exact(points[above], upper[above])
        upper[above] = measured
        best = max(best, float(measured.max()))
        batch *= 4


def _triangle_grid(mesh: Mesh, spacing: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``surface_samples``' points less the vertices: centroids and grid points, each
    point on an edge that two triangles with the same grid share once (their two copies
    differ in rounding only).  Per point also a corner of its triangle (a walk to it
    starts at that corner's triangle) and the one or two triangles it belongs to."""
    v, f = mesh.vertices, mesh.faces
    if not len(f):
        empty = np.zeros(0, dtype=np.int64)
        return np.zeros((0, 3)), empty, empty, empty
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    every = np.arange(len(f))
    parts, starts, owners, others = [(a + b + c) / 3.0], [f[:, 0]], [every], [every]
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in (b - a, c - b, a - c)], axis=0))
    steps = np.ceil(longest / max(float(spacing), 1e-300)).astype(np.int64)
    nv = np.int64(len(v))
    for n in np.unique(steps[steps >= 2]):
        sel = np.flatnonzero(steps == n)
        if n >= 3:  # inner points of the grid, per triangle
            i, j = np.meshgrid(np.arange(1, n), np.arange(1, n), indexing="ij")
            inner = i + j <= n - 1
            wi, wj = i[inner] / n, j[inner] / n
            wk = 1.0 - wi - wj
            parts.append((wk[None, :, None] * a[sel][:, None] + wi[None, :, None] * b[sel][:, None]
                          + wj[None, :, None] * c[sel][:, None]).reshape(-1, 3))
            corner = np.argmax(np.stack([wk, wi, wj]), axis=0)
            starts.append(f[sel][:, corner].reshape(-1))
            owners.append(np.repeat(sel, len(wi)))
            others.append(owners[-1])
        # Edge points once per edge of the selected triangles.
        ends = np.concatenate([f[sel][:, [0, 1]], f[sel][:, [1, 2]], f[sel][:, [2, 0]]])
        of = np.tile(sel, 3)
        lo, hi = ends.min(axis=1), ends.max(axis=1)
        _, first, inverse = np.unique(lo * nv + hi, return_index=True, return_inverse=True)
        other = np.empty(len(first), dtype=np.int64)
        other[inverse.reshape(-1)] = of  # the last triangle of each edge
        lo, hi = lo[first], hi[first]
        w = np.arange(1, n) / n
        parts.append((v[lo][:, None] + w[None, :, None] * (v[hi] - v[lo])[:, None]).reshape(-1, 3))
        starts.append(np.where(w[None, :] <= 0.5, lo[:, None], hi[:, None]).reshape(-1))
        owners.append(np.repeat(of[first], n - 1))
        others.append(np.repeat(other, n - 1))
    return (np.concatenate(parts), np.concatenate(starts), np.concatenate(owners),
            np.concatenate(others))


def _median_edge(mesh: Mesh) -> float:
    v, f = mesh.vertices, mesh.faces
    return float(np.median(np.linalg.norm(v[f[:, 1]] - v[f[:, 0]], axis=1)))


class FastReference:
    """A reference mesh prepared once for ``fast_hausdorff`` against many meshes."""

    def __init__(self, mesh: Mesh, spacing: float | None = None) -> None:
        from .nearest_triangle import NearestTriangles

        self.mesh = mesh
        self.spacing = _median_edge(mesh) if spacing is None else float(spacing)
        self.nearest = NearestTriangles(mesh).prepared()
        self.vertex_face = vertex_face(mesh)
        self.grid = _triangle_grid(mesh, self.spacing)


def _unused(mesh: Mesh) -> np.ndarray:
    """True for each vertex no face uses."""
    unused = np.ones(len(mesh.vertices), dtype=bool)
    unused[mesh.faces.reshape(-1)] = False
    return unused


def vertex_face(mesh: Mesh) -> np.ndarray:
    """One face of each vertex (-1 for a vertex no face uses)."""
    out = np.full(len(mesh.vertices), -1, dtype=np.int64)
    out[mesh.faces.reshape(-1)] = np.repeat(np.arange(mesh.face_count), 3)
    return out


def walk_starts(target, vertices, hint, faces_of):
    """Start triangles for walks to ``vertices``: the faces of their hinted target vertices,
    or the k-d tree's where there is no hint."""
    if hint is None:
        return target.start(target.local(vertices))
    tri = faces_of[np.asarray(hint, dtype=np.int64)]
    missing = tri < 0
    if missing.any():
        tri[missing] = target.start(target.local(vertices[missing]))
    return tri


PEAK_SHARE = 0.8  # triangles with a sample above this share of the maximum get finer samples,
PEAK_DIVISION = 8  # at the sample spacing over this,
PEAK_BUDGET = 200_000  # the highest first, this many samples at most (per direction)


def _high_triangles(mesh: Mesh, at_vertex: np.ndarray, at_grid: np.ndarray, owner: np.ndarray,
                    other: np.ndarray, best: float) -> np.ndarray:
    """Each triangle's largest sample (a corner or a grid point), where it is within
    ``PEAK_SHARE`` of ``best``, else -inf."""
    score = at_vertex[mesh.faces].max(axis=1) if len(at_vertex) else \
        np.full(mesh.face_count, -np.inf)
    np.maximum.at(score, owner, at_grid)
    np.maximum.at(score, other, at_grid)
    score[score < PEAK_SHARE * best] = -np.inf
    return score


def _peaks(mesh: Mesh, score: np.ndarray, spacing: float, vertex_tri: np.ndarray, target,
           best: float) -> tuple[float, int]:
    """The maximum over ``PEAK_DIVISION`` times finer samples of the triangles that come
    near the maximum (a sampled maximum's peak lies between samples), highest ``score``
    first within ``PEAK_BUDGET`` samples, and how many were measured."""
    high = np.flatnonzero(np.isfinite(score))
    if not len(high):
        return best, 0
    v, f = mesh.vertices, mesh.faces[high]
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in (b - a, c - b, a - c)], axis=0))
    n = np.ceil(longest * PEAK_DIVISION / max(float(spacing), 1e-300))
    order = np.argsort(-score[high], kind="stable")
    cost = np.cumsum(((n + 1) * (n + 2) / 2)[order])
    chosen = high[order[:max(1, int(np.searchsorted(cost, PEAK_BUDGET, side="right")))]]
    patch = Mesh(v, mesh.faces[chosen])
    points, starts, _, _ = _triangle_grid(patch, spacing / PEAK_DIVISION)
    bound, _ = target.upper(points, vertex_tri[starts])
    return _refined_max(points, bound, target, best), len(points)


def fast_hausdorff(mesh: Mesh, reference: Mesh | FastReference, spacing: float | None = None,
                   hints: tuple | None = None) -> Sampled:
    """``sampled_hausdorff``'s measure with far fewer exact searches: the same samples and
    the same largest distances (tested), where the rest of the samples get upper bounds.

    * A sample's distance is first bounded from above by its distance to one triangle
      (``NearestTriangles.upper``: a walk over the target from a nearby start); only
      samples whose bound exceeds the largest exact distance found so far are measured
      exactly, so the maximum is exact.
    * Of the reference's samples only the vertices, and the samples of the triangles that
      need them, are measured.  The distance to one triangle is convex, so on a
      reference triangle whose three corners have the same triangle of ``mesh`` it is
      nowhere larger than at a corner: such a triangle is sampled only where its corners'
      distance to that triangle exceeds the maximum.

    ``hints`` (optional): for each vertex of ``mesh`` a vertex of the reference near it,
    and for each reference vertex one of ``mesh`` (a simplifier's collapse map gives
    both), so walks start there instead of at the k-d tree's nearest point.
    """
    from .nearest_triangle import NearestTriangles

    if not isinstance(reference, FastReference) or \
            (spacing is not None and float(spacing) != reference.spacing):
        reference = FastReference(reference.mesh if isinstance(reference, FastReference)
                                  else reference, spacing)
    ref = reference
    spacing = ref.spacing
    full = ref.mesh
    to_ref_hint, to_mesh_hint = hints if hints is not None else (None, None)
    # mesh -> reference: every sample.
    target = ref.nearest
    at_vertex, tri = target.upper(mesh.vertices,
                                  walk_starts(target, mesh.vertices, to_ref_hint, ref.vertex_face))
    at_vertex[_unused(mesh)] = -np.inf  # a vertex no face uses is not on the surface
    grid, starts, owner, other = _triangle_grid(mesh, spacing)
    at_grid, _ = target.upper(grid, tri[starts])
    forward = np.concatenate([at_vertex, at_grid])
    forward_max = _refined_max(np.concatenate([mesh.vertices, grid]), forward, target, -np.inf)
    count = len(forward)
    high = _high_triangles(mesh, forward[:len(at_vertex)], forward[len(at_vertex):], owner, other,
                           forward_max)
    forward_max, extra = _peaks(mesh, high, spacing, tri, target, forward_max)
    count += extra
    # reference -> mesh: the vertices, then the triangles that need samples.
    near = NearestTriangles(mesh, target.origin)
    at_vertex, tri = near.upper(full.vertices,
                                walk_starts(near, full.vertices, to_mesh_hint, vertex_face(mesh)))
    at_vertex[_unused(full)] = -np.inf
    f = full.faces
    corner_bound = at_vertex[f].max(axis=1)
    same = (tri[f[:, 0]] == tri[f[:, 1]]) & (tri[f[:, 1]] == tri[f[:, 2]])
    backward_parts = [at_vertex.copy()]
    backward_max = _refined_max(full.vertices, backward_parts[0], near, -np.inf)
    count += len(full.vertices)
    todo = ~same | (corner_bound > backward_max)
    sampled = todo.copy()
    grid, starts, owner, other = ref.grid
    taken = np.zeros(len(grid), dtype=bool)
    while todo.any():
        pick = (todo[owner] | todo[other]) & ~taken
        taken |= pick
        points = grid[pick]
        bound, _ = near.upper(points, tri[starts[pick]])
        backward_max = _refined_max(points, bound, near, backward_max)
        backward_parts.append(bound)
        count += len(points)
        # Triangles bounded by their corners need samples only if that bound is above.
        todo = ~sampled & (corner_bound > backward_max)
        sampled |= todo
    # Finer samples where the sampled triangles come near the maximum.
    at_grid = np.full(len(grid), -np.inf)
    at_grid[taken] = np.concatenate(backward_parts[1:]) if len(backward_parts) > 1 else []
    high = _high_triangles(full, backward_parts[0], at_grid, owner, other, backward_max)
    high[~sampled] = -np.inf  # the others are bounded by their corners
    backward_max, extra = _peaks(full, high, spacing, tri, near, backward_max)
    count += extra
    backward = np.concatenate(backward_parts)
    forward, backward = forward[np.isfinite(forward)], backward[np.isfinite(backward)]
    return Sampled(float(forward_max), float(backward_max),
                   float(np.percentile(forward, 99)), float(np.percentile(backward, 99)), count)
