"""The on-disk cache: where it lives, keys that cover every input, and entries of NumPy arrays.

Every layer that keeps results (surfaces, feature-line and tone precomputation)
stores them here.  A key is a hash of a JSON description of everything the
result depends on, so a stale entry is never returned; entries are written
atomically, and one that cannot be read counts as missing and is rebuilt.
Several processes may share a folder: ``locked`` holds an advisory lock
that goes with its holder, even one killed mid-write.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import mmap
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


_MAGIC = b"PYSTIPPLE-ARRAYS1\n"
_ALIGN = 64  # each array starts on a cache line


def write_arrays(fh, arrays: Mapping[str, np.ndarray]) -> None:
    """Named arrays as one file: a magic line, the header's length, a JSON header (name ->
    dtype, shape, offset from the data's start), then each array's bytes, aligned."""
    entries, parts, offset = {}, [], 0
    for name, array in arrays.items():
        a = np.asarray(array)
        if not a.flags.c_contiguous:
            a = a.copy(order="C")  # (np.ascontiguousarray would make a 0-d array 1-d)
        if a.dtype.hasobject:
            raise TypeError(f"{name}: object arrays cannot be kept")
        offset = -(-offset // _ALIGN) * _ALIGN
        entries[str(name)] = [a.dtype.str, list(a.shape), offset]
        parts.append((offset, a))
        offset += a.nbytes
    header = json.dumps(entries).encode("utf-8")
    head = _MAGIC + len(header).to_bytes(8, "little") + header
    start = -(-len(head) // _ALIGN) * _ALIGN
    fh.write(head + bytes(start - len(head)))
    at = 0
    for offset, a in parts:
        fh.write(bytes(offset - at))
        if a.size:
            fh.write(a.data)
        at = offset + a.nbytes


def read_arrays(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The arrays ``write_arrays`` wrote, mapped from the file, not read: pages come in as
    they are used, and what is never used costs nothing.  The mapping is private, so the
    arrays may be written to without touching the file (entries are replaced by rename,
    never rewritten in place, so the mapping stays whole).  Raises ValueError on a file
    of another kind or cut short."""
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size < len(_MAGIC) + 8:
            raise ValueError("too short")
        data = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_COPY)
    if data[:len(_MAGIC)] != _MAGIC:
        raise ValueError("not an arrays file")
    length = int.from_bytes(data[len(_MAGIC):len(_MAGIC) + 8], "little")
    head = len(_MAGIC) + 8 + length
    if head > size:
        raise ValueError("cut short")
    entries = json.loads(bytes(data[len(_MAGIC) + 8:head]).decode("utf-8"))
    start = -(-head // _ALIGN) * _ALIGN
    out = {}
    for name, (dtype, shape, offset) in entries.items():
        dt = np.dtype(dtype)
        if dt.hasobject:
            raise ValueError("object array")
        count = int(np.prod(shape, dtype=np.int64))
        begin = start + int(offset)
        if offset < 0 or min(shape, default=0) < 0 or begin + count * dt.itemsize > size:
            raise ValueError("cut short")
        shape = tuple(int(n) for n in shape)
        out[name] = (np.frombuffer(data, dtype=dt, count=count, offset=begin).reshape(shape)
                     if count else np.zeros(shape, dtype=dt))
    return out


class ArrayStore:
    """Named groups of arrays, stored as ``FOLDER/NAME.arrays`` (``write_arrays``: read
    back mapped, not copied); counts hits and misses."""

    SUFFIX = ".arrays"

    def __init__(self, folder: str | os.PathLike | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_cache_dir()
        self.hits = 0
        self.misses = 0

    def path(self, name: str) -> Path:
        return self.folder / f"{name}{self.SUFFIX}"

    def load(self, name: str, count: bool = True) -> dict[str, np.ndarray] | None:
        """The stored arrays, or None (missing, truncated or foreign file)."""
        try:
            arrays = read_arrays(self.path(name))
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
                write_arrays(fh, arrays)
        return path

    @contextmanager
    def locked(self, name: str) -> Iterator[None]:
        """Hold ``NAME.lock`` exclusively (fcntl.flock; released by the OS if the holder dies)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        with open(self.folder / f"{name}.lock", "a+b") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)
