"""A starter scene for a segmentation: what the project can draw, as a scene file to edit.

Every structure is outlined (silhouettes) and takes tone from its shape.  The focus
(names that say tumour, lesion, nodule, cyst, ...; or the label table's role) is shaded
in colour; the context is drawn in its body system's style (``anatomy``): organs as dots
on their colour, vessels in red and blue, bones lightly stippled, muscles and the body
faint.  Colours come from the label table, else the usual illustration colours, else a
palette of distinct hues.  Past ``MAX_STRUCTURES`` labels, structures are groups:
TotalSegmentator's own parts (vertebrae, rib cage, other bones, arteries, veins,
muscles), and names that differ only by side or number (``kidney_left``,
``kidney_right``).  The camera looks from the front with the whole segmentation filling
the frame.  The text is a scene file that ``load_scene`` reads as written, with
comments saying what to edit.
"""

from __future__ import annotations

import colorsys
import math
import os
import re
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fnmatch import fnmatchcase
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..render.camera import DEFAULT_VIEW, VIEWS, Camera
from ..volumes.label_census import label_bounds, label_census, labels_in_front
from .anatomy import FOCUS, SYSTEMS, anatomy, usual_color
from .model import CameraSettings
from .writer import toml_string

if TYPE_CHECKING:
    from ..volumes.labels import LabelInfo
    from .model import Scene

Color = tuple[float, ...]
PathArg = str | os.PathLike[str]

FOCUS_WORDS = FOCUS  # the names that make a structure the focus
MAX_STRUCTURES = 30
# Name parts that tell sides, levels or numbers apart, left out of a group's name.
SIDE_OR_NUMBER = re.compile(r"^(l|r|left|right|lh|rh|lt|rt|\d+|[ctls]\d+|[ivx]+)$",
                            re.IGNORECASE)
BONE_HU = 250.0
SKIN_HU = -300.0         # air below, soft tissue above: the body's outer surface
SYSTEM_SKIN_COLOR = (0.92, 0.78, 0.68)
FRAME_MARGIN = 0.05      # of the half-height left free around the segmentation
SEE_THROUGH = 0.5        # a context organ's opacity when a focus structure lies inside
FOCUS_COLORS = ((0.95, 0.8, 0.15), (0.9, 0.2, 0.6), (0.2, 0.75, 0.35), (0.95, 0.5, 0.1))
SMOOTHING = {"smooth": "taubin", "smooth_iterations": 10}
# Taubin smoothing shrinks structures one or two voxels thin past the volume check
# (a 2-voxel cube loses more than half its volume): a structure is smoothed only where at
# least this share of its voxels have all six neighbours in it.
MIN_INTERIOR = 0.02


@dataclass(frozen=True)
class Look:
    """How a body system is drawn by default: the scene keys its structures get."""

    style: str
    opacity: float = 1.0
    dot_opacity: float = 1.0
    line_width: float = 1.5
    line_color: Color = (0.0, 0.0, 0.0)
    tone: dict[str, float] = field(default_factory=dict)
    ambient: float = 0.0  # light every part gets: fewer dots, a lighter stipple


LOOKS = {
    "focus": Look("shade", line_width=2.0, tone={"ao": 0.6, "curvature": 0.4}),
    "organ": Look("color-stipple", tone={"ao": 0.4, "depth": 0.4}),
    "artery": Look("color-stipple", tone={"depth": 0.3}),
    "vein": Look("color-stipple", tone={"depth": 0.3}),
    "vessel": Look("color-stipple", tone={"depth": 0.3}),
    "bone": Look("stipple", ambient=0.3, line_color=(0.2, 0.2, 0.2),
                 tone={"ao": 0.5, "depth": 0.4}),
    "muscle": Look("color-stipple", opacity=0.35, dot_opacity=0.5, line_width=1.0,
                   line_color=(0.45, 0.3, 0.28), tone={"depth": 0.5}),
    "body": Look("color-stipple", opacity=0.15, dot_opacity=0.3, line_width=1.0,
                 line_color=(0.5, 0.5, 0.5), tone={"depth": 0.5}),
}
SECTIONS = {
    "focus": "focus: shaded in colour, outlined even behind see-through context",
    "organ": "organs: dots on their colour",
    "artery": "arteries", "vein": "veins", "vessel": "vessels",
    "bone": "bones: a light stipple (style = \"color-stipple\" puts the dots on ivory)",
    "muscle": "muscles: faint, see-through",
    "body": "body surface: a faint see-through hull",
}
LEGEND = """\
# Each structure: role (focus or context); style ("shade"; "stipple": black dots on white;
# "color-stipple": dots on the colour); color; opacity (1 = opaque); dot_opacity (the
# dots' ink); lines (outlines: width in px, color; lines = false for none); tone (tone
# from shape, weights 0-1: ao darkens folds, curvature concave parts, depth fades what
# lies behind; tone = false for none); filters (smooth = "none" keeps the voxel steps and
# builds faster); visible = false hides a structure."""


