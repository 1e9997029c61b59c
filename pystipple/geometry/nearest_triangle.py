"""The nearest triangle of a mesh to many points: exact distances, fast.

``point_triangle`` is the exact distance from a point to one triangle.
``NearestTriangles`` finds, for many points at once, a triangle near each:

* ``start``: the triangle of the nearest of four points spread over every
  triangle (a k-d tree);
* ``walk``: from there, across the mesh's edges towards the point's
  projection, until the projection falls inside the triangle (a few steps);
* the distance to that triangle is never below the distance to the surface
  and equals it wherever that triangle is the nearest;
* ``exact``: the distance to the surface, certified: a triangle with a point
  within ``u`` of ``p`` has its centroid within ``u`` plus its radius about
  the centroid, so every triangle whose centroid lies that near is measured
  (one tree per class of radius, so a few huge triangles do not widen every
  search).

Coordinates are taken relative to an origin, so a mesh far from 0 measures
as one at 0.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ..extras import require
from .mesh import Mesh

CHUNK = 65536  # rows per block (keeps the temporaries in cache)
WALK_STEPS = 16  # steps of a walk at most
# Points of every triangle in the k-d tree that gives the walk its start
# (barycentric weights: the centroid and three inner points).
START_WEIGHTS = np.array([[1 / 3, 1 / 3, 1 / 3], [4 / 6, 1 / 6, 1 / 6],
                          [1 / 6, 4 / 6, 1 / 6], [1 / 6, 1 / 6, 4 / 6]])


def point_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance from ``p[i]`` to the triangle ``(a[i], b[i], c[i])`` (rows of (n, 3)).

    The foot inside the triangle (plane distance) or else on an edge; a
    degenerate triangle (a segment or a point) is measured as its edges.
    """
    n = len(p)
    out = np.empty(n)
    for s in range(0, n, CHUNK):
        e = min(n, s + CHUNK)
        out[s:e] = _point_triangle(p[s:e].T, a[s:e].T, b[s:e].T, c[s:e].T)
    return out


def _point_triangle(p, a, b, c):
    ax, ay, az = a
    ux, uy, uz = b[0] - ax, b[1] - ay, b[2] - az  # ab
    vx, vy, vz = c[0] - ax, c[1] - ay, c[2] - az  # ac
    wx, wy, wz = p[0] - ax, p[1] - ay, p[2] - az  # ap
    uu, vv = ux * ux + uy * uy + uz * uz, vx * vx + vy * vy + vz * vz
    uv, ww = ux * vx + uy * vy + uz * vz, wx * wx + wy * wy + wz * wz
    wu, wv = wx * ux + wy * uy + wz * uz, wx * vx + wy * vy + wz * vz
    den = uu * vv - uv * uv
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (vv * wu - uv * wv) / den
        t = (uu * wv - uv * wu) / den
        inside = (den > 1e-12 * uu * vv) & (s >= 0) & (t >= 0) & (s + t <= 1)
        t_ab = np.where(uu > 0, np.clip(wu / uu, 0.0, 1.0), 0.0)
        t_ac = np.where(vv > 0, np.clip(wv / vv, 0.0, 1.0), 0.0)
        dx, dy, dz = vx - ux, vy - uy, vz - uz  # bc
        qx, qy, qz = wx - ux, wy - uy, wz - uz  # bp
        dd, qd = dx * dx + dy * dy + dz * dz, qx * dx + qy * dy + qz * dz
        t_bc = np.where(dd > 0, np.clip(qd / dd, 0.0, 1.0), 0.0)
        edge = np.minimum(np.minimum(ww - 2 * t_ab * wu + t_ab * t_ab * uu,
                                     ww - 2 * t_ac * wv + t_ac * t_ac * vv),
                          qx * qx + qy * qy + qz * qz - 2 * t_bc * qd + t_bc * t_bc * dd)
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        plane = (wx * nx + wy * ny + wz * nz) ** 2 / (nx * nx + ny * ny + nz * nz)
    return np.sqrt(np.maximum(np.where(inside, np.minimum(plane, edge), edge), 0.0))


