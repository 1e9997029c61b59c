"""Scene files (TOML): read and validate without touching the data's heavy libraries.

Every error is one line naming the file, the structure and the field.  The
format is described in ``scenes/README.md``; ``scene.build`` makes the
surfaces.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Collection, Mapping, Sequence
from fnmatch import fnmatchcase
from pathlib import Path
from typing import Any, Literal, NoReturn, overload

import numpy as np

from ..errors import InputError
from ..files.formats import suffixes
from ..render.lighting import Material
from ..render.lines import Lines, line_fields
from ..render.property import Property
from ..render.styles import DOT_SHAPES, STYLES
from ..render.tone import Tone
from ..suggestions import did_you_mean, listed
from ..volumes.data_sets import VolumeSource, resolve_source
from ..volumes.labels import LabelInfo
from .model import (DEFAULT_COLOR, DEFAULT_FILTERS, DEFAULT_STYLE, MESH_FRAMES, ROLES, VIEWS,
                    CameraSettings, LightSettings, Scene, StructureSpec, Vec3)

TOP_KEYS = ("title", "background", "labels", "camera", "light", "volumes", "structure")
CAMERA_KEYS = ("view", "direction", "view_up", "azimuth", "elevation", "zoom", "view_angle",
               "orthographic", "pan", "fit")
LIGHT_KEYS = ("direction",)
VOLUME_KEYS = ("source", "spacing", "labels", "series")
STRUCTURE_KEYS = ("name", "volume", "mesh", "frame", "label", "threshold", "largest_component",
                  "role", "style", "color", "opacity", "dot_opacity", "visible", "filters",
                  "material", "lines", "tone", "dots", "texture_screen_size", "blend",
                  "start_cube_size", "lod", "caption")
MATERIAL_KEYS = ("ambient", "diffuse", "specular", "shininess", "two_sided")
FILTER_KEYS = ("step", "smooth", "smooth_iterations", "taubin_lambda", "taubin_mu", "decimate")
LABEL_KEYS = ("name", "color", "role")


# -- validation helpers ---------------------------------------------------------------
class _Checker:
    """Typed access to one TOML table, raising one-line errors that name file and field."""

    def __init__(self, table: Any, where: str, known: Sequence[str], prefix: str = "") -> None:
        self.table, self.where, self.prefix = table, where, prefix
        if not isinstance(table, dict):
            raise InputError(f"expected a table, got {type(table).__name__}", where,
                             prefix.rstrip(".") or None)
        for key in table:
            if key not in known:
                raise InputError(f"unknown key{did_you_mean(key, known)} (known keys: "
                                 f"{', '.join(known)})", where, prefix + key)

    def field(self, key: str) -> str:
        return self.prefix + key

    def has(self, key: str) -> bool:
        return key in self.table

    def _fail(self, key: str, message: str) -> NoReturn:
        raise InputError(message, self.where, self.field(key))

    @overload
    def text(self, key: str, default: str, choices: Collection[str] | None = None) -> str: ...

    @overload
    def text(self, key: str, default: None = None,
             choices: Collection[str] | None = None) -> str | None: ...

    def text(self, key: str, default: str | None = None,
             choices: Collection[str] | None = None) -> str | None:
        value = self.table.get(key, default)
        if value is None:
            return None
        if not isinstance(value, str):
            self._fail(key, f"expected a string, got {_shown(value)}")
        if choices is not None and value not in choices:
            self._fail(key, f"expected one of {', '.join(choices)}, got {value!r}"
                            f"{did_you_mean(value, choices)}")
        return value

    def required_text(self, key: str) -> str:
        if key not in self.table:
            self._fail(key, "required field is missing")
        return self.text(key, "")  # present: the default is never used

    def boolean(self, key: str, default: bool) -> bool:
        value = self.table.get(key, default)
        if not isinstance(value, bool):
            self._fail(key, f"expected true or false, got {_shown(value)}")
        return value

    @overload
    def number(self, key: str, default: float, low: float | None = None,
               high: float | None = None, low_open: bool = False) -> float: ...

    @overload
    def number(self, key: str, default: None = None, low: float | None = None,
               high: float | None = None, low_open: bool = False) -> float | None: ...

    def number(self, key: str, default: float | None = None, low: float | None = None,
               high: float | None = None, low_open: bool = False) -> float | None:
        value = self.table.get(key, default)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            self._fail(key, f"expected a finite number, got {_shown(value)}")
        if low is not None and (value < low or (low_open and value == low)):
            self._fail(key, _range_text(low, high, low_open, value))
        if high is not None and value > high:
            self._fail(key, _range_text(low, high, low_open, value))
        return float(value)

    def integer(self, key: str, default: int | None = None, low: int | None = None,
                high: int | None = None) -> int:
        value = self.table.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            self._fail(key, f"expected an integer, got {_shown(value)}")
        if (low is not None and value < low) or (high is not None and value > high):
            self._fail(key, f"must lie in [{low}, {high if high is not None else 'inf'}], "
                            f"got {value}")
        return value

    @overload
    def vector(self, key: str, default: Sequence[float], unit_range: bool = False,
               nonzero: bool = False) -> Vec3: ...

    @overload
    def vector(self, key: str, default: None = None, unit_range: bool = False,
               nonzero: bool = False) -> Vec3 | None: ...

    def vector(self, key: str, default: Sequence[float] | None = None, unit_range: bool = False,
               nonzero: bool = False) -> Vec3 | None:
        value = self.table.get(key, default)
        if value is None:
            return None
        ok = isinstance(value, (list, tuple)) and len(value) == 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value)
        if not ok:
            self._fail(key, f"expected three numbers, got {_shown(value)}")
        if unit_range and not all(0.0 <= v <= 1.0 for v in value):
            self._fail(key, f"each component must lie in [0, 1], got {list(value)}")
        if nonzero and not any(v != 0 for v in value):
            self._fail(key, "must not be the zero vector")
        x, y, z = (float(v) for v in value)
        return x, y, z


def _shown(value: Any) -> str:
    text = repr(value)
    return f"{type(value).__name__} {text if len(text) < 40 else text[:37] + '...'}"


def _range_text(low: float | None, high: float | None, low_open: bool, value: float) -> str:
    left = "(" if low_open else "["
    return f"must lie in {left}{low}, {high if high is not None else 'inf'}], got {value}"


# -- loading --------------------------------------------------------------------------
def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read and validate a scene file; no surface is built, and no data are read beyond the
    headers that name a file's labels.

    Parameters
    ----------
    path : str or path
        A scene file (``.toml``, see ``scenes/README.md``); relative paths in it are read
        from its folder.

    Returns
    -------
    Scene
        Its structures, volumes, camera and light; ``scene.build.build_scene`` builds the
        surfaces, ``build_renderer`` or ``pystipple.render`` draw it.

    Raises
    ------
    pystipple.errors.InputError
        A missing file, bad TOML, or a bad field (one line naming the file and the field).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import trimesh
    >>> import pystipple as ps
    >>> folder = Path(tempfile.mkdtemp())
    >>> _ = trimesh.creation.icosphere(subdivisions=2).export(folder / "ball.stl")
    >>> _ = (folder / "ball.toml").write_text(
    ...     '[[structure]]\\nname = "ball"\\nmesh = "ball.stl"\\nstyle = "shade"\\n')
    >>> scene = ps.load_scene(folder / "ball.toml")
    >>> [(s.name, s.property.style) for s in scene.structures]
    [('ball', 'shade')]
    >>> ps.render(scene.path, size=24).shape  # drawn: (height, width, RGB)
    (24, 24, 3)
    """
    scene_path = Path(path)
    if not scene_path.exists():
        raise InputError("no such scene file", scene_path)
    if not scene_path.is_file():
        raise InputError("not a regular file", scene_path)
    try:
        raw = tomllib.loads(scene_path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a text file (UTF-8 expected)", scene_path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", scene_path) from None
    where = str(scene_path)
    top = _Checker(raw, where, TOP_KEYS)
    # every part is read and checked first: the Scene is made whole, at the end
    title = top.text("title", "") or ""
    background = top.vector("background", (1.0, 1.0, 1.0), unit_range=True)
    labels = top.boolean("labels", False)
    camera = _camera(raw.get("camera", {}), where)
    light = _Checker(raw.get("light", {}), where, LIGHT_KEYS, "light.")
    light_settings = LightSettings(light.vector("direction", LightSettings.direction,
                                                nonzero=True))
    tables = raw.get("volumes", {})
    _Checker(tables, where, tuple(tables) if isinstance(tables, dict) else (), "volumes.")
    volumes = {name: _volume(name, table, scene_path) for name, table in tables.items()}
    structures = raw.get("structure", [])
    if not isinstance(structures, list) or not structures:
        raise InputError("the scene needs at least one [[structure]]", where, "structure")
    seen = set()
    specs = []
    for index, table in enumerate(structures):
        spec = _structure(index, table, volumes, scene_path)
        if spec.name in seen:
            raise InputError("two structures have this name", f"{where}: structure {spec.name!r}",
                             "name")
        seen.add(spec.name)
        specs.append(spec)
    _resolve_rest(specs, volumes, scene_path)
    return Scene(path=scene_path, title=title, background=background, labels=labels,
                 camera=camera, light=light_settings, volumes=volumes, structures=specs)


