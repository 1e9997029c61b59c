"""Actor: a mapper (the prepared mesh) with a Property and its own cube levels across frames."""

import numpy as np

from ..geometry.mesh_files import as_mesh
from .cube_size import CubeLevels
from .mapper import StippleMapper
from .property import Property


class Actor:
    """One drawn object.  Pass a mesh (any ``as_mesh`` input) or a ``StippleMapper``
    to share: actors made from one mapper share its upload.

    The cube levels follow the frames this actor is drawn in; they start
    afresh when a new property changes what they are made from.
    """

    def __init__(self, mesh, property=None, name=None, **property_fields):
        if isinstance(mesh, StippleMapper):
            self.mapper = mesh
        else:
            self.mapper = StippleMapper(as_mesh(mesh))
        self.mesh = self.mapper.mesh
        self.name = name or self.mesh.name
        if property is not None and property_fields:
            raise TypeError("give either a Property or property fields, not both")
        self._levels = None
        self._levels_made_from = None
        self.property = property if property is not None else Property(**property_fields)
        self.visible = True
        self.last_state = None  # the CubeState of the last frame drawn

    @property
    def bounds(self):
        return self.mapper.bounds

    @property
    def center(self):
        return self.mapper.anchor

    def levels(self, texture_size):
        """The per-actor cube-level state, made anew when its settings change."""
        made_from = self._property.level_settings(texture_size)
        if self._levels is None or made_from != self._levels_made_from:
            screen_size, cube_size, blend, start = made_from
            self._levels = CubeLevels(texture_screen_size=screen_size, fixed_cube_size=cube_size,
                                      blend=blend, start_cube_size=start)
            self._levels_made_from = made_from
        return self._levels

    def reset_levels(self):
        """Forget the cube size, so the next frame sizes cubes afresh (inverse mapping)."""
        if self._levels is not None:
            self._levels.reset()

    @property
    def grid_shift(self):
        """Anchor minus grid origin: what the shader's cube offset is taken of."""
        origin = self._property.grid_origin
        return np.zeros(3) if origin is None else self.mapper.anchor - np.asarray(origin, float)

    def model_matrix(self):
        m = np.eye(4)
        m[:3, 3] = self.mapper.anchor
        return m

    def _get_property(self):
        return self._property

    def _set_property(self, value):
        if not isinstance(value, Property):
            raise TypeError(f"an actor's property must be a Property, got {type(value).__name__}")
        self._property = value

    # Defined last: inside the class body the name would hide the builtin.
    property = property(_get_property, _set_property, doc="The actor's Property (frozen).")
