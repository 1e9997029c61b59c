"""The on-disk cache: where it lives, keys that cover every input, and entries of NumPy arrays.

Every layer that keeps results (surfaces, feature-line and tone precomputation)
stores them here.  A key is a hash of a JSON description of everything the
result depends on, so a stale entry is never returned; entries are written
atomically, and one that cannot be read counts as missing and is rebuilt.
Several processes may share a folder: ``locked`` holds an advisory lock
that goes with its holder, even one killed mid-write.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PystippleError
from .atomic import atomic_output

# Bump when a computation changes what it produces for the same inputs.
CACHE_FORMAT = 1


def default_cache_dir() -> Path:
    """``$PYSTIPPLE_CACHE``, else ``$XDG_CACHE_HOME/pystipple``, else ``~/.cache/pystipple``."""
    if os.environ.get("PYSTIPPLE_CACHE"):
        return Path(os.environ["PYSTIPPLE_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "pystipple"


def file_fingerprint(path: str | os.PathLike, folder: str | os.PathLike | None = None) -> str:
    """SHA-256 of a file's content.

    The digest is kept in the cache folder (``folder``, default
    ``default_cache_dir()``) with the file's size, times, inode and device,
    so an unchanged file is not read again; any change to the file changes
    one of those and it is hashed afresh.
    """
    path = Path(path).resolve()
    stat = path.stat()
    stamp = [stat.st_size, stat.st_mtime_ns, stat.st_ctime_ns, stat.st_ino, stat.st_dev]
    name = hashlib.sha256(str(path).encode("utf-8", "surrogateescape")).hexdigest()[:32]
    record = Path(folder if folder is not None else default_cache_dir()) / "fingerprints" / \
        f"{name}.json"
    try:
        kept = json.loads(record.read_text(encoding="utf-8"))
        if kept["path"] == str(path) and kept["stamp"] == stamp:
            return str(kept["sha256"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    value = digest.hexdigest()
    try:
        record.parent.mkdir(parents=True, exist_ok=True)
        with atomic_output(record) as tmp:
            tmp.write_text(json.dumps({"path": str(path), "stamp": stamp, "sha256": value}),
                           encoding="utf-8")
    except (OSError, PystippleError):  # a read-only cache: hash again next time
        pass
    return value


def cache_key(parts: Any) -> str:
    """Hex key of a JSON-serialisable description of a result's inputs."""
    text = json.dumps({"format": CACHE_FORMAT, "parts": parts}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


class ArrayStore:
    """Named groups of arrays, stored as ``FOLDER/NAME.npz``; counts hits and misses."""

    def __init__(self, folder: str | os.PathLike | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_cache_dir()
        self.hits = 0
        self.misses = 0

    def path(self, name: str) -> Path:
        return self.folder / f"{name}.npz"

    def load(self, name: str, count: bool = True) -> dict[str, np.ndarray] | None:
        """The stored arrays, or None (missing, truncated or foreign file)."""
        try:
            with np.load(self.path(name), allow_pickle=False) as stored:
                arrays = {key: stored[key] for key in stored.files}
        except Exception:
            if count:
                self.misses += 1
            return None
        if count:
            self.hits += 1
        return arrays

    def store(self, name: str, arrays: Mapping[str, np.ndarray]) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.path(name)
        with atomic_output(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
        return path

    @contextmanager
    def locked(self, name: str) -> Iterator[None]:
        """Hold ``NAME.lock`` exclusively (fcntl.flock; released by the OS if the holder dies)."""
        import fcntl

        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.folder / f"{name}.lock", "a+b") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)
