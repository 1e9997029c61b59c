"""What the page draws, as JSON-ready data: a Renderer's actors, camera, light and texture,
the generated shaders each actor needs and its packed geometry (GL-free).

Everything a frame needs that the page cannot read off the renderer's rules is
decided here once, by the native code: the shader variants (``shader_defines``),
whether dots are discs, the cube-level settings and the constants of the
mapping.  The page runs the per-frame part (camera, inverse mapping, split and
merge, pass order, silhouettes) in float64 JavaScript.
"""

from __future__ import annotations

import base64
import json
from typing import TYPE_CHECKING, Any

import numpy as np

from ..extras import MissingExtra
from ..geometry.feature_lines import (CURVATURE_SMOOTHING, NORMAL_SMOOTHING,
                                       SUGGESTIVE_MIN_COSINE)
from ..render.camera import VIEWS
from ..render.cube_mapping import MIN_INTENSITY, TONE_TOLERANCE
from ..render.actor import AUTO_FACES_PER_PIXEL, AUTO_LOD, AUTO_MIN_FACES
from ..render.cube_size import CubeLevels
from ..render.lod import DEFAULT_HYSTERESIS
from ..render.lines import DEPTH_BIAS_PIXELS
from ..render.styles import ROUND_DOT_MIN_PX, shader_defines, uses_texture
from ..render.tone import ATTRIBUTE as TONE_ATTRIBUTE
from . import shaders
from .geometry import Packer, pack_mapper

if TYPE_CHECKING:
    from ..render.actor import Actor
    from ..render.camera import Camera
    from ..render.mapper import StippleMapper
    from ..render.tone import Tone
    from ..render.renderer import Renderer

# Normals the page makes from the triangles must match the native ones this closely
# (cosine); otherwise they are sent.
NORMAL_AGREEMENT = 1.0 - 1e-6


def _floats(values: Any) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)]


def camera_data(cam: Camera, auto_clipping: bool) -> dict[str, Any]:
    """A Camera as the page holds it (``pystipple view`` sends one per input)."""
    return {"position": _floats(cam.position), "focal_point": _floats(cam.focal_point),
            "view_up": _floats(cam.view_up), "view_angle": cam.view_angle,
            "orthographic": cam.orthographic, "parallel_scale": cam.parallel_scale,
            "near": cam.near, "far": cam.far, "auto_clipping": auto_clipping}


