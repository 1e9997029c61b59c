"""Label tables from the files segmentation tools and atlases ship, detected by content.

Formats read (label 0, the background, is dropped from every table):

* ITK-SNAP label description: ``IDX R G B A VIS MSH "LABEL"`` (colours 0-255);
* colour tables, FreeSurfer ``FreeSurferColorLUT.txt`` and 3D Slicer ``.ctbl``/``.txt``:
  ``id name R G B A`` (colours 0-255);
* plain lists as atlases ship them: ``id name`` (the name may hold spaces; trailing
  columns of numbers that every row has, such as an atlas code, are dropped);
* CSV with a header naming an id column and a name column (and optionally r, g, b
  or a ``#rrggbb`` colour), or without a header: ``id,name[,r,g,b]``.

TOML tables (the scene's own format) are read by the scene loader.

No format fits: one line naming the file and the formats tried.
"""

from __future__ import annotations

import csv
import io
import os
import re
import shlex
from pathlib import Path

from ..errors import InputError
from .labels import LabelInfo

FORMATS = ("ITK-SNAP label description", "FreeSurfer/Slicer colour table", "'id name' list",
           "CSV")
ID_COLUMNS = ("id", "label_id", "labelid", "label id", "value", "label_value", "index", "idx",
              "no", "no.", "number", "key", "label")
NAME_COLUMNS = ("name", "label_name", "labelname", "label name", "structure", "description",
                "anatomy", "region", "label")


def read_label_table(path: str | os.PathLike[str], where: str | None = None,
                     field: str = "labels") -> dict[int, LabelInfo]:
    """``{id: LabelInfo}`` from a label table file of any of the known formats."""
    path = Path(path)
    where = where or str(path)
    if not path.is_file():
        raise InputError(f"no such label table file: {path}", where, field)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        try:
            text = path.read_text(encoding="latin-1")
        except OSError as exc:
            raise InputError(f"cannot read the label table {path}: {exc}", where, field) from None
    except OSError as exc:
        raise InputError(f"cannot read the label table {path}: {exc}", where, field) from None
    return parse_label_table(text, f"{where} (label table {path})" if where != str(path)
                             else where, field)


def parse_label_table(text, where, field="labels"):
    """Parse a label table's text, trying each format in turn."""
    rows = [line for line in text.splitlines() if line.strip() and not _comment(line)]
    if not rows:
        raise InputError("the label table holds no rows", where, field)
    tried = []
    for parser in (_itksnap, _colour_table, _csv, _plain):
        try:
            table = parser(rows, where, field)
        except _NoFit as exc:
            tried.append(str(exc))
            continue
        table.pop(0, None)
        if not table:
            raise InputError("the label table holds only the background (label 0)", where, field)
        return table
    raise InputError(f"not a label table of a known format ({', '.join(FORMATS)}): "
                     f"{tried[-1]}", where, field)


class _NoFit(Exception):
    """This parser does not fit; the message says where it stopped."""


def _comment(line):
    s = line.lstrip()
    return s.startswith("#") or s.startswith("//")


def _int(token):
    try:
        value = int(token)
    except ValueError:
        return None
    return value


def _number(token):
    try:
        return float(token)
    except ValueError:
        return None


def _colour255(values, line_no):
    if not all(0 <= v <= 255 for v in values):
        raise _NoFit(f"line {line_no}: colour values outside 0..255")
    return tuple(round(v / 255.0, 6) for v in values)


def _add(table, label_id, info, line_no):
    if label_id < 0:
        raise _NoFit(f"row {line_no}: negative label id {label_id}")
    if label_id in table:
        raise _NoFit(f"row {line_no}: label id {label_id} appears twice")
    if not info.name:
        raise _NoFit(f"row {line_no}: label {label_id} has no name")
    table[label_id] = info


def _itksnap(rows, where, field):
    """``IDX R G B A VIS MSH "LABEL"``: seven numbers, then the quoted name."""
    table = {}
    for n, line in enumerate(rows, 1):
        try:
            tokens = shlex.split(line, posix=True)
        except ValueError:
            raise _NoFit(f"row {n}: unbalanced quotes") from None
        if len(tokens) != 8 or '"' not in line:
            raise _NoFit(f"row {n}: ITK-SNAP rows have seven numbers and a quoted name")
        numbers = [_number(t) for t in tokens[:7]]
        if any(v is None for v in numbers) or _int(tokens[0]) is None:
            raise _NoFit(f"row {n}: ITK-SNAP rows start with seven numbers")
        _add(table, int(tokens[0]), LabelInfo(tokens[7].strip(), _colour255(numbers[1:4], n)), n)
    return table


