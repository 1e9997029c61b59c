"""Per-vertex curvature tensors, fitted to how the normal turns along each edge, then smoothed.

For a vertex with unit normal n, the shape operator S maps a tangent step e
to the change of the normal along it (dn = S e).  Each edge gives one such
pair; S (symmetric, 2x2 in a tangent basis) is their least-squares fit.  The
sign is the one of outward normals: a sphere of radius R has S = I / R
(positive, convex).  Segmentation surfaces are noisy at the voxel scale, so
the tensors are averaged over their neighbours (``smoothing`` rounds) before
anything is read from them.
"""

import numpy as np

from .edges import neighbour_sum


def tangent_basis(normals):
    """Two unit tangents per normal, (N, 3) each, continuous except near a pole."""
    n = np.asarray(normals, dtype=np.float64)
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(n, helper)
    length = np.linalg.norm(t1, axis=1, keepdims=True)
    # A zero normal (a vertex no face gives one) gets the x axis: any basis will do.
    t1 = np.where(length > 0, t1 / np.where(length > 0, length, 1.0), [[1.0, 0.0, 0.0]])
    return t1, np.cross(n, t1)


def curvature_tensors(vertices, normals, edges, smoothing=2):
    """Symmetric 3x3 tangent-plane shape operators per vertex, (N, 3, 3), float64.

    ``edges`` is a ``geometry.edges.Edges`` of the mesh.  Vertices with too few edges to
    fit (isolated, or only parallel edges) get zero curvature.
    """
    p = np.asarray(vertices, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    count = len(p)
    t1, t2 = tangent_basis(n)
    i, j = edges.vertices[:, 0], edges.vertices[:, 1]
    # Both directions of each edge, each fitted at its start vertex.
    start = np.concatenate([i, j])
    end = np.concatenate([j, i])
    e = p[end] - p[start]
    dn = n[end] - n[start]
    length2 = np.einsum("ij,ij->i", e, e)
    weight = np.where(length2 > 0, 1.0 / np.where(length2 > 0, length2, 1.0), 0.0)
    e1 = np.einsum("ij,ij->i", e, t1[start])
    e2 = np.einsum("ij,ij->i", e, t2[start])
    d1 = np.einsum("ij,ij->i", dn, t1[start])
    d2 = np.einsum("ij,ij->i", dn, t2[start])
    # Unknowns (a, b, c) of S = [[a, b], [b, c]]: rows [e1, e2, 0] -> d1, [0, e1, e2] -> d2.
    def total(values):
        return np.bincount(start, weights=values * weight, minlength=count)

    ata = np.empty((count, 3, 3))
    ata[:, 0, 0] = total(e1 * e1)
    ata[:, 0, 1] = ata[:, 1, 0] = total(e1 * e2)
    ata[:, 1, 1] = total(e1 * e1 + e2 * e2)
    ata[:, 1, 2] = ata[:, 2, 1] = total(e1 * e2)
    ata[:, 0, 2] = ata[:, 2, 0] = 0.0
    ata[:, 2, 2] = total(e2 * e2)
    atb = np.stack([total(e1 * d1), total(e2 * d1 + e1 * d2), total(e2 * d2)], axis=1)
    # A tiny ridge keeps vertices with one edge direction solvable (their S tends to 0).
    scale = np.trace(ata, axis1=1, axis2=2)
    ata += (1e-9 * scale + 1e-300)[:, None, None] * np.eye(3)
    a, b, c = np.linalg.solve(ata, atb[..., None])[..., 0].T
    tensors = (a[:, None, None] * np.einsum("ni,nj->nij", t1, t1)
               + b[:, None, None] * (np.einsum("ni,nj->nij", t1, t2)
                                     + np.einsum("ni,nj->nij", t2, t1))
               + c[:, None, None] * np.einsum("ni,nj->nij", t2, t2))
    return smooth_tensors(tensors, n, edges, smoothing)


def smooth_tensors(tensors, normals, edges, rounds):
    """Average each tensor with its edge neighbours ``rounds`` times, kept in the tangent plane."""
    if rounds <= 0:
        return tensors
    count = len(tensors)
    i, j = edges.vertices[:, 0], edges.vertices[:, 1]
    degree = np.bincount(np.concatenate([i, j]), minlength=count).astype(np.float64)
    n = np.asarray(normals, dtype=np.float64)
    project = np.eye(3)[None] - np.einsum("ni,nj->nij", n, n)
    flat = tensors.reshape(count, 9)
    for _ in range(rounds):
        summed = flat.copy()
        for column in range(9):
            values = flat[:, column]
            summed[:, column] += neighbour_sum(values, i, j, count)
        flat = summed / (1.0 + degree)[:, None]
        t = flat.reshape(count, 3, 3)
        flat = (project @ t @ project).reshape(count, 9)
    return flat.reshape(count, 3, 3)


def principal_curvatures(tensors, normals):
    """(k1, k2) per vertex, k1 >= k2, from the tangent-plane tensors."""
    t1, t2 = tangent_basis(normals)
    a = np.einsum("ni,nij,nj->n", t1, tensors, t1)
    b = np.einsum("ni,nij,nj->n", t1, tensors, t2)
    c = np.einsum("ni,nij,nj->n", t2, tensors, t2)
    mean = 0.5 * (a + c)
    spread = np.sqrt(0.25 * (a - c) ** 2 + b * b)
    return mean + spread, mean - spread


def normal_curvature(tensors, directions):
    """Curvature along ``directions`` (N, 3; need not be unit or tangent-only), zero where null."""
    d = np.asarray(directions, dtype=np.float64)
    length2 = np.einsum("ij,ij->i", d, d)
    quad = np.einsum("ni,nij,nj->n", d, tensors, d)
    return np.where(length2 > 0, quad / np.where(length2 > 0, length2, 1.0), 0.0)


def mean_curvature(vertices, normals, pairs):
    """Mean curvature H per vertex, the cheap way: the average over a vertex's edges of the
    normal curvature along each, (n_j - n_i) . e / |e|^2 (for edge directions spread round
    the vertex this is trace(S) / 2 of the tensors above, with their sign: a sphere of
    radius R reads 1 / R).  ``pairs`` (E, 2) are the edges' vertex ids, each edge once."""
    p = np.asarray(vertices, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    i, j = np.asarray(pairs[:, 0]), np.asarray(pairs[:, 1])
    e = p[j] - p[i]
    length2 = np.einsum("ij,ij->i", e, e)
    kappa = np.einsum("ij,ij->i", n[j] - n[i], e) / np.where(length2 > 0, length2, 1.0)
    kappa = np.where(length2 > 0, kappa, 0.0)
    count = len(p)
    used = (length2 > 0).astype(np.float64)
    total = np.bincount(i, weights=kappa, minlength=count) + np.bincount(j, weights=kappa,
                                                                        minlength=count)
    edges = np.bincount(i, weights=used, minlength=count) + np.bincount(j, weights=used,
                                                                       minlength=count)
    return np.where(edges > 0, total / np.where(edges > 0, edges, 1.0), 0.0)
