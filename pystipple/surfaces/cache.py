"""On-disk cache of built surfaces, keyed by a hash of their inputs and parameters.

A key covers everything a surface depends on (the source file's content,
the label or threshold, every filter parameter and the cache format), so a
stale entry is never returned; entries are written atomically, and an entry
that cannot be read is treated as missing and rebuilt.

Several processes may share one folder (batch workers): ``get_or_build``
holds an advisory lock file per key while it builds, so two workers never
build the same surface at once; the lock goes with its holder, even one
killed mid-write, and the rename means a reader sees a whole entry or none.
"""

import hashlib
import json
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..atomic_file import atomic_output
from ..geometry.mesh import Mesh

# Bump when extraction or filters change what they produce for the same inputs.
CACHE_FORMAT = 1
_fingerprints = {}


def default_cache_dir():
    """``$PYSTIPPLE_CACHE``, else ``$XDG_CACHE_HOME/pystipple``, else ``~/.cache/pystipple``."""
    if os.environ.get("PYSTIPPLE_CACHE"):
        return Path(os.environ["PYSTIPPLE_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "pystipple"


def file_fingerprint(path):
    """SHA-256 of a file's content (remembered per size and modification time)."""
    path = Path(path).resolve()
    stat = path.stat()
    memo = (str(path), stat.st_size, stat.st_mtime_ns)
    if memo not in _fingerprints:
        digest = hashlib.sha256()
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                digest.update(block)
        _fingerprints[memo] = digest.hexdigest()
    return _fingerprints[memo]


def cache_key(parts):
    """Hex key of a JSON-serialisable description of a surface's inputs."""
    text = json.dumps({"format": CACHE_FORMAT, "parts": parts}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


class SurfaceCache:
    """Meshes stored as ``KEY.npz`` files in ``folder``; counts hits and misses."""

    def __init__(self, folder=None):
        self.folder = Path(folder) if folder is not None else default_cache_dir()
        self.hits = 0
        self.misses = 0

    def path(self, key):
        return self.folder / f"{key}.npz"

    def load(self, key, name="mesh", source=None):
        path = self.path(key)
        try:
            with np.load(path, allow_pickle=False) as stored:
                mesh = Mesh(stored["vertices"], stored["faces"], stored["normals"],
                            name=name, source=source)
        except Exception:  # missing, truncated or foreign file: rebuild it
            self.misses += 1
            return None
        self.hits += 1
        return mesh

    def store(self, key, mesh):
        self.folder.mkdir(parents=True, exist_ok=True)
        with atomic_output(self.path(key)) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, vertices=mesh.vertices, faces=mesh.faces, normals=mesh.normals)
        return self.path(key)

    @contextmanager
    def locked(self, key):
        """Hold ``KEY.lock`` exclusively (fcntl.flock; released by the OS if the holder dies)."""
        import fcntl

        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.folder / f"{key}.lock", "a+b") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def get_or_build(self, key, build, name="mesh", source=None):
        """``(mesh, hit)``: the stored entry, else ``build()`` stored under the key's lock.

        A process that waited for another's build finds its entry on the
        second look and counts a hit.
        """
        mesh = self._load_quietly(key, name, source)
        if mesh is not None:
            self.hits += 1
            return mesh, True
        with self.locked(key):
            mesh = self._load_quietly(key, name, source)
            if mesh is not None:
                self.hits += 1
                return mesh, True
            self.misses += 1
            mesh = build()
            self.store(key, mesh)
        return mesh, False

    def peek(self, key, name="mesh", source=None):
        """The stored entry or None, counted as a hit only when found (a miss is
        counted by the ``get_or_build`` that follows)."""
        mesh = self._load_quietly(key, name, source)
        if mesh is not None:
            self.hits += 1
        return mesh

    def _load_quietly(self, key, name, source):
        hits, misses = self.hits, self.misses
        mesh = self.load(key, name=name, source=source)
        self.hits, self.misses = hits, misses
        return mesh
