"""A starter scene for a segmentation: one structure per label, or groups when there are many.

Colours come from the label table or a palette of distinct hues; names that
say tumour, lesion, nodule or metastasis are focus (shaded), the rest context
(stippled); the camera looks from the front.  The text is a scene file that
``load_scene`` reads as written, with comments saying what to edit.
"""

import colorsys
import json
import os
import re
from fnmatch import fnmatchcase
from pathlib import Path

import numpy as np

from ..errors import InputError

FOCUS_WORDS = re.compile(r"tumou?r|lesion|nodule|metasta|cancer|carcinom", re.IGNORECASE)
MAX_STRUCTURES = 30
# Name parts that tell sides, levels or numbers apart, left out of a group's name.
SIDE_OR_NUMBER = re.compile(r"^(l|r|left|right|lh|rh|lt|rt|\d+|[ctls]\d+|[ivx]+)$",
                            re.IGNORECASE)
BONE_HU = 250.0


def palette(count):
    """``count`` distinct colours: hues a golden angle apart, mid saturation and value."""
    hues = (np.arange(count) * 0.618033988749895) % 1.0
    return [tuple(round(c, 3) for c in colorsys.hsv_to_rgb(h, 0.55, 0.9)) for h in hues]


def group_key(name):
    parts = [p for p in re.split(r"[_\-\s.]+", name) if p]
    kept = [p for p in parts if not SIDE_OR_NUMBER.match(p)]
    return (kept[0] if kept else parts[0] if parts else name).lower()


def _toml(text):
    return json.dumps(str(text), ensure_ascii=False)  # a JSON string is a TOML basic string


def _vec(color):
    return "[" + ", ".join(f"{c:.3g}" for c in color) + "]"


def _relative(path, base):
    if base is None:
        return Path(path).resolve().as_posix()
    try:
        return Path(os.path.relpath(Path(path).resolve(), Path(base).resolve())).as_posix()
    except ValueError:  # another drive
        return Path(path).resolve().as_posix()


def _present_ids(volume):
    if hasattr(volume, "present_ids"):
        return volume.present_ids()
    data = volume.data
    if not (np.issubdtype(data.dtype, np.integer) or data.dtype == bool):
        if not np.all(np.isfinite(data)) or np.any(data != np.round(data)):
            raise InputError("a segmentation holds whole label values; this file holds "
                             "fractional ones (an intensity image? give it with --ct)",
                             volume.source, "data")
    return [int(v) for v in np.unique(data) if v > 0]


def _groups(rows):
    """Rows (id, name, colour) into groups of names that differ only by side or number."""
    groups = {}
    for row in rows:
        groups.setdefault(group_key(row[1]), []).append(row)
    return groups


def _selection(members, all_names):
    """A label value for a group: a name pattern when one picks exactly these, else ids."""
    names = [m[1] for m in members]
    if len(members) == 1:
        return _toml(names[0]) if all_names.count(names[0]) == 1 else str(members[0][0])
    prefix = os.path.commonprefix(names)
    if prefix and not any(c in prefix for c in "*?["):
        pattern = prefix + "*"
        if sorted(n for n in all_names if fnmatchcase(n, pattern)) == sorted(names):
            return _toml(pattern)
    return "[" + ", ".join(str(m[0]) for m in members) + "]"


def _reaches(ct, base, level):
    from ..volumes.data_sets import resolve_source

    source = resolve_source(str(Path(ct).resolve()), ".", str(ct))
    source.check(str(ct))
    data = source.load().data
    return bool(np.nanmax(data) > level) and bool(np.nanmin(data) < level)


