"""Which GL platform this process binds PyOpenGL to, and which context is current.

PyOpenGL binds its platform at its first import, so the choice is read
once, here, before anything imports ``OpenGL``; the environment variable
``PYSTIPPLE_GL`` (``osmesa`` or ``egl``) sets it, and
``PYSTIPPLE_GL_DEBUG=1`` turns on PyOpenGL's check after every call.
Contexts (``context``) and per-context resources (``resources``) both
ask here, so neither needs the other for it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

from ...errors import ContextError
from ..platforms import PLATFORMS

ENV_VAR = "PYSTIPPLE_GL"
DEBUG_ENV_VAR = "PYSTIPPLE_GL_DEBUG"
_LIBRARIES = {"osmesa": ("OSMesa", "libosmesa6"), "egl": ("EGL", "libegl1 libegl-mesa0")}

_platform: str | None = None
debug = False  # set once with the platform


def gl_platform(requested: str | None = None) -> str:
    """The platform of this process, fixed at the first call.

    The first call decides, in this order: ``requested``, ``$PYSTIPPLE_GL``,
    the platform PyOpenGL is already bound to (a program that made its own
    context), ``$PYOPENGL_PLATFORM``, and OSMesa.  A later, different request
    raises ContextError: PyOpenGL cannot switch platforms in one process.
    """
    global _platform, debug
    if _platform is None:
        pyopengl_env = os.environ.get("PYOPENGL_PLATFORM", "").strip().lower()
        choice = (requested or os.environ.get(ENV_VAR) or _bound_platform()
                  or (pyopengl_env if pyopengl_env in PLATFORMS else "osmesa")).strip().lower()
        if choice not in PLATFORMS:
            raise ContextError(f"{ENV_VAR}={choice!r}: choose one of {', '.join(PLATFORMS)}")
        debug = os.environ.get(DEBUG_ENV_VAR, "").strip() not in ("", "0")
        _bind_pyopengl(choice)
        _platform = choice
    elif requested and requested.lower() != _platform:
        raise ContextError(f"this process already renders with {_platform}; "
                           f"start a new process to use {requested}")
    return _platform


def _bound_platform() -> str | None:
    """'osmesa' or 'egl' if PyOpenGL has already bound one, else None."""
    if "OpenGL.platform" not in sys.modules:
        return None
    # OpenGL only after render.gl.binding chose the platform
    from OpenGL import platform as gl_platform_module

    bound = type(gl_platform_module.PLATFORM).__name__.lower()
    return next((name for name in PLATFORMS if name in bound), None)


def _bind_pyopengl(choice: str) -> None:
    library, package = _LIBRARIES[choice]
    if ctypes.util.find_library(library) is None:
        raise ContextError(f"lib{library}.so was not found: install the Debian package "
                           f"{package} (apt-get install -y {package})")
    already = os.environ.get("PYOPENGL_PLATFORM")
    if "OpenGL.platform" in sys.modules:
        bound = _bound_platform()
        if bound != choice:
            raise ContextError(f"OpenGL was imported before pystipple chose {choice} and is bound "
                               f"to {bound or 'another platform'}; set PYOPENGL_PLATFORM={choice} "
                               f"before importing OpenGL")
        return
    if already and already != choice:
        raise ContextError(f"PYOPENGL_PLATFORM={already!r} conflicts with {choice!r}; "
                           f"set {ENV_VAR} or PYOPENGL_PLATFORM, not both differently")
    os.environ["PYOPENGL_PLATFORM"] = choice
    import OpenGL  # OpenGL only after render.gl.binding chose the platform

    # Checking glGetError after every call costs more than many draws; the
    # window checks once per frame instead, unless debugging.  PyOpenGL's
    # EGL bindings fail to load with checking off, so EGL keeps it.
    OpenGL.ERROR_CHECKING = debug or choice == "egl"


def current_context_key() -> tuple[str, int]:
    """A hashable key of whatever context is current, ours or the caller's."""
    choice = gl_platform()
    if choice == "osmesa":
        from OpenGL import osmesa  # OpenGL only after render.gl.binding chose the platform

        handle = osmesa.OSMesaGetCurrentContext()
    else:
        from OpenGL import EGL  # OpenGL only after render.gl.binding chose the platform

        handle = EGL.eglGetCurrentContext()
    address = ctypes.cast(handle, ctypes.c_void_p).value if handle else None
    if not address:
        raise ContextError("no OpenGL context is current")
    return (choice, address)
