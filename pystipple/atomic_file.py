"""Write output files all-or-nothing: to a temporary name, then rename."""

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError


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
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
