"""Saving the view as a scene file: the input's tables with the camera and the panel's settings.

For a scene the file is a copy of it, changed where the view changed it; a
mesh or a segmentation gets a new scene.  ``pystipple render SAVED`` draws
the still frame the viewer showed.  A file is never overwritten: the next
free name (``NAME-2.toml``, ...) is taken, and the link that makes the file
appear fails rather than replace one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..errors import InputError
from ..files.atomic import check_output_path
from ..scene.writer import scene_text

MAX_NUMBERED = 10_000


def default_save_path(input_path) -> Path:
    """``NAME-view.toml`` beside the input (a file or a folder)."""
    path = Path(input_path).resolve()
    name = path.name.split(".")[0] or "view"
    return path.parent / f"{name}-view.toml"


def check_save_path(path) -> Path:
    path = check_output_path(Path(path))
    if path.suffix.lower() != ".toml":
        raise InputError("a scene file's name ends in .toml", path, "--save")
    return path


def candidates(path: Path):
    """``path``, then ``NAME-2.toml``, ``NAME-3.toml``, ... beside it."""
    yield path
    for k in range(2, MAX_NUMBERED):
        yield path.with_name(f"{path.stem}-{k}{path.suffix}")


def write_new_file(path, text: str, check=None) -> Path:
    """Write ``text`` to the first free name of ``candidates(path)``, all or nothing;
    an existing file is never replaced.  ``check(temporary path)`` may refuse the text
    before the file appears.  Returns the name written."""
    path = check_save_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)
        if check is not None:
            check(Path(tmp))
        for name in candidates(path):
            try:
                os.link(tmp, name)  # fails if the name exists: nothing is overwritten
            except FileExistsError:
                continue
            return name
        raise InputError(f"{MAX_NUMBERED} numbered files exist already", path, "--save")
    finally:
        os.unlink(tmp)


def lines_table(lines):
    """A structure's ``lines`` as the scene file holds them: every field of ``Lines``."""
    return False if lines is None else lines.table()


def tone_table(tone):
    if tone is None:
        return False
    return {"ao": tone.ao, "curvature": tone.curvature, "depth": tone.depth}


def view_table(source, save_path, state, renderer) -> dict:
    """The scene file's tables for ``state`` drawn by ``renderer`` (its actors at rest)."""
    table = source.scene_table(save_path)
    table["background"] = list(renderer.background)
    if getattr(renderer, "labels", False):
        table["labels"] = True
    table["camera"] = state.camera.table()
    table["light"] = {"direction": list(renderer.light.direction)}
    rows = {s.get("name"): s for s in table.get("structure", []) if isinstance(s, dict)}
    for actor in renderer.actors:
        row, prop = rows[actor.name], actor.property
        row["visible"] = bool(actor.visible)
        row["style"] = prop.style
        row["opacity"] = prop.opacity
        row["lines"] = lines_table(prop.lines)
        row["tone"] = tone_table(prop.tone)
        for key in ("texture_screen_size", "blend", "start_cube_size"):
            value = getattr(prop, key)
            if value is None:
                row.pop(key, None)
            else:
                row[key] = value
    return table


def save_view(source, save_path, state, renderer) -> Path:
    """Write the view as a new scene file at ``save_path`` (or the next free name);
    the text is checked by loading it before the file appears."""
    from ..scene.loader import load_scene

    header = (f"Saved by 'pystipple view' from {Path(source.path).name}; "
              f"'pystipple render THIS_FILE' draws the view at rest.")
    text = scene_text(view_table(source, save_path, state, renderer), header)
    return write_new_file(save_path, text, check=load_scene)
