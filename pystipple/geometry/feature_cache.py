"""On-disk cache of what feature lines precompute per mesh (edges, smoothed normals, contour
culling groups, curvature tensors), keyed by a hash of the mesh, the parameters and the computing module's code
(``files.code_key``).

Entries live in ``files.cache``: written atomically, a key covers every
input (the mesh's arrays, the parameters, the code the computing module
reaches), and an unreadable entry is rebuilt.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from ..files.cache import ArrayStore, cache_key, default_cache_dir


def mesh_fingerprint(mesh):
    digest = hashlib.sha256()
    for array in (mesh.vertices, mesh.faces, mesh.normals):
        a = np.ascontiguousarray(array)
        digest.update(str((a.dtype.str, a.shape)).encode())
        digest.update(a.data)
    return digest.hexdigest()


class FeatureCache:
    """``KEY-PART.arrays`` entries under ``folder`` (default: the cache folder's ``features/``)."""

    def __init__(self, folder: Any = None) -> None:
        self.arrays = ArrayStore(folder if folder is not None
                                 else default_cache_dir() / "features")
        self.folder = self.arrays.folder

    @property
    def hits(self):
        return self.arrays.hits

    @property
    def misses(self):
        return self.arrays.misses

    def key(self, mesh, parameters, code):
        """The entry of ``mesh`` for ``parameters``; ``code``: ``code_version`` of the
        computing module."""
        return cache_key({"mesh": mesh_fingerprint(mesh), "parameters": parameters,
                          "code": code})

    def load(self, key, part):
        return self.arrays.load(f"{key}-{part}")

    def store(self, key, part, arrays):
        return self.arrays.store(f"{key}-{part}", arrays)