def palette(count: int) -> list[Color]:
    """``count`` distinct colours: hues a golden angle apart, mid saturation and value."""
    hues = (np.arange(count) * 0.618033988749895) % 1.0
    return [tuple(round(c, 3) for c in colorsys.hsv_to_rgb(h, 0.55, 0.9)) for h in hues]


def group_key(name: str) -> str:
    parts = [p for p in re.split(r"[_\-\s.]+", name) if p]
    kept = [p for p in parts if not SIDE_OR_NUMBER.match(p)]
    return (kept[0] if kept else parts[0] if parts else name).lower()


def _toml(text: object) -> str:
    return toml_string(str(text))


def _vec(color: Iterable[float]) -> str:
    return "[" + ", ".join(f"{c:.3g}" for c in color) + "]"


def _number(value: float) -> str:
    return f"{value:.3g}"


def _relative(path: PathArg, base: PathArg | None) -> str:
    if base is None:
        return Path(path).resolve().as_posix()
    try:
        return Path(os.path.relpath(Path(path).resolve(), Path(base).resolve())).as_posix()
    except ValueError:  # another drive
        return Path(path).resolve().as_posix()


def fitting_zoom(bounds: npt.ArrayLike, view: str = DEFAULT_VIEW,
                 margin: float = FRAME_MARGIN) -> float:
    """The scene's ``zoom`` that makes ``bounds`` fill a square frame seen from ``view``
    (after the scene's camera fits their bounding sphere), rounded down to 0.01."""
    camera = Camera(view_angle=CameraSettings.view_angle)
    camera.look_from(view)
    camera.reset(bounds)
    return max(1.0, math.floor(100.0 * camera.fit_zoom(bounds, 1.0, margin)) / 100.0)


@dataclass
class _Row:
    label: int
    name: str
    color: Color
    system: str
    group: str | None = None


def _rows(present: Iterable[int], table: Mapping[int, LabelInfo]) -> list[_Row]:
    found: list[tuple[int, str, Color | None, str, str | None]] = []  # colour None: a hue
    for label_id in present:
        info = table.get(label_id)
        name = info.name if info else f"label {label_id}"
        kind = anatomy(name)
        if info is not None and info.meaning and kind.system == "organ":
            kind = anatomy(info.meaning)  # "Segment 3" of type "Neoplasm": the focus
        system = kind.system
        if info is not None and info.system in LOOKS:
            system = info.system
        if info is not None and info.role == "focus":
            system = "focus"
        elif info is not None and info.role == "context" and system == "focus":
            system = "organ"
        color = info.color if info and info.color else usual_color(name, system)
        if color is None and system == "focus":
            color = FOCUS_COLORS[sum(f[3] == "focus" for f in found) % len(FOCUS_COLORS)]
        found.append((label_id, name, color, system,
                      kind.group if system == kind.system else None))
    hues = iter(palette(sum(f[2] is None for f in found)))
    return [_Row(label_id, name, next(hues) if color is None else color, system, group)
            for label_id, name, color, system, group in found]


