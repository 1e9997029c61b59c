"""The render model, GL-free: camera, light, properties, actors and the mapper that prepares
their meshes, cube levels, styles, the Renderer and the frames it plans, and the float64
twins of the shaders.  ``render.gl`` draws it."""

from .actor import Actor
from .camera import Camera
from .cube_size import CubeLevels, CubeState
from .frame import DrawRecord, Frame, LinePass, SurfaceDraw, SurfacePass
from .lighting import Light, Material
from .lines import Lines
from .mapper import StippleMapper
from .property import Property
from .renderer import Renderer
from .tone import Tone

__all__ = ["Actor", "Camera", "CubeLevels", "CubeState", "DrawRecord", "Frame", "Light",
           "LinePass", "Lines", "Material", "Property", "Renderer", "StippleMapper",
           "SurfaceDraw", "SurfacePass", "Tone"]
