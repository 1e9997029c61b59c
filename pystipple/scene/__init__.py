"""Scene files: the model, loading and validation, building the surfaces, and a renderer."""

from .build import build_scene
from .loader import load_scene
from .model import Scene
from .to_renderer import scene_to_renderer

__all__ = ["Scene", "build_scene", "load_scene", "scene_to_renderer"]
