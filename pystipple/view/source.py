"""The viewer's input: the Renderer ``render`` would draw for it, every structure, and its scene tables.

A mesh, a scene file or a segmentation, as ``pystipple render`` takes them.
The structures a scene hides get actors too (hidden), so the panel can show
them without building anything.  ``scene_table`` is the input as a scene
file's tables, which ``view.saving`` turns into the saved view.
"""

from __future__ import annotations

import argparse
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError


def build_renderer(input_path, progress=False):
    """The Renderer ``pystipple render INPUT`` draws, with no other option given.

    The one call into the command line's builder; it becomes
    ``pystipple.scene.pipeline.build_renderer`` when that lands.
    """
    from ..cli.input_options import build_renderer as build

    options = argparse.Namespace(
        input=str(input_path), texture=None, style=None, color=None, opacity=None, hit=None,
        texture_screen_size=None, cube_size=None, dots=None, lines=None, crease_angle=None,
        line_width=None, line_color=None, tone=None, azimuth=0.0, elevation=0.0, ortho=False,
        no_progress=not progress)
    return build(options)


@dataclass
class ViewSource:
    """``renderer`` holds one actor per structure, in the scene's order; ``scene`` is the
    loaded scene (None for a mesh); ``roles`` maps names to focus/context."""

    path: Path
    kind: str                 # "mesh", "scene" or "segmentation"
    renderer: object
    scene: object
    roles: dict

    @property
    def title(self) -> str:
        return (self.scene.title if self.scene is not None and self.scene.title
                else self.path.stem)

    def scene_table(self, save_path) -> dict:
        """The input as a scene file's tables, with paths that hold from ``save_path``'s folder."""
        save_dir = Path(save_path).resolve().parent
        if self.kind == "scene":
            table = tomllib.loads(self.path.read_text(encoding="utf-8"))
            _move_paths(table, self.path.resolve().parent, save_dir)
            return table
        if self.kind == "segmentation":
            from ..scene.starter import starter_scene

            return tomllib.loads(starter_scene(self.path, save_path)[0])
        actor = self.renderer.actors[0]
        prop = actor.property
        return {"title": self.path.stem,
                "structure": [{"name": actor.name, "mesh": _relative(self.path, save_dir),
                               "role": "context", "style": prop.style,
                               "color": list(prop.color), "opacity": prop.opacity,
                               "dot_opacity": prop.dot_opacity, "dots": prop.dot_shape}]}


def open_source(input_path, progress=False) -> ViewSource:
    """Build the renderer for ``input_path`` (mesh, scene or segmentation)."""
    from ..scene.starter import default_scene, is_segmentation

    path = Path(input_path)
    if not path.exists():
        raise InputError("no such file or folder", path)
    renderer = build_renderer(path, progress=progress)
    if path.suffix.lower() == ".toml" or is_segmentation(path):
        from ..scene import load_scene

        kind = "segmentation" if is_segmentation(path) else "scene"
        scene = default_scene(path) if kind == "segmentation" else load_scene(path)
        _add_hidden(renderer, scene, progress)
        roles = {s.name: s.role for s in scene.structures}
    else:
        kind, scene = "mesh", None
        roles = {a.name: "context" for a in renderer.actors}
    return ViewSource(path, kind, renderer, scene, roles)


def _add_hidden(renderer, scene, progress):
    """Actors for the structures the scene hides, in the scene's order (built from the cache)."""
    if all(s.visible for s in scene.structures):
        return
    from ..render.actor import Actor
    from ..render.tone import precompute
    from ..scene import build_scene

    built = {b.name: b for b in build_scene(scene, progress=progress).built}
    shown = {a.name: a for a in renderer.actors}
    actors = []
    for spec in scene.structures:
        if spec.name in shown:
            actors.append(shown[spec.name])
        else:
            actor = Actor(built[spec.name].mesh, spec.property, spec.name)
            actor.visible = False
            actors.append(actor)
    precompute([a for a in actors if a.name not in shown], progress=False)
    renderer.actors[:] = actors


def _relative(path, folder) -> str:
    try:
        return Path(os.path.relpath(Path(path).resolve(), folder)).as_posix()
    except ValueError:  # another drive
        return Path(path).resolve().as_posix()


def _move_paths(table, old_dir, new_dir):
    """Relative file names in a scene's tables, rewritten from ``old_dir`` to ``new_dir``."""
    if old_dir == new_dir:
        return

    def moved(value):
        if not isinstance(value, str) or Path(value).is_absolute():
            return value
        old = old_dir / Path(value).expanduser()
        return _relative(old, new_dir) if old.exists() else value  # data-set names stay

    for volume in (table.get("volumes") or {}).values():
        if isinstance(volume, dict):
            for key in ("source", "labels"):
                if key in volume:
                    volume[key] = moved(volume[key])
    for structure in table.get("structure") or []:
        if isinstance(structure, dict) and "mesh" in structure:
            structure["mesh"] = moved(structure["mesh"])
