"""Built surfaces on disk (``files.cache``), keyed by a hash of their inputs and parameters.

A key covers everything a surface depends on (the source file's content,
the label or threshold, every filter parameter and the cache format).
Several processes may share one folder (batch workers): ``get_or_build``
holds the key's lock while it builds, so two workers never build the same
surface at once, and the rename means a reader sees a whole entry or none.
An entry may also keep the surface's ``DrawPreparation`` (what the mapper
makes of it) and its lines' and tone's ``SurfaceTerms``, so a warm run makes
neither again.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from ..files.cache import ArrayStore
from ..geometry.draw_preparation import DrawPreparation
from ..geometry.mesh import Mesh
from ..geometry.surface_terms import SurfaceTerms

_DRAW = "draw_"  # prefix of the preparation's arrays in an entry
_TERMS = "terms_"  # and of the lines' and tone's terms


class SurfaceCache:
    """Meshes stored as ``KEY.arrays`` files in ``folder`` (default: the cache folder);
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

    def store(self, key: str, mesh: Mesh, prepared: DrawPreparation | None = None,
              terms: SurfaceTerms | None = None) -> Path:
        arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "normals": mesh.normals}
        if prepared is not None:
            arrays.update({_DRAW + k: v for k, v in prepared.arrays().items()})
        if terms is not None:
            arrays.update({_TERMS + k: v for k, v in terms.arrays().items()})
        return self.arrays.store(key, arrays)

    def load_surface(self, key: str, name: str = "mesh", source: str | None = None
                     ) -> tuple[Mesh, DrawPreparation | None, SurfaceTerms | None] | None:
        """``(mesh, preparation or None, terms or None)`` stored under ``key``, or None;
        counted."""
        entry = self._read_entry(key, name, source)
        if entry is None:
            self.misses += 1
        else:
            self.hits += 1
        return entry

    def get_or_build(self, key: str, build: Callable[[], Mesh], name: str = "mesh",
                     source: str | None = None) -> tuple[Mesh, bool]:
        """``(mesh, hit)``: the stored entry, else ``build()`` stored under the key's lock.

        A process that waited for another's build finds its entry on the
        second look and counts a hit.
        """
        mesh, _, _, hit = self.get_or_build_surface(key, lambda: (build(), None, None), name,
                                                    source)
        return mesh, hit

    def get_or_build_surface(self, key: str,
                             build: Callable[[], tuple[Mesh, DrawPreparation | None,
                                                       SurfaceTerms | None]],
                             name: str = "mesh", source: str | None = None
                             ) -> tuple[Mesh, DrawPreparation | None, SurfaceTerms | None,
                                        bool]:
        """``(mesh, preparation, terms, hit)``, as ``get_or_build``; ``build()`` returns the
        mesh, its preparation and its terms (either may be None), all stored."""
        entry = self._read_entry(key, name, source)
        if entry is None:
            with self.arrays.locked(key):
                entry = self._read_entry(key, name, source)
                if entry is None:
                    self.misses += 1
                    mesh, prepared, terms = build()
                    self.store(key, mesh, prepared, terms)
                    return mesh, prepared, terms, False
        self.hits += 1
        return (*entry, True)

    def add_terms(self, key: str, mesh: Mesh, prepared: DrawPreparation | None,
                  terms: SurfaceTerms) -> Path:
        """Store the entry again with ``terms`` (made after the surface was), under the
        key's lock."""
        with self.arrays.locked(key):
            return self.store(key, mesh, prepared, terms)

    def peek(self, key: str, name: str = "mesh", source: str | None = None) -> Mesh | None:
        """The stored entry or None, counted as a hit only when found (a miss is
        counted by the ``get_or_build`` that follows)."""
        entry = self.peek_surface(key, name, source)
        return None if entry is None else entry[0]

    def peek_surface(self, key: str, name: str = "mesh", source: str | None = None
                     ) -> tuple[Mesh, DrawPreparation | None, SurfaceTerms | None] | None:
        """``(mesh, preparation or None, terms or None)`` or None, counted as ``peek``
        counts."""
        entry = self._read_entry(key, name, source)
        if entry is not None:
            self.hits += 1
        return entry

    def read_surface(self, key: str, name: str = "mesh", source: str | None = None
                     ) -> tuple[Mesh, DrawPreparation | None, SurfaceTerms | None] | None:
        """As ``peek_surface``, not counted (an entry a worker just stored)."""
        return self._read_entry(key, name, source)

    def _read(self, key: str, name: str, source: str | None) -> Mesh | None:
        entry = self._read_entry(key, name, source)
        return None if entry is None else entry[0]

    def _read_entry(self, key: str, name: str, source: str | None
                    ) -> tuple[Mesh, DrawPreparation | None, SurfaceTerms | None] | None:
        stored = self.arrays.load(key, count=False)
        if stored is None:
            return None
        try:
            mesh = Mesh.kept(stored["vertices"], stored["faces"], stored["normals"], name=name,
                             source=source)
        except Exception:  # a damaged or foreign entry: rebuild it
            return None
        draw = {k[len(_DRAW):]: v for k, v in stored.items() if k.startswith(_DRAW)}
        prepared = DrawPreparation.from_arrays(draw) if draw else None
        if prepared is not None and not prepared.fits(mesh):
            prepared = None  # of another mesh: made again when drawn
        terms = None
        if prepared is not None:  # terms are made with the preparation
            kept = {k[len(_TERMS):]: v for k, v in stored.items() if k.startswith(_TERMS)}
            terms = SurfaceTerms.from_arrays(kept) if kept else None
            if terms is not None and not terms.fits(mesh):
                terms = None
        return mesh, prepared, terms