def _page_normals(local: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The normals ``figure.js`` makes: area-weighted over the drawn triangles."""
    from ..geometry.mesh import vertex_normals

    return vertex_normals(local, np.asarray(indices, dtype=np.int64).reshape(-1, 3))


def _levels(actor: Actor, texture_size: int) -> dict[str, Any]:
    screen, fixed, blend, start = actor.property.level_settings(texture_size)
    levels = CubeLevels(texture_screen_size=screen, fixed_cube_size=fixed, blend=blend,
                        start_cube_size=start)
    return {"texture_screen_size": levels.texture_screen_size,
            "split_ratio": levels.split_ratio, "merge_ratio": levels.merge_ratio,
            "blend_band": levels.blend_band, "fixed_cube_size": levels.fixed_cube_size,
            "octave": levels.octave_blend, "start_cube_size": levels.start_cube_size}


def _programs(renderer: Renderer, actor: Actor, table: dict[str, dict[str, str]]
              ) -> dict[str, str]:
    """The program keys of the actor's four variants: blend off/on x square/round dots."""
    prop = actor.property
    out = {}
    for blend in (False, True):
        for round_dots in (False, True):
            defines = shader_defines(prop.style, specular=prop.material.specular > 0.0,
                                     two_sided=prop.material.two_sided,
                                     orthographic=renderer.camera.orthographic, blend=blend,
                                     hit=prop.hit, tone=prop.tone, round_dots=round_dots)
            key = f"{prop.style}:{','.join(defines)}"
            table.setdefault(key, shaders.program(prop.style, defines))
            out[f"{int(blend)}{int(round_dots)}"] = key
    # the plain shaded page of the same geometry (the benchmark's stipple/shade ratio)
    defines = shader_defines("shade", specular=prop.material.specular > 0.0,
                             two_sided=prop.material.two_sided,
                             orthographic=renderer.camera.orthographic, tone=prop.tone)
    out["plain"] = f"shade:{','.join(defines)}"
    table.setdefault(out["plain"], shaders.program("shade", defines))
    return out


def _rest_texel(actor: Actor, texture_size: int) -> float | None:
    """A texel of the actor's finest cube at rest (object units), None if not drawn yet."""
    state = actor.last_state
    if state is None:
        return None
    size = min(state.cube_size, state.blend_cube_size or state.cube_size)
    return size / texture_size


def _mapper_geometry(mapper: StippleMapper, packer: Packer, tone: Tone | None,
                     texel: float | None) -> dict[str, Any]:
    """One mapper's packed geometry: positions relative to its anchor, its faces, its
    normals where the page would not make the same from the faces, its tone from shape."""
    local = mapper.mesh.vertices[mapper.vertex_order] - mapper.anchor
    native = np.asarray(mapper.vertex_data[:, 3:], dtype=np.float64)
    made = _page_normals(local, mapper.index_data)
    agree = np.einsum("ij,ij->i", native, made)
    send_normals = len(agree) > 0 and float(agree.min()) < NORMAL_AGREEMENT
    shape = mapper.tone_shape(tone) if tone is not None and tone.uses_shape else None
    out = pack_mapper(packer, local, mapper.index_data, native if send_normals else None,
                      shape, texel)
    out["closed"] = bool(mapper.closed)
    return out


def _detail(renderer: Renderer, actor: Actor, width: int, height: int, packer: Packer,
            texel: float | None, tone: Tone | None) -> dict[str, Any] | None:
    """The levels of detail the page picks from per frame (``render.lod``), or None where
    the native renderer would draw the full mesh only."""
    lod = actor.property.lod
    if lod is None or lod == "off":
        return None
    if lod == "auto" and actor.mapper.face_count < AUTO_MIN_FACES:
        return None  # auto never picks a level for it
    try:
        chain = renderer.levels.chain(actor)
    except MissingExtra:
        if lod == "auto":  # as natively: auto without the packages draws the full mesh
            return None
        raise
    return {"epsilon": lod, "auto_lod": AUTO_LOD, "auto_faces_per_pixel": AUTO_FACES_PER_PIXEL,
            "hysteresis": DEFAULT_HYSTERESIS, "errors": _floats(chain.errors),
            "faces": [int(f) for f in chain.face_counts],
            "geometry": [None] + [_mapper_geometry(renderer.levels.mapper(actor, k), packer,
                                                   tone, texel) for k in range(1, len(chain))]}


def actor_data(renderer: Renderer, actor: Actor, packer: Packer,
               programs: dict[str, dict[str, str]], width: int, height: int,
               tone: Tone | None = None) -> dict[str, Any]:
    """``actor_settings`` and the packed geometry (levels of detail included), with the
    tone attribute of ``tone`` (default: the actor's own, where it uses the shape terms)."""
    texture = actor.property.texture or renderer.texture
    tone = actor.property.tone if tone is None else tone
    texel = _rest_texel(actor, texture.size)
    return {**actor_settings(renderer, actor, programs),
            "geometry": _mapper_geometry(actor.mapper, packer, tone, texel),
            "detail": _detail(renderer, actor, width, height, packer, texel, tone)}


def actor_settings(renderer: Renderer, actor: Actor, programs: dict[str, dict[str, str]]
                   ) -> dict[str, Any]:
    """How the page draws ``actor``, all but its geometry; the program sources it needs
    are added to ``programs``.  ``pystipple view`` sends these anew on a panel change."""
    prop = actor.property
    mapper = actor.mapper
    texture = prop.texture or renderer.texture
    tone = prop.tone
    material = prop.material
    lines = prop.lines
    bounds = mapper.bounds
    return {
        "name": actor.name, "visible": actor.visible, "style": prop.style,
        "color": _floats(prop.color), "opacity": prop.opacity,
        "dot_opacity": prop.dot_opacity, "closed": bool(mapper.closed),
        "anchor": _floats(mapper.anchor), "bounds": [_floats(b) for b in bounds],
        "grid_origin": None if prop.grid_origin is None else _floats(prop.grid_origin),
        "material": {"ambient": material.ambient, "diffuse": material.diffuse,
                     "specular": material.specular, "shininess": material.shininess},
        "round_dots": {"shape": prop.dot_shape if uses_texture(prop.style) else "square",
                       "texture_screen_size": prop.texture_screen_size,
                       "fixed": prop.cube_size is not None},
        "texture_size": texture.size,
        "levels": _levels(actor, texture.size),
        "tone": None if tone is None else {"depth": tone.depth, "shape": tone.uses_shape},
        # every field of Lines (the page draws the kinds it has a twin of)
        "lines": None if lines is None else {
            **lines.as_dict(),
            "radius": 0.5 * float(np.linalg.norm(bounds[1] - bounds[0]))},
        "programs": _programs(renderer, actor, programs),
    }


def figure_data(renderer: Renderer, width: int, height: int,
                labels: list[dict[str, Any]] | None = None,
                tones: dict[str, Tone] | None = None) -> tuple[dict[str, Any], bytes]:
    """(data, payload): the page's data for ``renderer`` at ``width`` x ``height`` (its
    camera as it is now), JSON-ready, and the raw-deflated payload it points into
    (``data["payload"]`` names the sections: each actor's geometry and the programs).
    ``tones`` (name -> Tone) packs an actor's tone attribute for that tone rather than
    its own (``pystipple view``, whose panel turns tone on and off).

    Examples
    --------
    >>> import pystipple as ps, trimesh
    >>> from pystipple.geometry.mesh_files import from_trimesh
    >>> r = ps.Renderer(); r.add_actor(ps.Actor(from_trimesh(trimesh.creation.box())))
    >>> r.reset_camera()
    >>> data, payload = figure_data(r, 64, 64)
    >>> data["actors"][0]["geometry"]["faces"], len(payload) > 0
    (12, True)
    """
    textures: list[Any] = []  # each distinct tone texture once; actors name theirs by index
    programs: dict[str, dict[str, str]] = {}
    packer = Packer()
    actors = [actor_data(renderer, a, packer, programs, width, height,
                         (tones or {}).get(a.name)) for a in renderer.actors]
    for data_of, a in zip(actors, renderer.actors):
        t = a.property.texture or renderer.texture
        if not any(t is u for u in textures):
            textures.append(t)
        data_of["texture"] = next(k for k, u in enumerate(textures) if u is t)
    # The shader texts repeat each other (variants of two files): deflated with the geometry.
    shader_text = json.dumps({"programs": programs,
                              "line_program": shaders.line_program(renderer.camera.orthographic)},
                             separators=(",", ":"))
    data = {
        "format": 2, "title": renderer.title, "width": int(width), "height": int(height),
        "background": _floats(renderer.background),
        "camera": camera_data(renderer.camera, renderer.auto_clipping),
        "light": _floats(renderer.light.unit_direction()),
        "views": {name: {"direction": list(d), "view_up": list(u)}
                  for name, (d, u) in VIEWS.items()},
        "textures": [{"size": t.size,
                      "grey": base64.b64encode(np.ascontiguousarray(t.grey).tobytes())
                      .decode("ascii")} for t in textures],
        "constants": {"min_intensity": MIN_INTENSITY, "tone_tolerance": TONE_TOLERANCE,
                      "round_dot_min_px": ROUND_DOT_MIN_PX,
                      "depth_bias_pixels": DEPTH_BIAS_PIXELS,
                      "tone_attribute": TONE_ATTRIBUTE, "normal_smoothing": NORMAL_SMOOTHING,
                      "curvature_smoothing": CURVATURE_SMOOTHING,
                      "suggestive_min_cosine": SUGGESTIVE_MIN_COSINE},
        "shaders": packer.add(shader_text.encode("ascii")),
        "actors": actors,
        "labels": list(labels or []),
    }
    return data, packer.deflated()
