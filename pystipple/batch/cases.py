"""Cases of a batch: an input file, an output name and the render options of that case.

Cases come from INPUTS on the command line (one per file, options shared)
or from a manifest (CSV or TOML), one row per case with its own options.
Relative inputs in a manifest are relative to the manifest's folder.
"""

import argparse
import csv
from dataclasses import dataclass, field
from pathlib import Path

from ..cli import arguments
from ..errors import InputError
from ..render.styles import DOT_SHAPES, HITS, STYLES

MESH_SUFFIXES = (".stl", ".ply", ".obj", ".off")
INPUT_SUFFIXES = MESH_SUFFIXES + (".toml",)



def _render_defaults():
    """The ``render`` command's options and defaults, read from its own parser (so a new
    render option reaches batch cases without a second list)."""
    from ..cli.input_options import add_input_options

    parser = argparse.ArgumentParser(add_help=False)
    add_input_options(parser, default_size=512, positional=False)
    parser.add_argument("--zoom", type=float, default=1.0)
    return vars(parser.parse_args([]))


# Render options of one case; names and defaults as the ``render`` command's arguments.
DEFAULTS = _render_defaults()

# How a manifest's text is read, per column: the same checks as the command line.
_PARSERS = {
    "style": lambda t: _choice(t, STYLES), "hit": lambda t: _choice(t, HITS),
    "dots": lambda t: _choice(t, DOT_SHAPES),
    "color": arguments.rgb, "opacity": arguments.unit_interval,
    "texture_screen_size": arguments.positive_float, "cube_size": arguments.positive_float,
    "azimuth": arguments.finite_float, "elevation": arguments.finite_float,
    "zoom": arguments.positive_float, "texture": str,
}
COLUMNS = ("input", "output", "size", "view", "ortho") + tuple(_PARSERS)


@dataclass(frozen=True)
class Case:
    input: str  # absolute path, as workers on a shared file system see it
    output: str  # file name inside the output folder
    options: dict = field(default_factory=dict)

    def render_options(self):
        return {**DEFAULTS, **self.options}


def _choice(text, choices):
    if text not in choices:
        raise argparse.ArgumentTypeError(f"expected one of {', '.join(choices)}, got {text!r}")
    return text


def _size(value):
    if isinstance(value, int) and not isinstance(value, bool):
        values = [value]
    elif isinstance(value, (list, tuple)):
        values = list(value)
    else:
        values = str(value).lower().replace("x", " ").split()
    out = [arguments.positive_int(str(v)) for v in values]
    if len(out) not in (1, 2):
        raise argparse.ArgumentTypeError(f"expected PX or WxH, got {value!r}")
    return out


def _bool(value):
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "y"):
        return True
    if text in ("", "0", "false", "no", "n"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {value!r}")


def _view(value):
    """``"AZ,EL"`` (degrees) or a two-number list: the camera's azimuth and elevation."""
    parts = value if isinstance(value, (list, tuple)) else str(value).split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected AZ,EL in degrees, got {value!r}")
    return tuple(arguments.finite_float(str(p).strip()) for p in parts)


def parse_options(row, where):
    """Checked render options of one manifest row (``row`` maps column to value)."""
    options = {}
    for name, value in row.items():
        if name in ("input", "output") or value is None or value == "":
            continue
        try:
            if name == "size":
                options["size"] = _size(value)
            elif name == "ortho":
                options["ortho"] = _bool(value)
            elif name == "view":
                options["azimuth"], options["elevation"] = _view(value)
            elif name in _PARSERS:
                parser = _PARSERS[name]
                if name == "color" and isinstance(value, (list, tuple)):
                    value = ",".join(str(v) for v in value)
                options[name] = parser(value if isinstance(value, str) else str(value))
            else:
                raise argparse.ArgumentTypeError(
                    f"unknown column; use {', '.join(COLUMNS)}")
        except argparse.ArgumentTypeError as exc:
            raise InputError(str(exc), where, name) from None
    return options


def check_input(path, where=None):
    path = Path(path)
    if path.suffix.lower() not in INPUT_SUFFIXES:
        raise InputError(f"not a mesh ({' '.join(MESH_SUFFIXES)}) or scene (.toml) file",
                         where or path, None if where is None else "input")
    if not path.is_file():
        raise InputError("no such file", where or path, None if where is None else "input")
    return str(path.resolve())


def output_name(input_path, suffix=".png"):
    return Path(input_path).stem + suffix


def cases_from_inputs(inputs, options):
    return [Case(check_input(p), output_name(p), dict(options)) for p in inputs]


def read_manifest(path, options):
    """Cases of a CSV or TOML manifest; ``options`` are defaults each row may override."""
    path = Path(path)
    if not path.is_file():
        raise InputError("no such file", path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        rows = _csv_rows(path)
    elif suffix == ".toml":
        rows = _toml_rows(path)
    else:
        raise InputError("a manifest is a .csv or a .toml file", path)
    cases = []
    for number, row in rows:
        where = f"{path}: row {number}"
        if not row.get("input"):
            raise InputError("missing", where, "input")
        source = Path(str(row["input"]))
        if not source.is_absolute():
            source = path.parent / source
        name = str(row.get("output") or output_name(source))
        if Path(name).name != name or name.startswith("."):
            raise InputError(f"must be a plain file name, got {name!r}", where, "output")
        if Path(name).suffix.lower() != ".png":
            raise InputError(f"batch writes PNG images: name must end in .png, got {name!r}",
                             where, "output")
        cases.append(Case(check_input(source, where), name,
                          {**options, **parse_options(row, where)}))
    if not cases:
        raise InputError("has no cases", path)
    return cases


def _csv_rows(path):
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None or "input" not in [f.strip() for f in reader.fieldnames]:
                raise InputError("needs a header row with an 'input' column", path)
            rows = []
            for number, row in enumerate(reader, start=2):  # the header is line 1
                if None in row:
                    raise InputError("more fields than the header names", f"{path}: row {number}")
                rows.append((number, {k.strip(): (v or "").strip() for k, v in row.items()}))
            return rows
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"not a readable CSV file ({exc})", path) from None


def _toml_rows(path):
    import tomllib

    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"not a readable TOML file ({exc})", path) from None
    unknown = set(data) - {"case"}
    if unknown:
        raise InputError(f"unknown table {sorted(unknown)[0]!r}; list cases as [[case]]", path)
    rows = data.get("case", [])
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise InputError("must be an array of tables ([[case]])", path, "case")
    return [(k, r) for k, r in enumerate(rows, start=1)]


def check_unique_outputs(cases):
    seen = {}
    for case in cases:
        if case.output in seen:
            raise InputError(f"two cases write {case.output!r} ({seen[case.output]} and "
                             f"{case.input}); name outputs in a manifest", "batch", "output")
        seen[case.output] = case.input
    return cases
