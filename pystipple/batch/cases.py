"""Cases of a batch: an input file, an output name and the render options of that case.

Cases come from INPUTS on the command line (one per file, options shared)
or from a manifest (CSV or TOML), one row per case with its own options.
Relative inputs in a manifest are relative to the manifest's folder.
"""

import csv
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..scene.options import PARSERS, RenderOptions, parse_bool, parse_float

COLUMNS = ("input", "output", "view") + tuple(PARSERS)


@dataclass(frozen=True)
class Case:
    input: str  # absolute path, as workers on a shared file system see it
    output: str  # file name inside the output folder
    options: RenderOptions = field(default_factory=RenderOptions)


def _view(value):
    """``"AZ,EL"`` (degrees) or a two-number list: the camera's azimuth and elevation."""
    parts = value if isinstance(value, (list, tuple)) else str(value).split(",")
    if len(parts) != 2:
        raise ValueError(f"expected AZ,EL in degrees, got {value!r}")
    return tuple(parse_float(str(p).strip()) for p in parts)


def parse_options(row, where):
    """Checked render options of one manifest row (``row`` maps column to value), as the
    fields of RenderOptions they set."""
    options = {}
    for name, value in row.items():
        if name in ("input", "output") or value is None or value == "":
            continue
        try:
            if name == "view":
                options["azimuth"], options["elevation"] = _view(value)
            elif name == "size":
                options["size"] = PARSERS["size"](value)
            elif name == "ortho":
                options["ortho"] = parse_bool(value)
            elif name in PARSERS:
                if name in ("color", "line_color") and isinstance(value, (list, tuple)):
                    value = ",".join(str(v) for v in value)
                options[name] = PARSERS[name](value if isinstance(value, str) else str(value))
            else:
                raise ValueError(f"unknown column; use {', '.join(COLUMNS)}")
        except ValueError as exc:
            raise InputError(str(exc), where, name) from None
    return options


def check_input(path, where=None):
    """The absolute path of a case's input: a mesh, scene or segmentation that exists."""
    from ..scene.pipeline import input_kind  # start-up: on the path of every command

    path = Path(path)
    field_name = None if where is None else "input"
    if not path.exists():
        raise InputError("no such file", where or path, field_name)
    try:
        input_kind(path)
    except InputError as exc:
        raise InputError(exc.reason, where or path, field_name) from None
    return str(path.resolve())


def output_name(input_path, suffix=".png"):
    return Path(input_path).stem + suffix


def cases_from_inputs(inputs, options):
    """One case per input file, each with ``options`` (RenderOptions)."""
    return [Case(check_input(p), output_name(p), options) for p in inputs]


def read_manifest(path, options):
    """Cases of a CSV or TOML manifest; ``options`` (RenderOptions) are the defaults each
    row may override."""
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
        try:
            case_options = options.replace(**parse_options(row, where))
        except InputError as exc:  # a value the parsers let through but the options refuse
            raise InputError(exc.reason, where, exc.field) from None
        cases.append(Case(check_input(source, where), name, case_options))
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
