"""Built surfaces on disk (``files.cache``), keyed by a hash of their inputs and parameters.

A key covers everything a surface depends on (the source file's content,
the label or threshold, every filter parameter and the cache format).
Several processes may share one folder (batch workers): ``get_or_build``
holds the key's lock while it builds, so two workers never build the same
surface at once, and the rename means a reader sees a whole entry or none.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from ..files.cache import ArrayStore
from ..geometry.mesh import Mesh


class SurfaceCache:
    """Meshes stored as ``KEY.npz`` files in ``folder`` (default: the cache folder);
    counts hits and misses."""

    def __init__(self, folder: str | os.PathLike | None = None) -> None:
        self.arrays = ArrayStore(folder)
        self.folder = self.arrays.folder
        self.hits = 0
        self.misses = 0

    def path(self, key: str) -> Path:
        return self.arrays.path(key)

    def load(self, key: str, name: str = "mesh", source: str | None = None) -> Mesh | None:
        """The stored mesh, or None (missing, truncated or foreign file), counted."""
        mesh = self._read(key, name, source)
        if mesh is None:
            self.misses += 1
        else:
            self.hits += 1
        return mesh

    def store(self, key: str, mesh: Mesh) -> Path:
        return self.arrays.store(key, {"vertices": mesh.vertices, "faces": mesh.faces,
                                       "normals": mesh.normals})

    def get_or_build(self, key: str, build: Callable[[], Mesh], name: str = "mesh",
                     source: str | None = None) -> tuple[Mesh, bool]:
        """``(mesh, hit)``: the stored entry, else ``build()`` stored under the key's lock.

        A process that waited for another's build finds its entry on the
        second look and counts a hit.
        """
        mesh = self._read(key, name, source)
        if mesh is None:
            with self.arrays.locked(key):
                mesh = self._read(key, name, source)
                if mesh is None:
                    self.misses += 1
                    mesh = build()
                    self.store(key, mesh)
                    return mesh, False
        self.hits += 1
        return mesh, True

    def peek(self, key: str, name: str = "mesh", source: str | None = None) -> Mesh | None:
        """The stored entry or None, counted as a hit only when found (a miss is
        counted by the ``get_or_build`` that follows)."""
        mesh = self._read(key, name, source)
        if mesh is not None:
            self.hits += 1
        return mesh

    def _read(self, key: str, name: str, source: str | None) -> Mesh | None:
        stored = self.arrays.load(key, count=False)
        if stored is None:
            return None
        try:
            return Mesh(stored["vertices"], stored["faces"], stored["normals"], name=name,
                        source=source)
        except Exception:  # a damaged or foreign entry: rebuild it
            return None