def _units(rows: list[_Row], grouped: bool) -> list[tuple[str, list[_Row]]]:
    """(name, members) per structure, in the order of SYSTEMS."""
    if not grouped:
        units = [(r.name, [r]) for r in rows]
    else:
        groups: dict[tuple[str, str], list[_Row]] = {}
        for r in rows:
            which = (r.system, r.group) if r.group else (r.system, group_key(r.name))
            groups.setdefault(which, []).append(r)
        units = []
        for (system, key), members in groups.items():
            if members[0].group:
                name = members[0].group
            elif len(members) == 1:
                name = members[0].name
            else:
                prefix = os.path.commonprefix([m.name for m in members]).strip("_-. ")
                name = prefix if len(prefix) >= len(key) else key
            units.append((name, members))
    return sorted(units, key=lambda u: SYSTEMS.index(u[1][0].system))


def _selection(members: list[_Row], all_names: Sequence[str]) -> str:
    """A label value for a group: names and name patterns where they pick exactly these
    labels, else ids."""
    items: list[str] = []
    clusters: dict[str, list[_Row]] = {}
    for m in members:
        clusters.setdefault(group_key(m.name), []).append(m)
    for cluster in clusters.values():
        names = [m.name for m in cluster]
        if len(cluster) == 1:
            items.append(_toml(names[0]) if all_names.count(names[0]) == 1
                         else str(cluster[0].label))
            continue
        prefix = os.path.commonprefix(names)
        # "gluteus_*" rather than "gluteus_m*" where both pick the same labels
        cut = max(prefix.rfind(c) for c in "_- .") + 1
        for stem in dict.fromkeys((prefix[:cut], prefix)):
            pattern = stem + "*"
            if stem and not any(c in stem for c in "*?[") and \
                    sorted(n for n in all_names if fnmatchcase(n, pattern)) == sorted(names):
                items.append(_toml(pattern))
                break
        else:
            items.extend(str(m.label) for m in cluster)
    return items[0] if len(items) == 1 else "[" + ", ".join(items) + "]"


def _structure_lines(name: str, system: str, color: Iterable[float], selection: str | None,
                     see_through: bool, volume: str = "seg", threshold: float | None = None,
                     smooth: bool = True) -> list[str]:
    """The ``[[structure]]`` table of one structure in its system's look."""
    look = LOOKS[system]
    lines = ["[[structure]]", f"name = {_toml(name)}", f"volume = {_toml(volume)}"]
    lines.append(f"threshold = {threshold:g}" if threshold is not None
                 else f"label = {selection}")
    if threshold is not None:
        lines.append("largest_component = true")
    lines += [f"role = {_toml('focus' if system == 'focus' else 'context')}",
              f"style = {_toml(look.style)}"]
    lines.append(f"color = {_vec(color)}")   # used by shade and color-stipple
    if see_through and look.opacity > SEE_THROUGH:
        lines.append(f"opacity = {_number(SEE_THROUGH)}           # shows the focus; 1 = opaque")
    elif look.opacity < 1.0:
        lines.append(f"opacity = {_number(look.opacity)}")
    if look.dot_opacity < 1.0:
        lines.append(f"dot_opacity = {_number(look.dot_opacity)}")
    if look.ambient > 0.0:
        lines.append(f"material = {{ ambient = {_number(look.ambient)} }}   # more: fewer dots")
    line_color = "" if not any(look.line_color) else f", color = {_vec(look.line_color)}"
    lines.append(f"lines = {{ silhouette = true, width = {_number(look.line_width)}"
                 f"{line_color} }}")
    lines.append("tone = { " + ", ".join(f"{k} = {_number(v)}" for k, v in look.tone.items())
                 + " }")
    if smooth:
        lines.append("filters = { " + ", ".join(f"{k} = {_toml(v) if isinstance(v, str) else v}"
                                                for k, v in SMOOTHING.items()) + " }")
    else:
        lines.append('filters = { smooth = "none" }   # too thin to smooth')
    return lines + [""]


def _reaches(ct: PathArg, base: Path | None, level: float) -> bool:
    from ..volumes.data_sets import resolve_source

    source = resolve_source(str(Path(ct).resolve()), Path("."), str(ct))
    source.check(str(ct))
    data = source.load().data
    return bool(np.nanmax(data) > level) and bool(np.nanmin(data) < level)


