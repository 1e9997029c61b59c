"""Skip whole clusters of back-facing triangles before the GPU sees them.

On llvmpipe the per-vertex and per-triangle work runs on one thread, and
back-face culling only happens after it.  The mapper's triangles come in a
spatially coherent order (vertex_order), so runs of ``size`` consecutive
triangles are compact patches.  For each patch a bounding sphere and a cone
around its face normals give a conservative test: the patch is skipped only
when every triangle in it faces away from the eye, so the image is unchanged.

For triangle t with unit normal n_t, vertex v_t and patch centre c:
(v_t - e).n_t = (v_t - c).n_t + (c - e).n_t.  The first term is at least
``min_offset`` (precomputed); with u the unit vector from the eye to c and
theta the angle between u and the cone axis, n_t.u >= cos(theta + alpha)
for every normal within the cone's half-angle alpha.  The patch faces away
when min_offset + |c - e| cos(theta + alpha) > 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


CLUSTER_SIZE = 256  # triangles: small enough to be flat, large enough to be cheap to test
# Clusters ordered together front to back: runs of 4 beat single clusters on Table 1's rows
# (fewer draw ranges for llvmpipe to set up, nearly the same early depth rejection).
ORDER_GROUP = 4


@dataclass
class Clusters:
    centre: np.ndarray  # (k, 3)
    axis: np.ndarray  # (k, 3) unit cone axis
    half_angle: np.ndarray  # (k,) radians; >= pi/2 means never culled
    min_offset: np.ndarray  # (k,) min over triangles of (v_t - c).n_t
    size: int
    faces: int
    _group_centre: tuple[Any, ...] | None = field(default=None, repr=False, compare=False)

    @classmethod
    def of(cls, vertices, faces, size=CLUSTER_SIZE):
        """Clusters of ``size`` consecutive triangles of an outward-wound mesh."""
        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces)
        count = len(f)
        k = -(-count // size)
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        n = np.cross(b - a, c - a)
        length = np.linalg.norm(n, axis=1)
        degenerate = length < 1e-300
        n = n / np.where(degenerate, 1.0, length)[:, None]
        # Pad with copies of each cluster's own last triangle: min/max stay exact.
        index = np.minimum(np.arange(k * size), count - 1).reshape(k, size)
        # each triangle's box first, then each cluster's (the same min and max)
        low = np.minimum(np.minimum(a, b), c)[index].min(axis=1)
        high = np.maximum(np.maximum(a, b), c)[index].max(axis=1)
        centre = 0.5 * (low + high)
        normals = n[index]
        mean = normals.sum(axis=1)
        axis = mean / np.maximum(np.linalg.norm(mean, axis=1), 1e-300)[:, None]
        cos = np.einsum("kti,ki->kt", normals, axis)
        half = np.arccos(np.clip(cos.min(axis=1), -1.0, 1.0))
        # A zero-area triangle has no facing: its cluster is never culled.
        half[degenerate[index].any(axis=1)] = np.pi
        offset = np.einsum("kti,kti->kt", a[index] - centre[:, None, :], normals).min(axis=1)
        return cls(centre, axis, half, offset, size, count)

    def back_facing(self, eye: Any = None, direction: Any = None) -> np.ndarray:
        """True for clusters that face away from ``eye`` (or along ``direction``, orthographic)."""
        if direction is not None:
            d = np.asarray(direction, dtype=np.float64)
            theta = np.arccos(np.clip(self.axis @ d, -1.0, 1.0))
            return (theta + self.half_angle < 0.5 * np.pi) & (self.half_angle < 0.5 * np.pi)
        to_centre = self.centre - np.asarray(eye, dtype=np.float64)
        distance = np.linalg.norm(to_centre, axis=1)
        u = to_centre / np.maximum(distance, 1e-300)[:, None]
        theta = np.arccos(np.clip(np.einsum("ki,ki->k", u, self.axis), -1.0, 1.0))
        angle = theta + self.half_angle
        margin = self.min_offset + distance * np.cos(angle)
        # Small safety factor: float32 vertices and rasterisation must never disagree.
        slack = 1e-6 * (distance + np.abs(self.min_offset))
        return (angle < np.pi) & (self.half_angle < 0.5 * np.pi) & (margin > slack)

    def visible_ranges(self, culled: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """(first triangle, triangle count) of each run of clusters that are drawn."""
        keep = ~np.asarray(culled, dtype=bool)
        if keep.all():
            return np.array([0]), np.array([self.faces])
        edges = np.diff(np.concatenate([[False], keep, [False]]).astype(np.int8))
        starts = np.flatnonzero(edges == 1)
        stops = np.flatnonzero(edges == -1)
        first = starts * self.size
        last = np.minimum(stops * self.size, self.faces)
        return first, last - first

    def nearest_first_ranges(self, culled: Any, eye: Any = None, direction: Any = None,
                             group: int = ORDER_GROUP) -> tuple[np.ndarray, np.ndarray]:
        """(first, count) of the kept clusters, nearest to ``eye`` first (or first along
        ``direction``), clusters adjacent in both orders merged.

        Clusters are ordered in runs of ``group`` (by the run's mean centre) and keep
        their stored order inside a run: nearly the same early depth rejection with a
        quarter of the draw ranges.  The depth test leaves the same nearest surface
        whatever the order, so the image is the same.
        """
        k = len(self.centre)
        if self._group_centre is None or self._group_centre[0] != group:
            runs = np.minimum(np.arange(-(-k // group) * group), k - 1).reshape(-1, group)
            centre = self.centre[runs].mean(axis=1)
            self._group_centre = (group, centre, np.einsum("ki,ki->k", centre, centre))
        _, centre, squared = self._group_centre
        if direction is not None:
            key = centre @ np.asarray(direction, dtype=np.float64)
        else:  # squared distance less |eye|^2, the same for every run
            key = squared - 2.0 * (centre @ np.asarray(eye, dtype=np.float64))
        order = (np.argsort(key, kind="stable")[:, None] * group + np.arange(group)).ravel()
        order = order[order < k]
        order = order[~np.asarray(culled, dtype=bool)[order]]
        if not len(order):
            return order, order
        # (np.diff and np.r_ cost more per call than the whole sort on a small mesh)
        breaks = np.flatnonzero(order[1:] - order[:-1] != 1)
        starts = order[np.concatenate(([0], breaks + 1))]
        stops = order[np.concatenate((breaks, [len(order) - 1]))] + 1
        first = starts * self.size
        return first, np.minimum(stops * self.size, self.faces) - first
