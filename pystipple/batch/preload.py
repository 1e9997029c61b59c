"""What a local worker needs before its first case, imported once by the pool's fork server.

Workers are forked from a server process that has imported these, so each
starts in milliseconds instead of importing NumPy and pystipple again.  trimesh
is left out: with SciPy and networkx its import is most of a second, which every
batch waited for, and binary STL and PLY cases are read without it
(``geometry.binary_meshes``); other files import it in the worker that reads
them.  Nothing here may import
OpenGL or make a thread: PyOpenGL binds its platform at import, and each
worker chooses its own (osmesa or egl) when it makes its context; a forked
process keeps only the thread that forked.
"""

import numpy  # noqa: F401
import PIL.Image  # noqa: F401
import PIL.PngImagePlugin  # noqa: F401

from ..geometry import binary_meshes, mesh_files  # noqa: F401
from ..render import actor, mapper, property, renderer, tone  # noqa: F401
from ..scene import loader, options, pipeline  # noqa: F401
from ..texture import tone_texture  # noqa: F401
from . import frames, tasks  # noqa: F401
