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
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..files.formats import input_format
from ..geometry.mesh import Mesh
from ..render.lines import Lines
from ..render.renderer import Renderer
from ..render.tone import Tone
from .model import Scene
from .options import RenderOptions

RENDERED_KINDS = ("mesh", "scene", "segmentation")


def input_kind(path: str | os.PathLike[str]) -> str:
    """``mesh``, ``scene`` or ``segmentation``: what ``path`` is, or a one-line error."""
    from .starter import is_segmentation

    given = Path(path)
    fmt = input_format(given, RENDERED_KINDS + ("volume",))
    if fmt is not None and fmt.kind == "volume":
        return "segmentation"  # a label map in a volume format (MRC), read as scene init does
    if fmt is None:
        if is_segmentation(given):
            return "segmentation"  # a folder: its reader says what is wrong with it
        from ..volumes.dicom_study import undrawn_file_error

        error = undrawn_file_error(given)  # a DICOM file of another kind, or a broken one
        if error is not None:
            raise error
        from ..files.formats import INPUT_FORMATS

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


def build_renderer(source: str | os.PathLike[str] | Mesh | Scene,
                   options: RenderOptions | None = None) -> Renderer:
    """A ``Renderer`` for an input with ``options`` applied, the camera fitted, turned and
    zoomed, and tone precomputed: the one road from an input to a renderer (the command
    line, batch, the viewer and ``pystipple.render`` take it).

    Parameters
    ----------
    source : str, path, Mesh or Scene
        A mesh file, a scene file or a segmentation (drawn with its starter scene), a
        ``Mesh`` (one structure), or a built ``Scene``.
    options : RenderOptions, optional
        How to draw it; default ``RenderOptions()`` (the input's own settings).

    Returns
    -------
    Renderer
        One actor per drawn structure; draw it with an ``OffscreenWindow`` or
        ``output.write.render_to_file``.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> ball = ps.as_mesh(trimesh.creation.icosphere(subdivisions=2), name="ball")
    >>> renderer = ps.build_renderer(ball, ps.RenderOptions(style="shade", azimuth=30.0))
    >>> [(a.name, a.property.style) for a in renderer.actors]
    [('ball', 'shade')]
    """
    from ..render.actor import Actor
    from ..render.property import Property
    from ..render.styles import DEFAULT_DOT_SHAPE, DEFAULT_HIT
    from ..texture.tone_texture import ToneTexture

    options = options or RenderOptions()
    texture = ToneTexture.load(options.texture) if options.texture else None
    scene = None
    if isinstance(source, Scene):
        scene = source
    elif not isinstance(source, Mesh):
        path = Path(source)
        if input_kind(path) != "mesh":
            if options.color is not None or options.opacity is not None:
                raise InputError("--color and --opacity apply to a mesh; a scene sets them per "
                                 "structure", path)
            scene = load_scene_input(path, progress=options.progress,
                                     spacing=options.spacing, series=options.series)
    if scene is not None:
        from .to_renderer import scene_to_renderer

        if options.style:
            scene = scene.with_style(options.style)
        renderer = scene_to_renderer(scene)
        renderer.stages = scene.stages.as_dict() if scene.stages else {}  # for --json
        if texture is not None:
            renderer.texture = texture
        changes: dict[str, Any] = {name: getattr(options, name)
                   for name in ("hit", "texture_screen_size", "cube_size")
                   if getattr(options, name)}
        if options.dots:
            changes["dot_shape"] = options.dots
        if options.lod is not None:
            changes["lod"] = options.lod
        for actor in renderer.actors:
            prop = actor.property.replace(**changes) if changes else actor.property
            actor.property = prop.replace(lines=line_settings(options, prop.lines),
                                          tone=tone_settings(options, prop.tone))
        if options.ortho and not renderer.camera.orthographic:
            renderer.camera.orthographic = True
    else:
        from ..geometry.mesh_files import read_mesh

        if isinstance(source, Mesh):
            mesh, name = source, source.name
        else:
            assert not isinstance(source, Scene)  # a scene is drawn above
            mesh, name = read_mesh(source), Path(source).stem
        prop = Property(style=options.style or "stipple",
                        color=options.color or (1.0, 1.0, 1.0),
                        opacity=1.0 if options.opacity is None else options.opacity,
                        texture_screen_size=options.texture_screen_size,
                        cube_size=options.cube_size, hit=options.hit or DEFAULT_HIT,
                        dot_shape=options.dots or DEFAULT_DOT_SHAPE, lod=options.lod,
                        lines=line_settings(options, None), tone=tone_settings(options, None))
        renderer = Renderer(texture=texture)
        renderer.title = name
        renderer.add_actor(Actor(mesh, prop, name=name))
        renderer.camera.orthographic = options.ortho
        # a mesh is taken as LPS, as scenes are, and seen from the front like them
        renderer.camera.look_from()
        renderer.reset_camera()
    import time

    from ..render.tone import precompute

    start = time.perf_counter()
    # a bar on a terminal only, and never when progress is off
    precompute(renderer.actors, progress=None if options.progress else False)
    for actor in renderer.actors:  # the levels of detail's build, likewise
        actor.progress = None if options.progress else False
    if hasattr(renderer, "stages"):
        renderer.stages["lines_and_tone"] = round(time.perf_counter() - start, 3)
    renderer.camera.azimuth(options.azimuth)
    renderer.camera.elevation(options.elevation)
    renderer.camera.zoom(options.zoom)
    if options.labels is not None:
        renderer.labels = options.labels
    return renderer


def line_settings(options: RenderOptions, current: Lines | None) -> Lines | None:
    """The Lines a structure gets: ``lines`` replaces ``current``, the other line options
    adjust whatever lines it has."""
    lines = current
    if options.lines is not None:
        lines = Lines.from_kinds(options.lines, crease_angle=options.crease_angle,
                                 through=current.through if current is not None else False)
    elif options.crease_angle is not None and lines is not None:
        lines = lines.replace(crease_angle=options.crease_angle)
    if lines is None:
        if options.lines is None and (options.crease_angle or options.line_width
                                      or options.line_color):
            raise InputError("needs --lines (or a scene with lines)",
                             "--crease-angle" if options.crease_angle else
                             "--line-width" if options.line_width else "--line-color")
        return None
    changes: dict[str, Any] = {}
    if options.line_width is not None:
        changes["width"] = options.line_width
    if options.line_color is not None:
        changes["color"] = options.line_color
    return lines.replace(**changes) if changes else lines


def tone_settings(options: RenderOptions, current: Tone | None) -> Tone | None:
    """The Tone a structure gets: ``tone`` replaces ``current``; False removes it."""
    if options.tone is None:
        return current
    return options.tone or None


def structure_settings(renderer: Renderer) -> dict[str, dict[str, dict[str, Any] | None]]:
    """The line and tone settings each structure was drawn with (``--json``)."""
    return {"line_settings": {a.name: a.property.lines.describe() if a.property.lines else None
                              for a in renderer.actors},
            "tone_settings": {a.name: a.property.tone.describe() if a.property.tone else None
                              for a in renderer.actors}}
