"""Surface error: distances from points on a mesh to an analytic surface or a reference mesh."""

import numpy as np

from ..extras import require
from .mesh import face_cross


def sample_surface(mesh, count=20000, seed=0):
    """``count`` points spread over the mesh by area (deterministic for a given seed)."""
    v, f = mesh.vertices, mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(face_cross(v, f), axis=1)
    rng = np.random.default_rng(seed)
    chosen = rng.choice(len(f), size=count, p=area / area.sum())
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    # Uniform barycentric coordinates (square-root trick).
    w0, w1, w2 = 1.0 - s, s * (1.0 - r2), s * r2
    return w0[:, None] * a[chosen] + w1[:, None] * b[chosen] + w2[:, None] * c[chosen]


def summary(distances):
    d = np.abs(np.asarray(distances, dtype=np.float64))
    return {"mean_mm": float(d.mean()), "p95_mm": float(np.percentile(d, 95)),
            "max_mm": float(d.max())}


def distance_to_sdf(mesh, sdf, count=20000, seed=0):
    """|sdf| at points sampled on ``mesh``: their distance to the analytic surface sdf = 0."""
    return np.abs(sdf(sample_surface(mesh, count, seed)))


def point_triangle_distance(p, a, b, c):
    """Euclidean distance from points p to triangles (a, b, c), row by row (Ericson's regions)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp = p - b
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    cp = p - c
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    closest = np.empty_like(p)
    done = np.zeros(len(p), dtype=bool)

    def take(mask, point):
        m = mask & ~done
        closest[m] = point[m] if point.ndim == 2 else point
        done[m] = True

    take((d1 <= 0) & (d2 <= 0), a)
    take((d3 >= 0) & (d4 <= d3), b)
    take((d6 >= 0) & (d5 <= d6), c)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_ab = d1 / (d1 - d3)
        take((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + t_ab[:, None] * ab)
        t_ac = d2 / (d2 - d6)
        take((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + t_ac[:, None] * ac)
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        take((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), b + t_bc[:, None] * (c - b))
        denom = 1.0 / (va + vb + vc)
        inside = a + (vb * denom)[:, None] * ab + (vc * denom)[:, None] * ac
    take(np.ones(len(p), dtype=bool), inside)
    return np.linalg.norm(p - closest, axis=1)


def _dot(x, y):
    return np.einsum("ij,ij->i", x, y)


def distance_to_mesh(mesh, reference, count=20000, seed=0, candidates=24):
    """Distance from points sampled on ``mesh`` to the nearest triangle of ``reference``.

    Candidate triangles come from a k-d tree of triangle centroids; the
    nearest of ``candidates`` is exact unless the reference's triangles are far
    larger than the distances measured.
    """
    cKDTree = require("scipy.spatial", "surface error").cKDTree

    points = sample_surface(mesh, count, seed)
    v, f = reference.vertices, reference.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    tree = cKDTree((a + b + c) / 3.0)
    k = min(candidates, len(f))
    _, idx = tree.query(points, k=k)
    idx = idx.reshape(len(points), k)
    best = np.full(len(points), np.inf)
    for column in range(k):
        t = idx[:, column]
        best = np.minimum(best, point_triangle_distance(points, a[t], b[t], c[t]))
    return best
