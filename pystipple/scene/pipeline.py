"""The pipeline: an input (mesh, scene or segmentation) plus RenderOptions -> a Renderer.

The one way from an input to a renderer, used by the command line, batch
workers, the VTK plugin and the viewer.  A mesh becomes one actor; a
scene file is loaded and its surfaces built (cached on disk); a
segmentation is drawn with the starter scene ``pystipple scene init``
writes.  The options then dress every structure (style, lines, tone,
texture, cube size) and turn the camera.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ..files.formats import input_format
from ..geometry.mesh import Mesh
from ..render.lines import Lines
from ..render.renderer import Renderer
from ..render.tone import Tone
from .model import BuildStages, Scene
from .options import OptionGroups, RenderOptions, StyleOverrides

if TYPE_CHECKING:
    from ..render.level_service import LevelService

RENDERED_KINDS = ("mesh", "scene", "segmentation")


def input_kind(path: str | os.PathLike[str]) -> str:
    """``mesh``, ``scene`` or ``segmentation``: what ``path`` is, or a one-line error."""
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .starter import is_segmentation

    given = Path(path)
    fmt = input_format(given, RENDERED_KINDS + ("volume",))
    if fmt is not None and fmt.kind == "volume":
        return "segmentation"  # a label map in a volume format (MRC), read as scene init does
    if fmt is None:
        if is_segmentation(given):
            return "segmentation"  # a folder: its reader says what is wrong with it
        # start-up: on the path of every command
        from ..volumes.dicom_study import undrawn_file_error

        error = undrawn_file_error(given)  # a DICOM file of another kind, or a broken one
        if error is not None:
            raise error
        from ..files.formats import INPUT_FORMATS  # start-up: on the path of every command

        known = ", ".join(dict.fromkeys(s for f in INPUT_FORMATS if f.kind in RENDERED_KINDS
                                        for s in f.suffixes))
        raise InputError(f"not a mesh, scene or segmentation ({known}, or a folder of masks)",
                         given)
    return fmt.kind


def load_scene_input(path: str | os.PathLike[str], progress: bool = True,
                     build_hidden: bool = False, spacing: tuple[float, ...] | None = None,
                     series: str | None = None) -> Scene:
    """The built scene of a scene file or of a segmentation (its starter scene); hidden
    structures are built only with ``build_hidden`` (a viewer that can show them).
    ``spacing`` and ``series`` say how a segmentation is read (a scene states them per
    volume)."""
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .build import build_scene
    from .loader import load_scene
    from .starter import default_scene

    given = Path(path)
    if input_kind(given) == "segmentation":
        scene = default_scene(given, spacing=spacing, series=series)
    else:
        if spacing is not None or series is not None:
            raise InputError("--spacing and --series apply to a segmentation; a scene states "
                             "them per volume", given)
        scene = load_scene(given)
    return build_scene(scene, progress=progress, build_hidden=build_hidden)


class RendererAndStages(tuple[Renderer, BuildStages]):
    """``(Renderer, BuildStages)``, what ``build_renderer`` returns.  For one release the
    pair also answers as its Renderer, with a warning: ``build_renderer`` returned the
    Renderer alone before."""

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        warnings.warn("build_renderer returns (renderer, stages) now: unpack it, "
                      "renderer, stages = build_renderer(...)", DeprecationWarning,
                      stacklevel=2)
        return getattr(self[0], name)

    def __setattr__(self, name: str, value: Any) -> None:
        warnings.warn("build_renderer returns (renderer, stages) now: unpack it, "
                      "renderer, stages = build_renderer(...)", DeprecationWarning,
                      stacklevel=2)
        setattr(self[0], name, value)


def build_renderer(source: str | os.PathLike[str] | Mesh | Scene,
                   options: RenderOptions | OptionGroups | None = None) -> RendererAndStages:
    """``(Renderer, BuildStages)`` for an input drawn with ``options``: load -> override ->
    build -> to_renderer, the one road from an input to a renderer (the command line,
    batch, the viewer and ``pystipple.render`` take it).

    The option groups (``RenderOptions.groups``) are applied to the structure specs
    before anything is built, so the renderer comes out whole: nothing is patched after.

    Parameters
    ----------
    source : str, path, Mesh or Scene
        A mesh file, a scene file or a segmentation (drawn with its starter scene), a
        ``Mesh`` (one structure), or a ``Scene`` (built or not).
    options : RenderOptions or OptionGroups, optional
        How to draw it: the command line's flat record or its typed groups; default
        ``RenderOptions()`` (the input's own settings).

    Returns
    -------
    (Renderer, BuildStages)
        The renderer, one actor per drawn structure (draw it with an ``OffscreenWindow``
        or ``output.write.render_to_file``), and the seconds its build spent per stage.
        For one release the pair also answers as its Renderer, with a warning.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> ball = ps.as_mesh(trimesh.creation.icosphere(subdivisions=2), name="ball")
    >>> renderer, stages = ps.build_renderer(ball, ps.RenderOptions(style="shade",
    ...                                                            azimuth=30.0))
    >>> [(a.name, a.property.style) for a in renderer.actors], stages.built
    ([('ball', 'shade')], 0)
    """
    groups = options if isinstance(options, OptionGroups) else (options or RenderOptions()).groups
    scene = override(load_input(source, groups), groups)
    scene = build(scene, groups)
    renderer, stages = to_renderer(scene, groups)
    return RendererAndStages((renderer, stages))


def load_input(source: str | os.PathLike[str] | Mesh | Scene, groups: OptionGroups) -> Scene:
    """Load: the Scene of ``source``, not built.  A mesh (a file or in memory) is a
    one-structure scene; a segmentation its starter scene (read with the input group's
    spacing and series); a Scene is taken as it is."""
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .loader import load_scene
    from .starter import default_scene

    if isinstance(source, Scene):
        return source
    if isinstance(source, Mesh):
        return mesh_scene(source, groups.style)
    path = Path(source)
    kind = input_kind(path)
    if kind == "mesh":
        return mesh_scene(path, groups.style)
    if groups.style.color is not None or groups.style.opacity is not None:
        raise InputError("--color and --opacity apply to a mesh; a scene sets them per "
                         "structure", path)
    if kind == "segmentation":
        return default_scene(path, spacing=groups.input.spacing, series=groups.input.series)
    if groups.input.given:
        raise InputError("--spacing and --series apply to a segmentation; a scene states "
                         "them per volume", path)
    return load_scene(path)


def mesh_scene(mesh: Mesh | str | os.PathLike[str], style: StyleOverrides) -> Scene:
    """A bare mesh as a one-structure scene: its file (or, in memory, its surface, built
    already), white stipples unless ``style`` says otherwise, seen from the front as
    scenes are (the mesh is taken as LPS)."""
    # start-up: on the path of every command
    from ..geometry.mesh_files import check_readable
    from ..render.property import Property
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .model import BuildStages, BuiltStructure, StructureSpec

    prop = Property(color=style.color or (1.0, 1.0, 1.0),
                    opacity=1.0 if style.opacity is None else style.opacity)
    if isinstance(mesh, Mesh):
        spec = StructureSpec(mesh.name, property=prop)
        return Scene(Path(mesh.name), title=mesh.name, structures=[spec],
                     built=[BuiltStructure(spec, mesh)], stages=BuildStages())
    path = check_readable(mesh)  # one line naming the file, before any key or read
    spec = StructureSpec(path.stem, property=prop, mesh=path)
    return Scene(path, title=path.stem, structures=[spec])


def override(scene: Scene, groups: OptionGroups) -> Scene:
    """Override: ``scene`` with the per-structure option groups (style, texture, lines,
    tone, level of detail) applied to every structure spec, and the labels switch."""
    scene = scene.with_properties(groups.restyle)
    if groups.output.labels is not None:
        scene = replace(scene, labels=groups.output.labels)
    return scene


def build(scene: Scene, groups: OptionGroups, build_hidden: bool = False) -> Scene:
    """Build: the surfaces of ``scene`` (``build_scene``; a built scene as it is), those of
    hidden structures too with ``build_hidden`` (a viewer that can show them)."""
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .build import build_scene

    if scene.stages is not None and (not build_hidden or all(b.mesh is not None
                                                             for b in scene.built)):
        return scene
    return build_scene(scene, progress=groups.output.progress, build_hidden=build_hidden)


def to_renderer(scene: Scene, groups: OptionGroups, levels: LevelService | None = None,
                hidden: bool = False) -> tuple[Renderer, BuildStages]:
    """To renderer: the Renderer of a built ``scene`` (``scene_to_renderer``) with the
    camera turned and the tone precomputed, and the build's stages with the seconds
    spent on the lines' and tone's terms per vertex.  ``levels``: the renderer's
    level-of-detail service (default: one that builds when a frame needs it);
    ``hidden``: hidden structures get actors too, hidden (the viewer's panel)."""
    # start-up: on the path of every command
    from ..render.level_service import LevelService
    from ..render.tone import precompute
    from ..texture.tone_texture import ToneTexture
    # circle: it loads pystipple.scene, whose __init__ imports this one
    from .to_renderer import scene_to_renderer

    texture = ToneTexture.load(groups.texture.image) if groups.texture.image else None
    # a bar on a terminal only, and never when progress is off (the levels' build too)
    progress = None if groups.output.progress else False
    renderer = scene_to_renderer(scene, texture=texture,
                                 levels=levels or LevelService(progress=progress),
                                 camera=groups.camera, hidden=hidden)
    start = time.perf_counter()
    precompute(renderer.actors, progress=progress)
    assert scene.stages is not None  # built
    return renderer, replace(scene.stages, lines_and_tone=time.perf_counter() - start)


def line_settings(options: RenderOptions, current: Lines | None) -> Lines | None:
    """The Lines a structure gets (``LineOptions.apply``)."""
    return options.groups.lines.apply(current)


def tone_settings(options: RenderOptions, current: Tone | None) -> Tone | None:
    """The Tone a structure gets (``ToneOptions.apply``)."""
    return options.groups.tone.apply(current)


def structure_settings(renderer: Renderer) -> dict[str, dict[str, dict[str, Any] | None]]:
    """The line and tone settings each structure was drawn with (``--json``)."""
    return {"line_settings": {a.name: a.property.lines.describe() if a.property.lines else None
                              for a in renderer.actors},
            "tone_settings": {a.name: a.property.tone.describe() if a.property.tone else None
                              for a in renderer.actors}}
