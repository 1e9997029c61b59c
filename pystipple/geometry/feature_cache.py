"""On-disk cache of what feature lines precompute per mesh (edges, smoothed normals, contour
culling groups, curvature tensors), keyed by a hash of the mesh and the code.

Entries live in ``files.cache``: written atomically, a key covers every
input (the mesh's arrays, the smoothing parameters, the source of the
modules that compute them), and an unreadable entry is rebuilt.
"""

import hashlib
from pathlib import Path

import numpy as np

from ..files.cache import ArrayStore, cache_key, default_cache_dir, file_fingerprint

_MODULES = ("edges.py", "curvature.py", "feature_lines.py", "mesh.py")


def mesh_fingerprint(mesh):
    digest = hashlib.sha256()
    for array in (mesh.vertices, mesh.faces, mesh.normals):
        a = np.ascontiguousarray(array)
        digest.update(str((a.dtype.str, a.shape)).encode())
        digest.update(a.data)
    return digest.hexdigest()


def code_fingerprint():
    folder = Path(__file__).resolve().parent
    return [file_fingerprint(folder / name) for name in _MODULES]


class FeatureCache:
    """``KEY-PART.arrays`` entries under ``folder`` (default: the cache folder's ``features/``)."""

    def __init__(self, folder=None):
        self.arrays = ArrayStore(folder if folder is not None
                                 else default_cache_dir() / "features")
        self.folder = self.arrays.folder

    @property
    def hits(self):
        return self.arrays.hits

    @property
    def misses(self):
        return self.arrays.misses

    def key(self, mesh, parameters):
        return cache_key({"mesh": mesh_fingerprint(mesh), "parameters": parameters,
                          "code": code_fingerprint()})

    def load(self, key, part):
        return self.arrays.load(f"{key}-{part}")

    def store(self, key, part, arrays):
        return self.arrays.store(f"{key}-{part}", arrays)