def _colour_table(rows, where, field):
    """``id name R G B A`` (FreeSurfer LUT, Slicer colour table): names without spaces."""
    table = {}
    for n, line in enumerate(rows, 1):
        tokens = line.split()
        if len(tokens) != 6 or _int(tokens[0]) is None:
            raise _NoFit(f"row {n}: colour table rows are 'id name R G B A'")
        values = [_int(t) for t in tokens[2:]]
        if any(v is None for v in values):
            raise _NoFit(f"row {n}: R G B A must be integers")
        if not 0 <= values[3] <= 255:
            raise _NoFit(f"row {n}: alpha outside 0..255")
        _add(table, int(tokens[0]), LabelInfo(tokens[1], _colour255(values[:3], n)), n)
    return table


def _plain(rows, where, field):
    """``id name``: the rest of the row is the name, less trailing numbers all rows share."""
    split = []
    for n, line in enumerate(rows, 1):
        tokens = line.replace(",", " ").split() if "\t" not in line else line.split("\t")
        tokens = [t.strip() for t in tokens if t.strip()]
        if len(tokens) < 2 or _int(tokens[0]) is None:
            raise _NoFit(f"row {n} {line.strip()[:40]!r}: expected 'id name'")
        split.append(tokens)
    # Trailing numeric columns every row has (an atlas code) are not part of the name.
    trailing = min(_trailing_numbers(t[1:]) for t in split)
    keep = min(len(t) - 1 for t in split) - trailing
    drop = trailing if keep >= 1 else 0
    if drop and len({tuple(t[1:len(t) - drop]) for t in split}) < len(split):
        drop = 0  # "Label 1", "Label 2": the numbers are part of the names
    table = {}
    for n, tokens in enumerate(split, 1):
        name_tokens = tokens[1:len(tokens) - drop] if drop else tokens[1:]
        _add(table, int(tokens[0]), LabelInfo(" ".join(name_tokens).strip('"')), n)
    return table


def _trailing_numbers(tokens):
    count = 0
    for token in reversed(tokens):
        if _number(token) is None:
            break
        count += 1
    return count


def _csv(rows, where, field):
    text = "\n".join(rows)
    first = rows[0]
    if "," not in first and ";" not in first:
        raise _NoFit("row 1: no comma or semicolon (not CSV)")
    delimiter = ";" if first.count(";") > first.count(",") else ","
    records = [[c.strip() for c in r] for r in csv.reader(io.StringIO(text), delimiter=delimiter)]
    header = [c.lower() for c in records[0]]
    if _int(records[0][0]) is None:
        body = records[1:]
        id_col = next((header.index(c) for c in ID_COLUMNS if c in header), None)
        name_col = next((header.index(c) for c in NAME_COLUMNS
                         if c in header and header.index(c) != id_col), None)
        if id_col is None or name_col is None:
            raise _NoFit(f"CSV header {records[0]!r} names no id column ({', '.join(ID_COLUMNS)}) "
                         f"and name column ({', '.join(NAME_COLUMNS)})")
        rgb = _rgb_columns(header)
        hex_col = next((header.index(c) for c in ("color", "colour", "hex") if c in header), None)
    else:
        body, id_col, name_col = records, 0, 1
        rgb = (2, 3, 4) if all(len(r) >= 5 for r in records) else None
        hex_col = None
    table = {}
    for n, record in enumerate(body, 2 if body is not records else 1):
        if len(record) <= max(id_col, name_col):
            raise _NoFit(f"row {n}: too few columns")
        label_id = _int(record[id_col])
        if label_id is None:
            raise _NoFit(f"row {n}: id {record[id_col]!r} is not an integer")
        color = None
        if rgb is not None and len(record) > max(rgb):
            values = [_number(record[c]) for c in rgb]
            if any(v is None for v in values):
                raise _NoFit(f"row {n}: r, g, b must be numbers")
            fractions = max(values) <= 1.0 and any("." in record[c] for c in rgb)
            color = tuple(values) if fractions else _colour255(values, n)
        elif hex_col is not None and len(record) > hex_col and record[hex_col]:
            color = _hex(record[hex_col], n)
        _add(table, label_id, LabelInfo(record[name_col], color), n)
    return table


def _rgb_columns(header):
    for names in (("r", "g", "b"), ("red", "green", "blue")):
        if all(c in header for c in names):
            return tuple(header.index(c) for c in names)
    return None


def _hex(text, line_no):
    m = re.fullmatch(r"#?([0-9a-fA-F]{6})", text)
    if not m:
        raise _NoFit(f"row {line_no}: colour {text!r} is not #rrggbb")
    h = m.group(1)
    return tuple(round(int(h[i:i + 2], 16) / 255.0, 6) for i in (0, 2, 4))