def camera_settings(table: Mapping[str, Any], where: str = "camera") -> CameraSettings:
    """CameraSettings from a ``[camera]`` table, as a scene file's is read (the viewer
    builds its camera through this, so that a saved view loads to the same numbers)."""
    return _camera(table, where)


def _camera(table: Any, where: str) -> CameraSettings:
    c = _Checker(table, where, CAMERA_KEYS, "camera.")
    view = c.text("view", "anterior", choices=tuple(VIEWS))
    direction, up = VIEWS[view]
    direction = c.vector("direction", direction, nonzero=True)
    up = c.vector("view_up", up, nonzero=True)
    d = np.asarray(direction) / np.linalg.norm(direction)
    u = np.asarray(up) - d * float(np.dot(up, d))
    if np.linalg.norm(u) < 1e-6 * np.linalg.norm(up):
        raise InputError("must not be parallel to the view direction", where,
                         "camera.view_up")
    u /= np.linalg.norm(u)
    d0 = CameraSettings()
    return CameraSettings(direction=tuple(d), view_up=tuple(u),
                          azimuth=c.number("azimuth", d0.azimuth, -360.0, 360.0),
                          elevation=c.number("elevation", d0.elevation, -90.0, 90.0),
                          zoom=c.number("zoom", d0.zoom, 0.0, 100.0, low_open=True),
                          view_angle=c.number("view_angle", d0.view_angle, 1.0, 120.0),
                          orthographic=c.boolean("orthographic", d0.orthographic),
                          pan=_pan(table, where), fit=_fit(table, where))