def starter_scene(segmentation, scene_path, ct=None, labels=None):
    """The text of a starter scene for ``segmentation`` (a file or folder), to be written at
    ``scene_path``; ``labels``: a label table file to use instead of the file's own.
    Returns (text, number of structures)."""
    from ..volumes.data_sets import resolve_source
    from .loader import _label_table

    base = None if scene_path is None else Path(scene_path).parent
    seg = Path(segmentation)
    source = resolve_source(str(seg.resolve()), base or ".", str(seg))
    source.check(str(seg))
    if labels is not None:
        source.labels = _label_table(str(Path(labels).resolve()), str(labels), Path("."))
    table = source.label_table()
    volume = source.load()
    present = _present_ids(volume)
    if not present:
        raise InputError("the segmentation holds no labelled voxels", seg, "data")
    colours = palette(len(present))
    rows = []
    for n, label_id in enumerate(present):
        info = table.get(label_id)
        name = info.name if info else f"label {label_id}"
        color = info.color if info and info.color else colours[n]
        rows.append((label_id, name, color))
    unnamed = [i for i in present if i not in table]
    all_names = [r[1] for r in rows]
    lines = [
        f"# Starter scene for {seg.name}, written by 'pystipple scene init'.",
        "# Edit freely: names, colours, roles (focus is shaded, context stippled), styles,",
        "# opacity; 'visible = false' hides a structure; see scenes/README.md for every key.",
        "# Label selections: an id, a name, a list (merged into one surface), a range \"1-90\",",
        "# a name pattern \"rib_*\", or \"<rest>\" (every label no other structure takes).",
        f"title = {_toml(seg.name)}",
        "",
        "[camera]",
        'view = "anterior"        # posterior, left, right, superior, inferior',
        "",
        "[volumes.seg]",
        f"source = {_toml(_relative(seg, base))}",
    ]
    if unnamed:
        lines.append(f"# {len(unnamed)} label value(s) had no name; name them below, or give a "
                     "table file: labels = \"table.txt\" (ITK-SNAP, FreeSurfer, Slicer, CSV, "
                     "'id name')")
    elif labels is not None:
        lines.append(f"labels = {_toml(_relative(labels, base))}")
    if ct is not None:
        lines += ["", "[volumes.ct]", f"source = {_toml(_relative(ct, base))}"]
    if unnamed:
        # The file's table lacks labels: the whole table is written here instead.
        lines += ["", "[volumes.seg.labels]"]
        lines += [f"{i} = {{ name = {_toml(name)}, color = {_vec(color)} }}"
                  for i, name, color in rows]
    lines.append("")
    grouped = len(rows) > MAX_STRUCTURES
    if grouped:
        lines.append(f"# {len(rows)} labels: structures merge the labels whose names differ "
                     "only by side or number.")
        units = list(_groups(rows).items())
    else:
        units = [(r[1], [r]) for r in rows]
    any_focus = any(FOCUS_WORDS.search(r[1]) for r in rows)
    used = set()
    for key, members in units:
        name = members[0][1] if len(members) == 1 else key
        unique, n = name, 2
        while unique in used:
            unique, n = f"{name} ({n})", n + 1
        used.add(unique)
        focus = any(FOCUS_WORDS.search(m[1]) for m in members)
        lines += ["[[structure]]", f"name = {_toml(unique)}", 'volume = "seg"',
                  f"label = {_selection(members, all_names)}",
                  f"role = {_toml('focus' if focus else 'context')}",
                  f"color = {_vec(members[0][2])}"]
        if not focus and any_focus:
            lines.append("opacity = 0.5             # see the focus inside; 1 = opaque")
        if not focus:
            lines.append('# style = "color-stipple"  # dots in the colour; or "shade"')
        lines.append("")
    if ct is not None and not _reaches(ct, base, BONE_HU):
        lines += ["# The CT has no voxel above the bone threshold: add a structure with a "
                  "threshold that fits it.", ""]
    elif ct is not None:
        lines += ["# Bone from the CT: the threshold is in the CT's units (Hounsfield).",
                  "[[structure]]", 'name = "bone (CT)"', 'volume = "ct"',
                  f"threshold = {BONE_HU:g}", "largest_component = true", 'role = "context"',
                  "visible = true", ""]
    lines.append("# Smoother surfaces: add filters = { smooth = \"taubin\", smooth_iterations = 20 }")
    return "\n".join(lines) + "\n", len(units) + (ct is not None)


def write_starter_scene(segmentation, output, ct=None, labels=None, force=False):
    """Write the starter scene to ``output`` (a .toml file) atomically; it is checked by
    loading it first.  Returns the number of structures."""
    from ..files.atomic import atomic_output, check_output_path
    from .loader import load_scene

    output = check_output_path(Path(output))
    if output.suffix.lower() != ".toml":
        raise InputError("a scene file's name ends in .toml", output)
    if output.exists() and not force:
        raise InputError("exists; pass --force to replace it", output)
    text, count = starter_scene(segmentation, output, ct=ct, labels=labels)
    with atomic_output(output) as tmp:
        tmp.write_text(text, encoding="utf-8")
        # the scene must load as written (from its own folder: relative paths)
        load_scene(tmp)
    return count


def is_segmentation(path):
    """True for what ``render`` turns into a default scene: a label file or a folder
    (``files.formats``: a segmentation format; a folder that holds none is reported
    when it is read)."""
    from ..files.formats import input_format

    path = Path(path)
    found = input_format(path)
    return path.is_dir() or (found is not None and found.kind == "segmentation")


def default_scene(segmentation, ct=None, labels=None):
    """The starter scene of ``segmentation``, loaded (absolute paths, nothing written
    beside the data); errors name the segmentation."""
    import tempfile

    from .loader import load_scene

    text, _ = starter_scene(segmentation, None, ct=ct, labels=labels)
    with tempfile.TemporaryDirectory(prefix="pystipple-scene-") as folder:
        path = Path(folder) / "scene.toml"
        path.write_text(text, encoding="utf-8")
        scene = load_scene(path)
    scene.path = Path(segmentation)
    return scene
