"""Scenes and inputs: the scene model and files, building surfaces, the input-format checks,
the render options, and the pipeline that turns an input plus options into a Renderer."""

from .build import build_scene
from .loader import load_scene
from .model import Scene
from .options import RenderOptions
from .pipeline import build_renderer
from .to_renderer import scene_to_renderer

__all__ = ["RenderOptions", "Scene", "build_renderer", "build_scene", "load_scene",
           "scene_to_renderer"]
