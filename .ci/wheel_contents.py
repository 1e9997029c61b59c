"""Check that a wheel holds every package, module and data file of the source tree.

usage: python .ci/wheel_contents.py WHEEL [SOURCE_ROOT]

The source side is found, not listed: every file under pystipple/ (links followed,
as the build follows pystipple/glsl120 and pystipple/examples), less byte code.  The
wheel side is its RECORD.  A file the tree has and the wheel lacks fails the check,
with the package_data pattern (setup.cfg) it would need when none matches it.
"""

import configparser
import fnmatch
import os
import sys
import zipfile
from pathlib import Path

SKIP_DIRS = {"__pycache__"}
SKIP_SUFFIXES = (".pyc", ".pyo")


def source_files(root):
    """Paths (relative to ``root``, with /) of every file of the package tree."""
    found = set()
    for folder, dirs, files in os.walk(root / "pystipple", followlinks=True):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.endswith(".egg-info"))
        for name in files:
            if not name.endswith(SKIP_SUFFIXES):
                found.add((Path(folder) / name).relative_to(root).as_posix())
    return found


def packages(files):
    return {str(Path(f).parent).replace("/", ".") for f in files if f.endswith("/__init__.py")}


def data_patterns(root):
    config = configparser.ConfigParser()
    config.read(root / "setup.cfg")
    return [p.strip() for p in config["options.package_data"].get("*", "").splitlines()
            if p.strip()]


def matches(path, patterns):
    name = path.rsplit("/", 1)[-1]
    return any(fnmatch.fnmatch(name, p.split("/")[-1]) for p in patterns)


def wheel_files(wheel):
    with zipfile.ZipFile(wheel) as archive:
        record = next(n for n in archive.namelist() if n.endswith(".dist-info/RECORD"))
        lines = archive.read(record).decode().splitlines()
    return {line.rsplit(",", 2)[0] for line in lines if line.strip()}


def main(argv):
    wheel = Path(argv[0])
    root = Path(argv[1] if len(argv) > 1 else Path(__file__).resolve().parent.parent)
    tree, shipped = source_files(root), wheel_files(wheel)
    patterns = data_patterns(root)
    missing = sorted(tree - shipped)
    lost_packages = sorted(packages(tree) - packages(shipped))
    for name in lost_packages:
        print(f"{wheel.name}: package {name} is missing", file=sys.stderr)
    for path in missing:
        why = "" if path.endswith(".py") or matches(path, patterns) else (
            " (no package_data pattern in setup.cfg matches it)")
        print(f"{wheel.name}: {path} is missing{why}", file=sys.stderr)
    if missing or lost_packages:
        return 1
    data = [f for f in tree if not f.endswith(".py")]
    print(f"{wheel.name}: all {len(packages(tree))} packages, {len(tree) - len(data)} modules "
          f"and {len(data)} data files of the source tree are in the wheel")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
