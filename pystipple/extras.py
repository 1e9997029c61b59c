"""Optional dependencies: import one where a feature needs it, or say which extra brings it.

The core install renders meshes; reading volumes, building surfaces, VTK and
pyvista data and the benchmarks need an extra.  A missing one is one line
naming the pip command, and a pymeshlab wheel that cannot load its system
libraries names the Debian packages.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import PystippleError

# module -> (distribution on PyPI, extra that brings it)
MODULES = {
    "skimage": ("scikit-image", "volumes"),
    "pymeshlab": ("pymeshlab", "volumes"),
    "nibabel": ("nibabel", "volumes"),
    "mrcfile": ("mrcfile", "volumes"),
    "scipy": ("scipy", "volumes"),
    "nrrd": ("pynrrd", "volumes"),
    "pydicom": ("pydicom", "volumes"),
    "highdicom": ("highdicom", "volumes"),
    "fast_simplification": ("fast-simplification", "volumes"),
    "matplotlib": ("matplotlib", "bench"),
    "pyrender": ("pyrender", "bench"),
    "vtkmodules": ("vtk", "vtk"),  # the VTK wheel's packages
    "vtk": ("vtk", "vtk"),
    "pyvista": ("pyvista", "vtk"),
    "distributed": ("distributed", "cluster"),
    "tornado": ("tornado", "view"),
    "jupyter_rfb": ("jupyter_rfb", "notebook"),
    "IPython": ("ipython", "notebook"),  # jupyter_rfb's widgets bring it
}
# pymeshlab's wheel links these system libraries (Debian 12 package names).
PYMESHLAB_DEBIAN = "libgl1 libopengl0 libfontconfig1"


class MissingExtra(PystippleError, ImportError):
    """A feature needs an optional dependency that is not installed or cannot load."""


def require(module: str, feature: str) -> ModuleType:
    """Import ``module`` (a top-level name or a dotted submodule) for ``feature``."""
    top = module.split(".")[0]
    distribution, extra = MODULES[top]
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.split(".")[0] != top:
            raise
        raise MissingExtra(f"{feature} needs {distribution}: pip install 'pystipple[{extra}]'"
                           ) from None
    except (ImportError, OSError) as exc:
        if top == "pymeshlab":
            raise MissingExtra(f"{feature}: pymeshlab cannot load its system libraries ({exc}); "
                               f"apt-get install -y {PYMESHLAB_DEBIAN}") from None
        raise MissingExtra(f"{feature}: {distribution} is installed but fails to import ({exc})"
                           ) from None
