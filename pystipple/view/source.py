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


def build_renderer(source, progress=False, lod=None):
    """The Renderer ``pystipple render INPUT`` draws, with no other option given but ``lod``
    (``--lod``), for a path, a Mesh or a built Scene (``scene.pipeline``)."""
    from ..scene.options import RenderOptions
    from ..scene.pipeline import build_renderer as build

    return build(source, RenderOptions(progress=progress, lod=lod))


def _levels_in_background(source: "ViewSource", lod) -> "ViewSource":
    """Levels are built on threads of their own, so no frame waits for them.  Without
    ``--lod`` moving frames draw ``VIEW_LOD`` and still frames the full mesh (as
    ``render`` draws by default), and the large meshes' builds start now."""
    source.moving_lod_only = lod is None
    for actor in source.renderer.actors:
        actor.levels_in_background = True
        if lod is None and actor.property.lod is None:
            actor.property = actor.property.replace(lod=VIEW_LOD)
        actor.start_levels()
    return source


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
    """Build the renderer for ``input_path`` (mesh, scene or segmentation)."""
    from ..scene.pipeline import input_kind, load_scene_input

    path = Path(input_path)
    if not path.exists():
        raise InputError("no such file or folder", path)
    kind = input_kind(path)
    if kind == "mesh":
        renderer = build_renderer(path, progress=progress, lod=lod)
        return _levels_in_background(
            ViewSource(path, kind, renderer, None, {a.name: "context" for a in renderer.actors}),
            lod)
    scene = load_scene_input(path, progress=progress, build_hidden=True)
    return _levels_in_background(scene_source(path, kind, scene, progress, lod), lod)


def scene_source(path, kind, scene, progress=False, lod=None) -> ViewSource:
    """A ViewSource of a built scene: its renderer plus hidden actors for the structures it
    hides, in the scene's order (their tone is precomputed too)."""
    from ..render.actor import Actor
    from ..render.mapper import StippleMapper
    from ..render.tone import precompute

    if any(b.mesh is None for b in scene.built):  # hidden ones, not built for a picture
        from ..scene.build import build_scene

        scene = build_scene(scene, progress=progress, build_hidden=True)
    renderer = build_renderer(scene, progress=progress, lod=lod)
    shown = {a.name: a for a in renderer.actors}
    actors = []
    for built in scene.built:
        actor = shown.get(built.name)
        if actor is None:
            prop = built.property
            if lod is not None:  # as the pipeline sets the shown ones
                prop = prop.replace(lod=lod)
            actor = Actor(StippleMapper(built.mesh, prepared=built.prepared, terms=built.terms),
                          prop, built.name)
            actor.visible = False
        actors.append(actor)
    precompute([a for a in actors if a.name not in shown], progress=False)
    renderer.actors[:] = actors
    return ViewSource(Path(path), kind, renderer, scene, {s.name: s.role for s in scene.structures})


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
