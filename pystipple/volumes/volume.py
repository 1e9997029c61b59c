"""A 3-D image or label volume with its voxel geometry (spacing, origin, direction)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError


@dataclass
class Volume:
    """``data[i, j, k]`` sampled at ``origin + direction @ (spacing * (i, j, k))`` mm.

    World coordinates are patient LPS (x = left, y = posterior, z = superior).

    ``spacing`` may hold negative entries (an axis stored reversed); the
    direction matrix's columns are the world directions of the i, j and k axes.
    ``labels`` maps label id -> name for label volumes (empty for intensities).
    """

    data: np.ndarray
    spacing: tuple = (1.0, 1.0, 1.0)
    origin: tuple = (0.0, 0.0, 0.0)
    direction: np.ndarray = None  # type: ignore[assignment]  # made in __post_init__
    name: str = "volume"
    source: str | None = field(default=None, repr=False)
    labels: dict = field(default_factory=dict)

    def __post_init__(self):
        where = self.source or self.name
        data = np.asarray(self.data)
        if data.ndim != 3:
            raise InputError(f"expected a 3-D array, got {data.ndim}-D with shape {data.shape}",
                             where, "data")
        if min(data.shape) < 1:
            raise InputError(f"the volume is empty (shape {data.shape})", where, "data")
        if not (np.issubdtype(data.dtype, np.number) or data.dtype == bool):
            raise InputError(f"expected numbers, got dtype {data.dtype}", where, "data")
        spacing = np.asarray(self.spacing, dtype=np.float64).reshape(-1)
        if spacing.shape != (3,) or not np.all(np.isfinite(spacing)) or np.any(spacing == 0):
            raise InputError(f"expected three finite non-zero values, got {self.spacing}",
                             where, "spacing")
        origin = np.asarray(self.origin, dtype=np.float64).reshape(-1)
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise InputError(f"expected three finite values, got {self.origin}", where, "origin")
        direction = np.eye(3) if self.direction is None else np.asarray(self.direction, dtype=np.float64)
        if direction.shape != (3, 3) or not np.all(np.isfinite(direction)):
            raise InputError("expected a finite 3x3 matrix", where, "direction")
        if abs(np.linalg.det(direction)) < 1e-6:
            raise InputError("the axis directions are degenerate (determinant 0)", where, "direction")
        self.data = data
        self.spacing = spacing
        self.origin = origin
        self.direction = direction

    @property
    def shape(self):
        return self.data.shape

    def index_to_world(self) -> np.ndarray:
        """4x4 affine taking (i, j, k, 1) to world millimetres."""
        m = np.eye(4)
        m[:3, :3] = self.direction * np.asarray(self.spacing)[None, :]
        m[:3, 3] = self.origin
        return m

    def is_mirrored(self) -> bool:
        """True when index space and world space have opposite handedness."""
        return bool(np.linalg.det(self.index_to_world()[:3, :3]) < 0.0)

    def world_bounds(self):
        """(2, 3) box around the voxel centres in world coordinates."""
        n = np.array(self.shape) - 1
        corners = np.array([[a, b, c] for a in (0, n[0]) for b in (0, n[1]) for c in (0, n[2])],
                           dtype=np.float64)
        m = self.index_to_world()
        world = corners @ m[:3, :3].T + m[:3, 3]
        return np.array([world.min(axis=0), world.max(axis=0)])
