"""Draw order for rasterisers with a small post-transform vertex cache.

A mesh's triangles can come in any order (marching cubes and decimation
scatter them); llvmpipe shades each vertex again whenever it was not among
the last few used, so a scattered order can cost more than twice a local
one.  Sorting triangles along a Morton (Z-order) curve of their centroids and
numbering vertices in order of first use keeps neighbours together both in
the cache and in memory.  Computed once, vectorised, at upload.
"""

import numpy as np

from .mesh import column_bounds

_BITS = 10  # per axis: 2**30 cells, far finer than any mesh's triangle spacing needs


def _spread_bits(q):
    """Spread the low 10 bits of ``q`` so two zero bits follow each one."""
    q = q.astype(np.uint64) & np.uint64(0x3FF)
    q = (q | (q << np.uint64(16))) & np.uint64(0x030000FF)
    q = (q | (q << np.uint64(8))) & np.uint64(0x0300F00F)
    q = (q | (q << np.uint64(4))) & np.uint64(0x030C30C3)
    q = (q | (q << np.uint64(2))) & np.uint64(0x09249249)
    return q


def morton_face_order(vertices, faces):
    """Indices that sort ``faces`` along a Z-order curve of their centroids (stable)."""
    v = np.asarray(vertices, dtype=np.float64)
    # the mean of the three corners, summed in mean's order, without an (M, 3, 3) copy
    centroids = (v[faces[:, 0]] + v[faces[:, 1]] + v[faces[:, 2]]) / 3.0
    low, high = column_bounds(centroids)
    scale = (2 ** _BITS - 1) / np.maximum(high - low, 1e-300)
    cells = ((centroids - low) * scale).astype(np.int64)
    code = _spread_bits(cells[:, 0]) | (_spread_bits(cells[:, 1]) << np.uint64(1)) \
        | (_spread_bits(cells[:, 2]) << np.uint64(2))
    return np.argsort(code, kind="stable")


def locality_order(vertices, faces):
    """``(vertex_order, new_faces)``: the mesh renumbered for cache-friendly drawing.

    ``vertex_order[i]`` is the old index of new vertex ``i``; ``new_faces``
    are the triangles in draw order, in new vertex numbers, each with its
    corners in the original cyclic order (so winding is unchanged).  Vertices
    no face uses go last.
    """
    faces = np.asarray(faces, dtype=np.int64)
    ordered = faces[morton_face_order(vertices, faces)]
    n = len(vertices)
    flat = ordered.reshape(-1)
    first_use = np.full(n, flat.size, dtype=np.int64)
    np.minimum.at(first_use, flat, np.arange(flat.size, dtype=np.int64))
    # Vertices by first use (distinct positions: placed, not sorted), unused ones last.
    used = first_use < flat.size
    slot = np.full(flat.size, -1, dtype=np.int64)
    slot[first_use[used]] = np.flatnonzero(used)
    vertex_order = np.concatenate([slot[slot >= 0], np.flatnonzero(~used)])
    new_index = np.empty(n, dtype=np.int64)
    new_index[vertex_order] = np.arange(n)
    return vertex_order, new_index[ordered]