def _pan(table: Mapping[str, Any], where: str) -> tuple[float, float]:
    value = table.get("pan", [0.0, 0.0])
    if not (isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value)):
        raise InputError(f"expected two numbers (right, up), got {_shown(value)}", where,
                         "camera.pan")
    return (float(value[0]), float(value[1]))


def _fit(table: Mapping[str, Any], where: str) -> tuple[Vec3, Vec3] | None:
    """``fit = [[x0, y0, z0], [x1, y1, z1]]``: the box fitted in view."""
    if "fit" not in table:
        return None
    value = table["fit"]
    ok = isinstance(value, list) and len(value) == 2 and all(
        isinstance(corner, list) and len(corner) == 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in corner) for corner in value)
    if not ok:
        raise InputError(f"expected two corners of three numbers, got {_shown(value)}", where,
                         "camera.fit")
    low, high = ((float(corner[0]), float(corner[1]), float(corner[2])) for corner in value)
    if not all(a <= b for a, b in zip(low, high)):
        raise InputError("the first corner must be the low one", where, "camera.fit")
    return (low, high)


def _volume(name: str, table: Any, scene_path: Path) -> VolumeSource:
    where = f"{scene_path}: volume {name!r}"
    v = _Checker(table, where, VOLUME_KEYS)
    source = resolve_source(v.required_text("source"), scene_path.parent, where)
    spacing = v.vector("spacing")
    if spacing is not None and not all(s != 0 for s in spacing):
        raise InputError("spacing values must be non-zero", where, "spacing")
    source.spacing = spacing
    source.series = v.text("series")
    if v.has("labels"):
        source.labels = _label_table(table["labels"], where, scene_path)
    source.check(where)
    return source


