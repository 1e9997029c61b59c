"""The viewer's input: the Renderer ``render`` would draw for it, every structure, and its scene tables.

A mesh, a scene file or a segmentation, as ``pystipple render`` takes them.
The structures a scene hides get actors too (hidden), so the panel can show
them without building anything.  ``scene_table`` is the input as a scene
file's tables, which ``view.saving`` turns into the saved view.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError

if TYPE_CHECKING:
    from ..render.renderer import Renderer
    from ..scene.model import Scene


VIEW_LOD = "auto"  # the viewer's levels of detail when --lod is not given (moving frames)


def view_renderer(source, progress=False, lod=None):
    """``(scene, renderer)`` the viewer draws for ``source`` (a path, a Mesh or a Scene):
    ``render``'s road (``scene.pipeline``) with ``--lod`` alone, every structure built
    (the hidden ones get hidden actors, so the panel can show them), and levels of detail
    built on a thread of their own, so no frame waits for them.  Without ``--lod`` moving
    frames draw ``VIEW_LOD`` and still frames the full mesh (as ``render`` draws by
    default), and the large meshes' builds start now."""
    from ..render.level_service import LevelService
    from ..scene.options import RenderOptions
    from ..scene.pipeline import build, load_input, override, to_renderer

    groups = RenderOptions(progress=progress, lod=lod).groups
    scene = override(load_input(source, groups), groups)
    if lod is None:
        scene = scene.with_properties(
            lambda prop: prop if prop.lod is not None else prop.replace(lod=VIEW_LOD))
    scene = build(scene, groups, build_hidden=True)
    renderer, _ = to_renderer(scene, groups, LevelService(background=True, progress=False),
                              hidden=True)
    for actor in renderer.actors:
        renderer.levels.start(actor)
    return scene, renderer


@dataclass
class ViewSource:
    """``renderer`` holds one actor per structure, in the scene's order; ``scene`` is the
    loaded scene (None for a mesh); ``roles`` maps names to focus/context."""

    path: Path
    kind: str                 # "mesh", "scene" or "segmentation"
    renderer: Renderer
    scene: Scene | None
    roles: dict
    moving_lod_only: bool = False  # still frames draw the full mesh (the viewer's default LOD)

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


def open_source(input_path, progress=False, lod=None) -> ViewSource:
    """The viewer's source for ``input_path`` (mesh, scene or segmentation)."""
    from ..scene.pipeline import input_kind

    path = Path(input_path)
    if not path.exists():
        raise InputError("no such file or folder", path)
    kind = input_kind(path)
    scene, renderer = view_renderer(path, progress, lod)
    if kind == "mesh":
        return ViewSource(path, kind, renderer, None, {a.name: "context" for a in renderer.actors},
                          moving_lod_only=lod is None)
    return ViewSource(path, kind, renderer, scene, {s.name: s.role for s in scene.structures},
                      moving_lod_only=lod is None)


def scene_source(path, kind, scene, progress=False, lod=None) -> ViewSource:
    """A ViewSource of a loaded or built scene (``view_renderer``)."""
    scene, renderer = view_renderer(scene, progress, lod)
    return ViewSource(Path(path), kind, renderer, scene, {s.name: s.role for s in scene.structures},
                      moving_lod_only=lod is None)


def mesh_source(mesh, progress=False, lod=None) -> ViewSource:
    """A ViewSource of a Mesh in memory (``view_renderer``)."""
    _, renderer = view_renderer(mesh, progress, lod)
    return ViewSource(Path(mesh.name or "mesh"), "mesh", renderer, None,
                      {a.name: "context" for a in renderer.actors}, moving_lod_only=lod is None)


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