def starter_scene(segmentation: PathArg, scene_path: PathArg | None, ct: PathArg | None = None,
                  labels: PathArg | None = None, spacing: Sequence[float] | None = None,
                  series: str | None = None) -> tuple[str, int]:
    """The text of a starter scene for ``segmentation`` (a file or folder), to be written at
    ``scene_path``; ``labels``: a label table file to use instead of the file's own;
    ``spacing`` (mm) for a file that stores none; ``series``: the object of a DICOM study
    folder to draw.  Returns (text, number of structures)."""
    from ..volumes.data_sets import resolve_source
    from .loader import _label_table

    base = None if scene_path is None else Path(scene_path).parent
    seg = Path(segmentation)
    source = resolve_source(str(seg.resolve()), Path(base or "."), str(seg))
    if spacing is not None:
        source.spacing = tuple(float(s) for s in spacing)
    source.series = series
    source.check(str(seg))
    if labels is not None:
        source.labels = _label_table(str(Path(labels).resolve()), str(labels), Path("."))
    table = source.label_table()
    volume = source.load()
    census = label_census(volume)
    present = census.present
    if not present:
        raise InputError("the segmentation holds no labelled voxels", seg, "data")
    rows = _rows(present, table)
    unnamed = [i for i in present if i not in table]
    all_names = [r.name for r in rows]
    zoom = fitting_zoom(census.bounds)
    lines = [
        f"# Starter scene for {seg.name}, written by 'pystipple scene init'.",
        "# Edit freely; see scenes/README.md for every key.",
        "# Label selections: an id, a name, a list (merged into one surface), a range \"1-90\",",
        "# a name pattern \"rib_*\", or \"<rest>\" (every label no other structure takes).",
        LEGEND,
        f"title = {_toml(seg.name)}",
        "",
        "[camera]",
        f"view = {_toml(DEFAULT_VIEW)}        # posterior, left, right, superior, inferior",
        f"zoom = {zoom:.2f}              # the segmentation fills the frame from the front; "
        "1 fits any view",
        "",
        "[volumes.seg]",
        f"source = {_toml(_relative(seg, base))}",
    ]
    if source.spacing is not None:
        lines.append(f"spacing = {_vec(source.spacing)}")
    if series is not None:
        lines.append(f"series = {_toml(series)}")
    if unnamed:
        lines.append(f"# {len(unnamed)} label value(s) had no name; name them below, or give a "
                     "table file: labels = \"table.txt\" (ITK-SNAP, FreeSurfer, Slicer, CSV, "
                     "'id name')")
    elif labels is not None:
        lines.append(f"labels = {_toml(_relative(labels, base))}")
    if ct is not None:
        lines += ["", "[volumes.ct]", f"source = {_toml(_relative(ct, base))}"]
    # a DICOM study's CT gives the skin as context where no ROI is the body (EXTERNAL)
    study_ct = None if ct is not None or any(r.system == "body" for r in rows) else \
        _study_ct(seg)
    if study_ct is not None:
        lines += ["", "[volumes.ct]", f"source = {_toml(_relative(study_ct[0], base))}",
                  f"series = {_toml(study_ct[1])}"]
    if unnamed:
        # The file's table lacks labels: the whole table is written here instead.
        lines += ["", "[volumes.seg.labels]"]
        lines += [f"{r.label} = {{ name = {_toml(r.name)}, color = {_vec(r.color)} }}"
                  for r in rows]
    lines.append("")
    grouped = len(rows) > MAX_STRUCTURES
    if grouped:
        lines.append(f"# {len(rows)} labels in groups: vertebrae, rib cage, other bones, "
                     "arteries, veins and muscles each")
        lines.append("# as one structure, other names with those that differ only by side "
                     "or number.")
        lines.append("")
    units = _units(rows, grouped)
    # organs between the viewer and a focus structure are see-through
    hiding, direction = set(), VIEWS[DEFAULT_VIEW][0]
    focus_boxes = {}
    for name, members in units:
        if members[0].system == "focus":
            box = label_bounds(volume, [m.label for m in members])
            focus_boxes[name] = np.asarray(box)
            hiding |= labels_in_front(volume, box, direction)
    # a focus around another (a PTV around its CTV and GTV, as planning systems nest
    # targets) is see-through, so that the inner one shows
    around = {a for a, outer in focus_boxes.items() for b, inner in focus_boxes.items()
              if a != b and np.all(outer[0] <= inner[0]) and np.all(inner[1] <= outer[1])
              and not np.array_equal(outer, inner)}
    used, section = set(), None
    for name, members in units:
        unique, n = name, 2
        while unique in used:
            unique, n = f"{name} ({n})", n + 1
        used.add(unique)
        system = members[0].system
        if system != section:
            lines.append(f"# -- {SECTIONS[system]}")
            section = system
        see_through = (system == "organ" and any(m.label in hiding for m in members)) or \
            name in around
        lines += _structure_lines(unique, system, members[0].color,
                                  _selection(members, all_names), see_through,
                                  smooth=census.thick([m.label for m in members],
                                                      MIN_INTERIOR))
    if ct is not None and not _reaches(ct, base, BONE_HU):
        lines += ["# The CT has no voxel above the bone threshold: add a structure with a "
                  "threshold that fits it.", ""]
    elif ct is not None:
        lines += ["# -- bone from the CT: the threshold is in the CT's units (Hounsfield)"]
        lines += _structure_lines("bone (CT)", "bone", (0.93, 0.9, 0.8), None, False,
                                  volume="ct", threshold=BONE_HU)
    if study_ct is not None:
        lines += ["# -- skin from the study's CT: the threshold is in Hounsfield units"]
        lines += _structure_lines("skin (CT)", "body", SYSTEM_SKIN_COLOR, None, False,
                                  volume="ct", threshold=SKIN_HU)
    return "\n".join(lines) + "\n", len(units) + (ct is not None) + (study_ct is not None)


