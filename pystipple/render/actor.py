"""Actor = mesh (through its mapper) + property (style, colour, opacity, texture)."""

import math
from dataclasses import dataclass, field

import numpy as np

from .cube_mapping import HITS
from .cube_size import CubeLevels
from ..errors import InputError
from .lighting import Material
from .gl.mapper import StippleMapper
from ..geometry.mesh_files import as_mesh
from .gl.stipple_program import STYLES
from ..texture.tone_texture import ToneTexture


@dataclass
class Property:
    """How an actor looks.  Colours and opacities lie in [0, 1]."""

    style: str = "stipple"
    color: tuple = (1.0, 1.0, 1.0)
    opacity: float = 1.0
    dot_opacity: float = 1.0
    material: Material = field(default_factory=Material)
    texture: ToneTexture = None  # None: the renderer's texture
    texture_screen_size: float = None  # T_s in pixels; None: one texel per pixel
    cube_size: float = None  # fixed cube edge in object units; None: automatic
    blend: bool = True  # blend levels near a split or merge; "octave": see cube_size
    grid_origin: tuple = None  # where the cube grid starts; None: the mesh's anchor
    hit: str = "clamp"  # a hit beyond the cube side: "clamp" (the paper) or "wrap" (no bars)

    def __post_init__(self):
        if self.style not in STYLES:
            raise InputError(f"unknown style {self.style!r}; use one of {', '.join(STYLES)}",
                             "property", "style")
        color = tuple(float(c) for c in self.color)
        if len(color) != 3 or not all(0.0 <= c <= 1.0 for c in color):
            raise InputError(f"expected three values in [0, 1], got {self.color}", "property", "color")
        self.color = color
        for name in ("opacity", "dot_opacity"):
            value = float(getattr(self, name))
            if not 0.0 <= value <= 1.0:
                raise InputError(f"must lie in [0, 1], got {value}", "property", name)
            setattr(self, name, value)
        if self.hit not in HITS:
            raise InputError(f"unknown hit rule {self.hit!r}; use one of {', '.join(HITS)}",
                             "property", "hit")
        for name in ("texture_screen_size", "cube_size"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise InputError(f"must be a positive number, got {value}", "property", name)

    @property
    def translucent(self):
        if self.style == "shade":
            return self.opacity < 1.0
        return self.opacity < 1.0 or self.dot_opacity < 1.0


class Actor:
    """A mesh with a property and its own cube-level state across frames."""

    def __init__(self, mesh, property=None, name=None, **property_fields):
        self.mesh = as_mesh(mesh)
        self.name = name or self.mesh.name
        if property is not None and property_fields:
            raise TypeError("give either a Property or property fields, not both")
        self.property = property if property is not None else Property(**property_fields)
        self.mapper = StippleMapper(self.mesh)
        self.visible = True
        self._levels = None
        self.last_state = None  # the CubeState of the last frame drawn

    @property
    def bounds(self):
        return self.mapper.bounds

    @property
    def center(self):
        return self.mapper.anchor

    def levels(self, texture_size):
        """The per-actor cube-level state, made on first use."""
        prop = self.property
        if self._levels is None:
            self._levels = CubeLevels(texture_screen_size=prop.texture_screen_size or float(texture_size),
                                      fixed_cube_size=prop.cube_size, blend=prop.blend)
        return self._levels

    def reset_levels(self):
        """Forget the cube size, so the next frame sizes cubes afresh (inverse mapping)."""
        if self._levels is not None:
            self._levels.reset()

    @property
    def grid_shift(self):
        """Anchor minus grid origin: what the shader's cube offset is taken of."""
        origin = self.property.grid_origin
        return np.zeros(3) if origin is None else self.mapper.anchor - np.asarray(origin, float)

    def model_matrix(self):
        m = np.eye(4)
        m[:3, 3] = self.mapper.anchor
        return m