def _frames(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Per triangle, 12 numbers: corner a, the rows g1, g2 with (s, t) = (g1 . (p - a),
    g2 . (p - a)) the barycentric weights of b and c of p's projection onto the plane,
    and the unit normal.  A degenerate triangle gets NaN weights."""
    u, v = b - a, c - a
    uu, vv, uv = (u * u).sum(1), (v * v).sum(1), (u * v).sum(1)
    den = uu * vv - uv * uv
    ok = den > 1e-12 * uu * vv
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(ok, 1.0 / den, np.nan)[:, None]
        g1 = (vv[:, None] * u - uv[:, None] * v) * inv
        g2 = (uu[:, None] * v - uv[:, None] * u) * inv
        n = np.cross(u, v)
        n = n / np.linalg.norm(n, axis=1)[:, None]
    n[~ok] = np.nan
    return np.ascontiguousarray(np.concatenate([a, g1, g2, n], axis=1))


def face_neighbours(faces: np.ndarray) -> np.ndarray:
    """(F, 3): the face across the edge opposite each corner (-1 on a border; one of
    them where more than two faces share the edge)."""
    f = np.asarray(faces, dtype=np.int64)
    nf = len(f)
    if not nf:
        return np.full((0, 3), -1, dtype=np.int64)
    # Edge opposite corner j joins corners j+1 and j+2.
    lo = np.concatenate([np.minimum(f[:, (j + 1) % 3], f[:, (j + 2) % 3]) for j in range(3)])
    hi = np.concatenate([np.maximum(f[:, (j + 1) % 3], f[:, (j + 2) % 3]) for j in range(3)])
    key = lo * (int(f.max()) + 1) + hi
    order = np.argsort(key, kind="stable")
    k = key[order]
    pair = np.flatnonzero(k[1:] == k[:-1])
    first, second = order[pair], order[pair + 1]
    flat = np.full(3 * nf, -1, dtype=np.int64)  # index j * nf + face
    flat[first] = second % nf
    flat[second] = first % nf
    return flat.reshape(3, nf).T.copy()


class NearestTriangles:
    """A mesh prepared for nearest-triangle queries (module text)."""

    def __init__(self, mesh: Mesh, origin: np.ndarray | None = None) -> None:
        cKDTree = require("scipy.spatial", "measuring the distance between meshes").cKDTree
        self.cKDTree = cKDTree
        self.mesh = mesh
        self.origin = mesh.center if origin is None else np.asarray(origin, dtype=np.float64)
        v = mesh.vertices - self.origin
        self.corners = [np.ascontiguousarray(v[mesh.faces[:, i]]) for i in range(3)]
        self._start_tree: Any = None
        self._neighbours: np.ndarray | None = None
        self._classes = None
        self.scale = float(np.abs(v).max()) if len(v) else 0.0

    def prepared(self) -> "NearestTriangles":
        """Itself with its searches built (so threads can share it)."""
        if self.mesh.face_count:
            self.start(np.zeros((1, 3)))
            self.walk(np.zeros((1, 3)), np.zeros(1, dtype=np.int64))
            self._radius_classes()
        return self

    def local(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, dtype=np.float64).reshape(-1, 3) - self.origin

    # -- upper bounds --------------------------------------------------------------
    def start(self, local: np.ndarray) -> np.ndarray:
        """A triangle near each point (local coordinates): the k-d tree's."""
        if self._start_tree is None:
            a, b, c = self.corners
            points = np.concatenate([w[0] * a + w[1] * b + w[2] * c for w in START_WEIGHTS])
            self._start_tree = self.cKDTree(points, balanced_tree=False)
        index = self._start_tree.query(local, workers=-1)[1]
        return index % self.mesh.face_count

    def walk(self, local: np.ndarray, tri: np.ndarray, steps: int = WALK_STEPS
             ) -> tuple[np.ndarray, np.ndarray]:
        """From ``tri``, step across the edge beyond which each point's projection lies,
        until it lies inside (or a border, a degenerate triangle, a step back, or
        ``steps``).  Returns the triangles reached and the distances to them."""
        if self._neighbours is None:
            self._neighbours = face_neighbours(self.mesh.faces).reshape(-1)
            self._frames = [np.ascontiguousarray(x) for x in _frames(*self.corners).T]
        ax, ay, az, g1x, g1y, g1z, g2x, g2y, g2z, nx, ny, nz = self._frames
        neighbours = self._neighbours
        tri_out = np.array(tri, dtype=np.int64)
        dist = np.empty(len(tri_out))
        # The points still walking, compacted each step (columns: contiguous arithmetic).
        index = np.arange(len(tri_out))
        local = np.asarray(local, dtype=np.float64)
        px, py, pz = (np.ascontiguousarray(local[:, k]) for k in range(3))
        t = tri_out.copy()
        previous = np.full(len(t), -1, dtype=np.int64)
        for step in range(steps + 1):
            if not len(index):
                break
            wx, wy, wz = px - ax[t], py - ay[t], pz - az[t]
            s = wx * g1x[t] + wy * g1y[t] + wz * g1z[t]
            q = wx * g2x[t] + wy * g2y[t] + wz * g2z[t]
            r = 1.0 - s - q
            low = np.minimum(np.minimum(r, s), q)
            corner = np.where(r <= s, np.where(r <= q, 0, 2), np.where(s <= q, 1, 2))
            nxt = neighbours[3 * t + corner]
            move = (low < -1e-9) & (nxt >= 0) & (nxt != previous)
            if step == steps:
                move[:] = False
            stay = ~move
            tri_out[index[stay]] = t[stay]
            # Inside (False for a degenerate triangle's NaN): the plane distance is the
            # distance to the triangle.
            done = stay & (low >= 0.0)
            td = t[done]
            dist[index[done]] = np.abs(wx[done] * nx[td] + wy[done] * ny[td] + wz[done] * nz[td])
            edge = stay & ~(low >= 0.0)
            if edge.any():
                dist[index[edge]] = self.to(local[index[edge]], t[edge])
            index, previous, t = index[move], t[move], nxt[move]
            px, py, pz = px[move], py[move], pz[move]
        return tri_out, dist

    def to(self, local: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """Distance from each point to its triangle ``tri``."""
        a, b, c = self.corners
        return point_triangle(local, a[tri], b[tri], c[tri])

    def upper(self, points: np.ndarray, tri: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """(an upper bound of each point's distance to the surface, the triangle it is the
        distance to): walked from ``tri``, or from the k-d tree's start."""
        local = self.local(points)
        if tri is None:
            tri = self.start(local)
        tri, dist = self.walk(local, tri)
        return dist, tri

    def tighter(self, points: np.ndarray, upper: np.ndarray, k: int = 4) -> np.ndarray:
        """Upper bounds lowered by the k-d tree's ``k`` nearest starts, each walked."""
        local = self.local(points)
        best = np.array(upper, dtype=np.float64)
        if not len(local):
            return best
        self.start(local[:1])  # the tree
        index = self._start_tree.query(local, k=min(k, 4 * self.mesh.face_count),
                                       workers=-1)[1].reshape(len(local), -1)
        for column in index.T:
            best = np.minimum(best, self.walk(local, column % self.mesh.face_count)[1])
        return best

    # -- exact -----------------------------------------------------------------------
    def _radius_classes(self):
        if self._classes is None:
            a, b, c = self.corners
            centroids = (a + b + c) / 3.0
            radius = np.sqrt(np.max([((x - centroids) ** 2).sum(1) for x in (a, b, c)], axis=0))
            typical = max(float(np.median(radius)), 1e-300)
            edges = typical * np.array([1.5, 4.0, 16.0, 64.0, np.inf])
            group = np.searchsorted(edges, radius)
            self._classes = []
            for g in range(len(edges)):
                members = np.flatnonzero(group == g)
                if len(members):
                    self._classes.append((members, float(radius[members].max()),
                                          self.cKDTree(centroids[members], balanced_tree=False)))
        return self._classes

    def exact(self, points: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The distance from each point to the surface, given an upper bound of it."""
        local = self.local(points)
        best = np.array(upper, dtype=np.float64)
        if not len(local):
            return best
        slack = 1e-9 * (self.scale + float(np.abs(local).max())) + 1e-300
        a, b, c = self.corners
        for members, radius, tree in self._radius_classes():
            found = tree.query_ball_point(local, best + radius + slack, workers=-1,
                                          return_sorted=False)
            counts = np.fromiter((len(x) for x in found), dtype=np.int64, count=len(found))
            total = int(counts.sum())
            if not total:
                continue
            which = np.repeat(np.arange(len(local)), counts)
            tri = members[np.fromiter(itertools.chain.from_iterable(found), dtype=np.int64,
                                      count=total)]
            np.minimum.at(best, which, point_triangle(local[which], a[tri], b[tri], c[tri]))
        return best
