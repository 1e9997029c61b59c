"""Write output files all-or-nothing: to a temporary name, then rename."""

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError


def check_output_path(path):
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
    os.close(fd)
    # mkstemp makes the file private (0600); give it the usual mode under the umask.
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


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
    os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private
    try:
        yield staging
        if path.exists():
            path.rmdir()
        staging.rename(path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
