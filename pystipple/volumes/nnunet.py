"""nnU-Net and Medical Segmentation Decathlon label maps: names from ``dataset.json``.

nnU-Net v2 writes ``"labels": {"background": 0, "liver": 1}`` (name -> id;
a list of ids is a region, not one label, and is left out); the Decathlon
and nnU-Net v1 write ``"labels": {"0": "background", "1": "liver"}``.  The
file is looked for beside the label map and up to two folders above it
(``labelsTr/``, ``imagesTs_pred/``).
"""

import json
from pathlib import Path

from ..errors import InputError
from .labels import LabelInfo


def find_dataset_json(label_map):
    folder = Path(label_map).resolve().parent
    for candidate in (folder, folder.parent, folder.parent.parent):
        path = candidate / "dataset.json"
        if path.is_file():
            return path
    return None


def dataset_labels(path):
    """``{id: LabelInfo}`` from a dataset.json's ``labels``."""
    path = Path(path)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"not a readable JSON file: {exc}", path, "labels") from None
    labels = document.get("labels") if isinstance(document, dict) else None
    if not isinstance(labels, dict) or not labels:
        raise InputError("no 'labels' table", path, "labels")
    table = {}
    for key, value in labels.items():
        if isinstance(value, str) and key.strip().lstrip("-").isdigit():     # v1 / Decathlon
            label_id, name = int(key), value
        elif isinstance(value, int) and not isinstance(value, bool):        # v2
            label_id, name = value, key
        elif isinstance(value, list):                                        # v2 region
            if len(value) != 1 or not isinstance(value[0], int):
                continue
            label_id, name = value[0], key
        else:
            raise InputError(f"expected 'id': 'name' or 'name': id, got {key!r}: {value!r}",
                             path, f"labels.{key}")
        if label_id in table:
            raise InputError(f"label {label_id} appears twice", path, f"labels.{key}")
        table[label_id] = LabelInfo(name)
    table.pop(0, None)
    return table
