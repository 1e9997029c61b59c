"""The view-independent tone terms of one mesh, per vertex: ambient occlusion and signed
curvature, each computed on first use only and kept on disk (``feature_cache``).

Curvature is the mean curvature H (``geometry.curvature.mean_curvature``:
the trace of the lines' shape operator, read from the edges directly, so a
300,000-triangle mesh takes a fraction of a second), averaged over the
neighbours a few rounds (tone follows the shape, not the voxel steps),
then mapped to
c = tanh(H * L) in [-1, 1] with L a tenth of the bounding diagonal: a
sphere reads c = 0.33, a fold a tenth of its size saturates.  Outward
normals make convex positive.
"""

from __future__ import annotations

from typing import Any
import numpy as np

from ..files.code_key import code_version
from . import occlusion as ao
from .edges import edge_pairs, neighbour_sum
from .mesh import coincident_vertices

CURVATURE_LENGTH = 0.1    # share of the bounding diagonal H is measured against
CURVATURE_SMOOTHING = 8   # neighbour-averaging rounds of H


def smooth_values(values, pairs, rounds):
    """Per-vertex values averaged with their edge neighbours ``rounds`` times."""
    v = np.asarray(values, dtype=np.float64)
    i, j = pairs[:, 0], pairs[:, 1]
    count = len(v)
    degree = 1.0 + np.bincount(np.concatenate([i, j]), minlength=count)
    for _ in range(rounds):
        v = (v + neighbour_sum(v, i, j, count)) / degree
    return v


class ShapeTerms:
    """Occlusion and curvature of ``mesh`` (the mapper's numbering), made when first read.

    ``normals`` point to the side that is lit (outward for a closed mesh);
    ``closed`` fills the solid for the occlusion grid.  ``occlusion`` and
    ``curvature``: the terms when they were kept (``geometry.surface_terms``).
    """

    def __init__(self, mesh: Any, normals: Any, closed: bool, cache: Any = None,
                 occlusion: Any = None, curvature: Any = None) -> None:
        self.mesh = mesh
        self.normals = np.asarray(normals, dtype=np.float64)
        self.closed = bool(closed)
        self._cache = cache
        self._occlusion = occlusion
        self._curvature = curvature
        self.computed: list[str] = []  # what was computed here (not read from the cache): tests, bench

    def key(self, part, parameters):
        """The feature-cache entry of term ``part`` made with ``parameters``."""
        return self._cache.key(self.mesh, {"term": part, "parameters": parameters,
                                           "closed": self.closed}, code_version(__name__))

    def _cached(self, part, parameters, compute):
        key = None
        if self._cache is not None:
            key = self.key(part, parameters)
            stored = self._cache.load(key, part)
            if stored is not None:
                return stored["values"]
        values = compute()
        self.computed.append(part)
        if self._cache is not None:
            self._cache.store(key, part, {"values": values})
        return values

    @property
    def occlusion(self):
        if self._occlusion is None:
            params = [ao.DIRECTIONS, ao.GRID, ao.RADIUS]
            self._occlusion = self._cached("occlusion", params, lambda: ao.grid_occlusion(
                self.mesh.vertices, self.mesh.faces, self.normals, closed=self.closed))
        return self._occlusion

    @property
    def curvature(self):
        if self._curvature is None:
            params = [CURVATURE_LENGTH, CURVATURE_SMOOTHING]
            self._curvature = self._cached("curvature", params, self._signed_curvature)
        return self._curvature

    def _signed_curvature(self):
        from .curvature import mean_curvature

        vertices, faces, normals, corner = welded(self.mesh.vertices, self.mesh.faces,
                                                  self.normals)
        if len(faces) == 0:
            return np.zeros(len(self.mesh.vertices))
        pairs = edge_pairs(faces, len(vertices))
        mean = smooth_values(mean_curvature(vertices, normals, pairs), pairs,
                             CURVATURE_SMOOTHING)
        diagonal = float(np.linalg.norm(np.ptp(vertices, axis=0)))
        c = np.tanh(mean * CURVATURE_LENGTH * (diagonal if diagonal > 0 else 1.0))
        return c if corner is None else c[corner]


def welded(vertices, faces, normals):
    """Exactly coincident vertices merged (STL keeps each corner apart), their unit normals
    averaged: (vertices, faces, normals, index of each old vertex or None when none merge)."""
    v = np.asarray(vertices, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 0, n / np.where(length > 0, length, 1.0), 0.0)
    groups = coincident_vertices(v)
    if groups is None:
        return v, np.asarray(faces), n, None
    first, inverse = groups
    merged = np.zeros((len(first), 3))
    for axis in range(3):
        merged[:, axis] = np.bincount(inverse, weights=n[:, axis], minlength=len(first))
    length = np.linalg.norm(merged, axis=1, keepdims=True)
    merged = np.where(length > 0, merged / np.where(length > 0, length, 1.0), 0.0)
    return v[first], inverse[np.asarray(faces)], merged, inverse