def _label_table(value: Any, where: str, scene_path: Path) -> dict[int, LabelInfo]:
    """Inline table ``{ "1" = "liver" }`` / ``{ "1" = {name=..., color=..., role=...} }``, or a
    path to a TOML file holding such a table or to a label table of another format."""
    field_name = "labels"
    if isinstance(value, str):
        table_path = Path(value)
        if not table_path.is_absolute():
            table_path = scene_path.parent / table_path
        if not table_path.is_file():
            raise InputError(f"no such label table file: {table_path}", where, field_name)
        if table_path.suffix.lower() != ".toml":  # ITK-SNAP, FreeSurfer, Slicer, CSV, "id name"
            # start-up: on the path of every command
            from ..volumes.label_tables import read_label_table

            return read_label_table(table_path, where, field_name)
        try:
            value = tomllib.loads(table_path.read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise InputError(f"label table {table_path} is not valid TOML: {exc}", where,
                             field_name) from None
        where = f"{where} (label table {table_path})"
    if not isinstance(value, dict):
        raise InputError(f"expected a table of label id -> name, got {_shown(value)}", where,
                         field_name)
    out: dict[int, LabelInfo] = {}
    for key, entry in value.items():
        f = f"labels.{key}"
        try:
            label_id = int(key)
        except ValueError:
            raise InputError("label ids must be integers", where, f) from None
        if label_id <= 0:
            raise InputError("label ids must be positive (0 is background)", where, f)
        if isinstance(entry, str):
            out[label_id] = LabelInfo(entry)
            continue
        e = _Checker(entry, where, LABEL_KEYS, f + ".")
        out[label_id] = LabelInfo(e.required_text("name"),
                                  e.vector("color", unit_range=True),
                                  e.text("role", choices=ROLES))
    return out


def _structure(index: int, table: Any, volumes: Mapping[str, VolumeSource],
               scene_path: Path) -> StructureSpec:
    label_name = table.get("name") if isinstance(table, dict) else None
    where = (f"{scene_path}: structure {label_name!r}" if isinstance(label_name, str)
             else f"{scene_path}: structure #{index + 1}")
    s = _Checker(table, where, STRUCTURE_KEYS)
    name = s.required_text("name")
    if s.has("volume") == s.has("mesh"):
        raise InputError("give exactly one of 'volume' (with label or threshold) or 'mesh'",
                         where, "volume")
    spec = StructureSpec(name=name)
    spec.caption, table = _caption(table, s, name, where)
    s = _Checker(table, where, STRUCTURE_KEYS)
    info = None
    if s.has("volume"):
        if s.has("frame"):
            raise InputError("'frame' is for a 'mesh'; a volume's file states its own frame",
                             where, "frame")
        volume = s.text("volume")
        assert volume is not None  # s.has("volume")
        if volume not in volumes:
            known = ", ".join(volumes) or "none defined"
            hint = did_you_mean(volume, volumes)
            raise InputError(f"no volume {volume!r} in [volumes]{hint} (defined: {known})", where,
                             "volume")
        spec.volume = volume
        if s.has("label") == s.has("threshold"):
            raise InputError("give exactly one of 'label' or 'threshold'", where, "label")
        if s.has("label"):
            spec.label, info, spec.label_partial = _labels(table["label"],
                                                           volumes[volume], where)
        else:
            spec.threshold = s.number("threshold")
    else:
        for key in ("label", "threshold"):
            if s.has(key):
                raise InputError(f"'{key}' needs a 'volume', not a 'mesh'", where, key)
        spec.frame = s.text("frame", "LPS", choices=MESH_FRAMES)
        mesh = Path(s.required_text("mesh")).expanduser()
        mesh = mesh if mesh.is_absolute() else scene_path.parent / mesh
        mesh_suffixes = suffixes(("mesh",))
        if mesh.suffix.lower() not in mesh_suffixes:
            raise InputError(f"unsupported mesh format {mesh.suffix or '(none)'!r}; use one of "
                             f"{', '.join(mesh_suffixes)}", where, "mesh")
        if not mesh.is_file():
            raise InputError(f"no such file: {mesh}", where, "mesh")
        spec.mesh = mesh
    spec.largest_component = s.boolean("largest_component", False)
    default_role = (info.role if info and info.role else "context")
    spec.role = s.text("role", default_role, choices=ROLES)
    default_color = info.color if info and info.color else DEFAULT_COLOR
    d = Property()
    spec.property = Property(style=s.text("style", DEFAULT_STYLE[spec.role], choices=STYLES),
                             color=s.vector("color", default_color, unit_range=True),
                             opacity=s.number("opacity", d.opacity, 0.0, 1.0),
                             dot_opacity=s.number("dot_opacity", d.dot_opacity, 0.0, 1.0),
                             dot_shape=s.text("dots", d.dot_shape, choices=DOT_SHAPES),
                             material=_material(table.get("material", {}), where),
                             lines=_lines(table.get("lines", False), where,
                                          through=spec.role == "focus"),
                             tone=_tone(table.get("tone", False), where),
                             texture_screen_size=s.number("texture_screen_size", None, 0.0,
                                                          low_open=True),
                             blend=_blend(table.get("blend"), where),
                             start_cube_size=s.number("start_cube_size", None, 0.0,
                                                      low_open=True),
                             lod=_lod(table.get("lod"), where))
    spec.visible = s.boolean("visible", True)
    spec.filters = _filters(table.get("filters", {}), where)
    return spec


def _caption(table: dict[str, Any], s: _Checker, name: str, where: str
             ) -> tuple[str | None, dict[str, Any]]:
    """The structure's label text (None: not labelled) and its table less a ``label`` that
    gave the text rather than label ids.  ``caption = "..."`` / ``caption = false`` say it
    everywhere; where ``label`` selects no label ids (a mesh, a threshold surface)
    ``label = "..."`` / ``label = false`` say it too."""
    caption: str | None = name
    if s.has("caption"):
        value = table["caption"]
        if value is False:
            caption = None
        elif isinstance(value, str) and value.strip():
            caption = value
        elif value is not True:
            raise InputError(f"expected a text or false, got {_shown(value)}", where, "caption")
    if "label" not in table:
        return caption, table
    value = table["label"]
    selects_ids = "volume" in table and "threshold" not in table
    if selects_ids:
        if value is False:
            raise InputError("here 'label' selects the volume's label ids; leave the "
                             "structure unlabelled with caption = false", where, "label")
        return caption, table
    if not (value is False or isinstance(value, str)):
        return caption, table  # label ids where they do not belong: reported later
    if s.has("caption"):
        raise InputError("give the label text once: 'caption' or 'label', not both", where,
                         "label")
    if value is not False and not value.strip():
        raise InputError("expected a text or false, got an empty string", where, "label")
    rest = {k: v for k, v in table.items() if k != "label"}
    return (None if value is False else value), rest


LABEL_RANGE = re.compile(r"^\s*(\d+)\s*-\s*(\d+)\s*$")
REST = "<rest>"          # every label of the volume that no other structure selects
MAX_RANGE_IDS = 100_000


def _labels(value: Any, source: VolumeSource, where: str
            ) -> tuple[list[int] | str, LabelInfo | None, bool]:
    """Label ids from ids, names, ranges ``"1-90"``, name patterns ``"rib_*"`` or a list of them
    (merged into one surface); the first label's table row; and whether ids absent from the
    data may be dropped (ranges, patterns).  ``"<rest>"`` alone returns ``REST``."""
    items = value if isinstance(value, list) else [value]
    if not items:
        raise InputError("expected a label id or name, got an empty list", where, "label")
    table = source.label_table()
    ids: list[int] = []
    partial = False
    for item in items:
        if isinstance(item, bool) or not isinstance(item, (int, str)):
            raise InputError(f"expected a label id or name, got {_shown(item)}", where, "label")
        if isinstance(item, str):
            matches = [i for i, info in table.items() if info.name == item]
            if matches:
                ids.append(matches[0])
            elif item == REST:
                if len(items) > 1:
                    raise InputError(f"{REST!r} stands alone, not in a list", where, "label")
                if not table:
                    raise InputError(f"{REST!r} needs the volume's label table (from the file "
                                     "or 'labels'); this volume has none", where, "label")
                return REST, None, True
            elif LABEL_RANGE.match(item):
                ids.extend(_label_range(item, table, source, where))
                partial = True
            elif any(c in item for c in "*?["):
                found = sorted(i for i, info in table.items() if fnmatchcase(info.name, item))
                if not found:
                    raise InputError(f"no label name in volume {source.spec!r} matches "
                                     f"{item!r} ({_names(table)})", where, "label")
                ids.extend(found)
                partial = True
            else:
                names = [info.name for _, info in sorted(table.items())]
                raise InputError(f"no label named {item!r} in volume {source.spec!r}"
                                 f"{did_you_mean(item, names)} ({_names(table)})",
                                 where, "label")
        else:
            if item <= 0:
                raise InputError(f"label ids must be positive (0 is background), got {item}",
                                 where, "label")
            if table and item not in table:
                raise InputError(f"label {item} is not in the label table of {source.spec!r} "
                                 f"({listed(sorted(table), 'ids')})", where, "label")
            ids.append(item)
    return sorted(set(ids)), table.get(ids[0]), partial


def _names(table: Mapping[int, LabelInfo]) -> str:
    rows = [f"{i} {info.name!r}" for i, info in sorted(table.items())]
    return listed(rows, "labels") if rows else "none named"


def _label_range(text: str, table: Mapping[int, LabelInfo], source: VolumeSource,
                 where: str) -> list[int]:
    """Ids ``low``-``high`` inclusive: those in the table, or every id when there is none."""
    match = LABEL_RANGE.match(text)
    assert match is not None  # _labels sends only ranges
    low, high = (int(v) for v in match.groups())
    if low <= 0 or high < low:
        raise InputError(f"a range runs from a positive id up to a larger one, got {text!r}",
                         where, "label")
    if high - low >= MAX_RANGE_IDS:
        raise InputError(f"a range spans at most {MAX_RANGE_IDS} ids, got {text!r}", where,
                         "label")
    if not table:
        return list(range(low, high + 1))
    found = [i for i in sorted(table) if low <= i <= high]
    if not found:
        raise InputError(f"no label of {source.spec!r} lies in {text!r} (ids: "
                         f"{', '.join(str(i) for i in sorted(table))})", where, "label")
    return found


def _resolve_rest(specs: list[StructureSpec], volumes: Mapping[str, VolumeSource],
                  scene_path: Path) -> None:
    """Give each ``"<rest>"`` structure the labels no other structure of its volume selects."""
    seen: dict[str, str] = {}  # volume -> the structure that takes its rest
    for spec in specs:
        if spec.label != REST:
            continue
        where = f"{scene_path}: structure {spec.name!r}"
        assert spec.volume is not None  # a label is taken from a volume
        if spec.volume in seen:
            raise InputError(f"structure {seen[spec.volume]!r} already takes the rest of volume "
                             f"{spec.volume!r}", where, "label")
        seen[spec.volume] = spec.name
        used = {i for other in specs if other.volume == spec.volume
                and other.label is not None and other.label != REST for i in other.label}
        rest = sorted(set(volumes[spec.volume].label_table()) - used)
        if not rest:
            raise InputError(f"other structures already take every label of volume "
                             f"{spec.volume!r}", where, "label")
        spec.label = rest


def _blend(value: Any, where: str) -> bool | str | None:
    """``blend``: true (near splits and merges), false, or "octave" (over the whole octave)."""
    if value is None or isinstance(value, bool) or value == "octave":
        return value
    raise InputError(f"expected true, false or \"octave\", got {_shown(value)}", where, "blend")


def _lod(value: Any, where: str) -> float | Literal["auto", "off"] | None:
    """A structure's ``lod``: a positive number of pixels, "off" or "auto" (absent: None,
    which the pipeline draws as "auto")."""
    from ..render.property import check_lod  # start-up: on the path of every command

    if isinstance(value, str) and value not in ("off", "auto"):
        raise InputError(f"expected a positive number of pixels, 'off' or 'auto', got "
                         f"{value!r}", where, "lod")
    return check_lod(value, where, "lod")


def _material(table: Any, where: str) -> Material:
    """``material = { ambient, diffuse, specular, shininess, two_sided }``; defaults: Material()."""
    m = _Checker(table, where, MATERIAL_KEYS, "material.")
    d = Material()
    return Material(ambient=m.number("ambient", d.ambient, 0.0, 1.0),
                    diffuse=m.number("diffuse", d.diffuse, 0.0, 10.0),
                    specular=m.number("specular", d.specular, 0.0, 10.0),
                    shininess=m.number("shininess", d.shininess, 1.0, 1000.0),
                    two_sided=m.boolean("two_sided", d.two_sided))


def _lines(value: Any, where: str, through: bool) -> Lines | None:
    """``lines = true`` (silhouettes) or ``lines = { silhouette = true, crease_angle = 60, ... }``
    with the fields of ``Lines`` (its registered kinds' and the shared settings);
    ``through`` is the default of ``lines.through`` (focus structures: true)."""
    if isinstance(value, bool):
        return Lines(through=through) if value else None
    fields = line_fields()
    c = _Checker(value, where, tuple(f.name for f in fields), "lines.")
    values: dict[str, Any] = {"through": through}
    for field in fields:
        if c.has(field.name):
            try:
                values[field.name] = field.check(c.table[field.name])
            except InputError as exc:
                c._fail(field.name, exc.reason)
    return Lines(**values)


def _tone(value: Any, where: str) -> Tone | None:
    """``tone = { ao = 0.5, curvature = 0.3, depth = 0.4 }`` (weights in [0, 1], absent: 0),
    ``tone = true`` (every term at its default weight) or ``false``."""
    from ..render.tone import TERMS  # start-up: on the path of every command

    if isinstance(value, bool):
        return Tone.of(value)
    c = _Checker(value, where, TERMS, "tone.")
    return Tone.of({key: c.number(key, 0.0, 0.0, 1.0) for key in TERMS})


def _filters(table: Any, where: str) -> dict[str, Any]:
    # start-up: on the path of every command
    from ..surfaces.smoothing import METHODS, check_smoothing

    f = _Checker(table, where, FILTER_KEYS, "filters.")
    d = DEFAULT_FILTERS
    out: dict[str, Any] = {"step": f.integer("step", d["step"], 1, 16),
           "smooth": f.text("smooth", d["smooth"], choices=("none",) + METHODS),
           "smooth_iterations": f.integer("smooth_iterations", d["smooth_iterations"], 1, 1000),
           "taubin_lambda": f.number("taubin_lambda", d["taubin_lambda"]),
           "taubin_mu": f.number("taubin_mu", d["taubin_mu"]),
           "decimate": f.integer("decimate", d["decimate"], 0, None)}
    if out["decimate"] and out["decimate"] < 8:
        raise InputError(f"must be 0 (off) or at least 8 faces, got {out['decimate']}", where,
                         "filters.decimate")
    if out["smooth"] != "none":
        try:
            check_smoothing(out["smooth"], out["smooth_iterations"], out["taubin_lambda"],
                            out["taubin_mu"])
        except InputError as exc:
            raise InputError(exc.reason, where, f"filters.{exc.field}") from None
    return out