def _study_ct(seg: Path) -> tuple[Path, str] | None:
    """(folder, UID) of the CT series beside a DICOM RTSTRUCT or SEG, or None."""
    from ..files.formats import input_format

    fmt = input_format(seg, ("segmentation",))
    if fmt is None or not fmt.function.startswith("pystipple.volumes.dicom_"):
        return None
    from ..volumes.dicom_study import context_series

    return context_series(seg)


def write_starter_scene(segmentation: PathArg, output: PathArg, ct: PathArg | None = None,
                        labels: PathArg | None = None, force: bool = False,
                        spacing: Sequence[float] | None = None, series: str | None = None
                        ) -> int:
    """Write the starter scene to ``output`` (a .toml file) atomically; it is checked by
    loading it first.  Returns the number of structures."""
    from ..files.atomic import atomic_output, check_output_path
    from .loader import load_scene

    path: Path = check_output_path(Path(output))
    if path.suffix.lower() != ".toml":
        raise InputError("a scene file's name ends in .toml", path)
    if path.exists() and not force:
        raise InputError("exists; pass --force to replace it", path)
    text, count = starter_scene(segmentation, path, ct=ct, labels=labels, spacing=spacing,
                                series=series)
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
        # the scene must load as written (from its own folder: relative paths)
        load_scene(tmp)
    return count


def is_segmentation(path: PathArg) -> bool:
    """True for what ``render`` turns into a default scene: a label file or a folder
    (``files.formats``: a segmentation format; a folder that holds none is reported
    when it is read)."""
    from ..files.formats import input_format

    folder_or_file = Path(path)
    found = input_format(folder_or_file)
    return folder_or_file.is_dir() or (found is not None and found.kind == "segmentation")


def default_scene(segmentation: PathArg, ct: PathArg | None = None,
                  labels: PathArg | None = None, spacing: Sequence[float] | None = None,
                  series: str | None = None) -> Scene:
    """The starter scene of ``segmentation``, loaded (absolute paths, nothing written
    beside the data); errors name the segmentation."""
    from .loader import load_scene

    text, _ = starter_scene(segmentation, None, ct=ct, labels=labels, spacing=spacing,
                            series=series)
    with tempfile.TemporaryDirectory(prefix="pystipple-scene-") as folder:
        path = Path(folder) / "scene.toml"
        path.write_text(text, encoding="utf-8")
        scene = load_scene(path)
    scene.path = Path(segmentation)
    return scene
