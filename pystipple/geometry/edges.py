"""Edge topology of a triangle mesh: unique edges, the edges of each face, the faces of each
edge, and sums over each vertex's edge neighbours."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np


def edge_keys(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """One integer per face edge, lower corner x ``vertex_count`` + higher: edge 0 (corners
    0-1) of every face, then edge 1 (1-2), then edge 2 (2-0)."""
    f = np.asarray(faces, dtype=np.int64)
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    return np.minimum(a, b) * np.int64(max(int(vertex_count), 1)) + np.maximum(a, b)


def edge_pairs(faces, vertex_count):
    """(E, 2) vertex ids of the mesh's edges joining two different vertices, each once, lower
    id first, in key order (``Edges.of(...).vertices`` less its degenerate rows)."""
    key = edge_keys(faces, vertex_count)
    count = np.int64(max(int(vertex_count), 1))
    key = np.sort(key[key // count != key % count])
    key = key[np.concatenate([[True], key[1:] != key[:-1]])] if len(key) else key
    return np.stack([key // count, key % count], axis=1)


def neighbour_sum(values, i, j, count):
    """For each vertex, the sum of ``values`` over its edge neighbours (edges ``i``-``j``)."""
    return (np.bincount(i, weights=values[j], minlength=count)
            + np.bincount(j, weights=values[i], minlength=count))


def neighbour_summer(i: np.ndarray, j: np.ndarray,
                     count: int) -> Callable[[np.ndarray], np.ndarray]:
    """A function of (N,) or (N, K) values giving ``neighbour_sum`` of each column, bit for
    bit, for edges ``i``-``j`` sorted by (i, j) (``Edges.vertices``): with SciPy, two sparse
    products made once (rows ``i`` then rows ``j``, each row's terms in edge order, the
    order ``bincount`` adds them), three to four times faster over repeated rounds; else
    ``neighbour_sum`` itself."""
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    try:
        from scipy import sparse  # the volumes extra
    except ImportError:  # the same sums through bincount
        def summed(values: np.ndarray) -> np.ndarray:
            if values.ndim == 1:
                return neighbour_sum(values, i, j, count)
            return np.stack([neighbour_sum(values[:, k], i, j, count)
                             for k in range(values.shape[1])], axis=1)
        return summed
    ones = np.ones(len(i))

    def rows(r: np.ndarray, c: np.ndarray) -> Any:
        order = np.argsort(r, kind="stable")  # keeps edge order within a row
        start = np.zeros(count + 1, dtype=np.int64)
        np.cumsum(np.bincount(r, minlength=count), out=start[1:])
        return sparse.csr_matrix((ones, c[order], start), shape=(count, count))

    upper, lower = rows(i, j), rows(j, i)
    return lambda values: upper @ values + lower @ values


@dataclass(frozen=True)
class Edges:
    """``vertices`` (E, 2), lower index first; ``of_face`` (M, 3): edge k of a face joins
    its corners k and k+1; ``faces`` (E, 2): the first two faces of each edge, -1 where
    there is none; ``face_count`` (E,): how many faces share the edge (1: boundary,
    more than 2: non-manifold)."""

    vertices: np.ndarray
    of_face: np.ndarray
    faces: np.ndarray
    face_count: np.ndarray

    @classmethod
    def of(cls, faces, vertex_count):
        m = len(faces)
        key = edge_keys(faces, vertex_count)
        vertex_count = max(int(vertex_count), 1)
        # One stable sort gives what np.unique(key, return_inverse=True) and a stable sort
        # of its inverse gave (the inverse orders rows as the keys do): the same arrays.
        order = np.argsort(key, kind="stable")
        ordered = key[order]
        first = np.empty(len(key), dtype=bool)
        first[:1] = True
        np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
        unique = ordered[first]
        inverse = np.empty(len(key), dtype=np.intp)
        inverse[order] = np.cumsum(first) - 1
        vertices = np.stack([unique // vertex_count, unique % vertex_count], axis=1)
        of_face = inverse.reshape(3, m).T.copy()
        face_of_row = np.tile(np.arange(m), 3)
        count = np.bincount(inverse, minlength=len(unique))
        # The first two faces of each edge: rows by edge id (stable), then pick positions.
        start = np.concatenate([[0], np.cumsum(count)[:-1]])
        adjacent = np.full((len(unique), 2), -1, dtype=np.int64)
        adjacent[:, 0] = face_of_row[order[start]]
        two = count >= 2
        adjacent[two, 1] = face_of_row[order[start[two] + 1]]
        for array in (vertices, of_face, adjacent, count):
            array.flags.writeable = False
        return cls(vertices, of_face, adjacent, count)

    @property
    def boundary(self):
        return self.face_count == 1
