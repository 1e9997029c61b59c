"""On-disk cache of what feature lines precompute per mesh (edges, smoothed normals, contour
culling groups, curvature tensors), keyed by a hash of the mesh and the code.

Like ``surfaces.cache``: entries are written atomically, a key covers every
input (the mesh's arrays, the smoothing parameters, the source of the
modules that compute them), and an unreadable entry is rebuilt.
"""

import hashlib
from pathlib import Path

import numpy as np

from ..atomic_file import atomic_output
from ..surfaces.cache import cache_key, default_cache_dir, file_fingerprint

_MODULES = ("edges.py", "curvature.py", "feature_lines.py")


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
    """``KEY-PART.npz`` files under ``folder`` (default: the surface cache's ``features/``)."""

    def __init__(self, folder=None):
        self.folder = Path(folder) if folder is not None else default_cache_dir() / "features"
        self.hits = 0
        self.misses = 0

    def key(self, mesh, parameters):
        return cache_key({"mesh": mesh_fingerprint(mesh), "parameters": parameters,
                          "code": code_fingerprint()})

    def load(self, key, part):
        try:
            with np.load(self.folder / f"{key}-{part}.npz", allow_pickle=False) as stored:
                arrays = {name: stored[name] for name in stored.files}
        except Exception:  # missing, truncated or foreign: rebuild it
            self.misses += 1
            return None
        self.hits += 1
        return arrays

    def store(self, key, part, arrays):
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / f"{key}-{part}.npz"
        with atomic_output(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
        return path
