"""The view-independent tone terms of one mesh, per vertex: ambient occlusion and signed
curvature, each computed on first use only and kept on disk (``feature_cache``).

Curvature is the mean curvature H of the line features' tensors (shared
with them and their cache), averaged over the neighbours a few more rounds
(tone follows the shape, not the voxel steps), then mapped to
c = tanh(H * L) in [-1, 1] with L a tenth of the bounding diagonal: a
sphere reads c = 0.33, a fold a tenth of its size saturates.  Outward
normals make convex positive.
"""

from pathlib import Path

import numpy as np

from ..surfaces.cache import file_fingerprint
from . import occlusion as ao

CURVATURE_LENGTH = 0.1    # share of the bounding diagonal H is measured against
CURVATURE_SMOOTHING = 6   # extra neighbour-averaging rounds of H


def _code():
    folder = Path(__file__).resolve().parent
    return [file_fingerprint(folder / name) for name in ("shape_tone.py", "occlusion.py")]


def smooth_values(values, edges, rounds):
    """Per-vertex values averaged with their edge neighbours ``rounds`` times."""
    v = np.asarray(values, dtype=np.float64)
    i, j = edges.vertices[:, 0], edges.vertices[:, 1]
    count = len(v)
    degree = 1.0 + np.bincount(np.concatenate([i, j]), minlength=count)
    for _ in range(rounds):
        v = (v + np.bincount(i, weights=v[j], minlength=count)
             + np.bincount(j, weights=v[i], minlength=count)) / degree
    return v


class ShapeTerms:
    """Occlusion and curvature of ``mesh`` (the mapper's numbering), made when first read.

    ``normals`` point to the side that is lit (outward for a closed mesh);
    ``closed`` fills the solid for the occlusion grid; ``features`` makes
    the mapper's FeatureGeometry (for the curvature tensors) on demand.
    """

    def __init__(self, mesh, normals, closed, features, cache=None):
        self.mesh = mesh
        self.normals = np.asarray(normals, dtype=np.float64)
        self.closed = bool(closed)
        self._features = features
        self._cache = cache
        self._occlusion = None
        self._curvature = None
        self.computed = []  # what was computed here (not read from the cache): tests, bench

    def _cached(self, part, parameters, compute):
        key = None
        if self._cache is not None:
            key = self._cache.key(self.mesh, {"term": part, "parameters": parameters,
                                              "closed": self.closed, "code": _code()})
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
        features = self._features()
        mean = 0.5 * np.trace(features.tensors, axis1=1, axis2=2)
        mean = smooth_values(mean, features.edges, CURVATURE_SMOOTHING)
        diagonal = float(np.linalg.norm(np.ptp(features.vertices, axis=0)))
        c = np.tanh(mean * CURVATURE_LENGTH * (diagonal if diagonal > 0 else 1.0))
        if len(features.vertices) != len(self.mesh.vertices):  # welded: back to each corner
            _, inverse = np.unique(self.mesh.vertices, axis=0, return_inverse=True)
            c = c[inverse.reshape(-1)]
        return c
