"""Write output files all-or-nothing: to a temporary name, then rename."""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError

# The temporary files and folders being written now.  Signals are process-wide, so this
# record is too: a stop that cannot wait for the main thread to unwind (files.signals)
# removes what is left in it.
_unfinished: set[str] = set()
_unfinished_lock = threading.Lock()


def _begin(tmp):
    with _unfinished_lock:
        _unfinished.add(str(tmp))


def _end(tmp):
    with _unfinished_lock:
        _unfinished.discard(str(tmp))


def unfinished_outputs():
    """The temporary files and folders of the outputs being written now."""
    with _unfinished_lock:
        return sorted(_unfinished)


def remove_unfinished_outputs():
    """Remove every temporary output still being written (a hard stop's cleanup)."""
    for tmp in unfinished_outputs():
        if os.path.isdir(tmp) and not os.path.islink(tmp):
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        _end(tmp)


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """Fail early, naming the path, when an output file cannot be written there."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.exists():
        raise InputError(f"folder {str(folder)!r} does not exist", path)
    if not folder.is_dir():
        raise InputError(f"{str(folder)!r} is not a folder", path)
    if not os.access(folder, os.W_OK):
        raise InputError(f"folder {str(folder)!r} is not writable", path)
    if path.is_dir():
        raise InputError("is a folder, not a file name", path)
    return path


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; it becomes ``path`` only on success."""
    path = check_output_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent or ".")
    _begin(tmp)
    try:
        os.close(fd)
        # mkstemp makes the file private (0600); give it the usual mode under the umask.
        os.chmod(tmp, 0o666 & ~_umask())
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    finally:
        _end(tmp)


def _umask():
    umask = os.umask(0)
    os.umask(umask)
    return umask


@contextmanager
def atomic_folder(path):
    """Yield a new temporary folder beside ``path``; it becomes ``path`` only on success.

    An existing ``path`` must be an empty folder (it is replaced).
    """
    path = Path(path)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    _begin(staging)
    try:
        os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private
        yield staging
        if path.exists():
            path.rmdir()
        staging.rename(path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        _end(staging)
