"""The one place that knows how an offscreen OpenGL context is made.

OSMesa (Mesa's software rasteriser, package ``libosmesa6``) is the default;
EGL is the option for machines with a GPU; ``binding`` chooses between them
once per process (``PYSTIPPLE_GL``, ``PYSTIPPLE_GL_DEBUG``).
Rendering draws into framebuffer objects, so a context only needs a 1x1
default surface.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import sys
from collections.abc import Hashable, Iterator
from contextlib import contextmanager
from typing import Any

from ...errors import ContextError
from ..platforms import PLATFORMS
from ..workers import LineWorker
from . import binding
from .binding import current_context_key, gl_platform
from .resources import GLResources

# the platform choice and the current context's key live in ``binding``; these names stay
__all__ = ["PLATFORMS", "Context", "EGLContext", "OSMesaContext", "create_context",
           "current_context_key", "foreign_egl_kept", "gl_platform", "preserve_current_context"]

_ids = itertools.count(1)


class Context:
    """An offscreen GL 2.1+ compatibility context; use it as a context manager."""

    platform: str | None = None

    def __init__(self) -> None:
        self.id = next(_ids)
        self._closed = False

    def make_current(self) -> None:
        raise NotImplementedError

    def _destroy(self) -> None:
        raise NotImplementedError

    def _made(self) -> None:
        """Finish construction once the context is current: its key and resources."""
        self._key = current_context_key()
        self.resources = GLResources(self)
        self.line_worker = LineWorker()  # CPU work beside this context's drawing

    def close(self) -> None:
        """Free the context's GL resources, then the context itself (idempotent)."""
        if self._closed:
            return
        # Closing can happen at any moment (garbage collection of a window in
        # the middle of another's frame): leave the current context as it was.
        with preserve_current_context(unless=getattr(self, "_key", None)):
            self.make_current()
            if getattr(self, "line_worker", None) is not None:
                self.line_worker.shutdown()
            if getattr(self, "resources", None) is not None:
                self.resources.release()
            self._destroy()
            self._closed = True

    def renderer_name(self) -> str:
        """The driver's GL_RENDERER string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)")."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        self.make_current()
        name = GL.glGetString(GL.GL_RENDERER)
        return name.decode() if isinstance(name, bytes) else str(name)

    @property
    def key(self) -> tuple[str, int]:
        return self._key

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> Context:
        self.make_current()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            if not self._closed:
                self.close()
        except Exception:  # interpreter shutdown: GL may already be gone
            pass


class OSMesaContext(Context):
    platform = "osmesa"

    def __init__(self) -> None:
        super().__init__()
        # OpenGL only after render.gl.binding chose the platform
        from OpenGL import GL, arrays, osmesa

        attrs = arrays.GLintArray.asArray([
            osmesa.OSMESA_FORMAT, osmesa.OSMESA_RGBA,
            osmesa.OSMESA_DEPTH_BITS, 24,
            osmesa.OSMESA_PROFILE, osmesa.OSMESA_COMPAT_PROFILE,
            osmesa.OSMESA_CONTEXT_MAJOR_VERSION, 2,
            osmesa.OSMESA_CONTEXT_MINOR_VERSION, 1,
            0])
        self._osmesa = osmesa
        self._handle = osmesa.OSMesaCreateContextAttribs(attrs, None)
        if not self._handle:
            raise ContextError("OSMesaCreateContextAttribs failed to make a GL 2.1 "
                               "compatibility context")
        self._surface = arrays.GLubyteArray.zeros((1, 1, 4))
        self._gl_unsigned_byte = GL.GL_UNSIGNED_BYTE
        _living_osmesa[ctypes.cast(self._handle, ctypes.c_void_p).value] = self.id
        self.make_current()
        self._made()

    def make_current(self) -> None:
        if self._closed:
            raise ContextError("the context was closed")
        if _loaded_egl() is not None:
            # EGL (VTK's window) may have rebound Mesa's shared current context
            # behind OSMesa's back; OSMesa skips binding what it thinks is current.
            self._osmesa.OSMesaMakeCurrent(None, None, self._gl_unsigned_byte, 0, 0)
        if not self._osmesa.OSMesaMakeCurrent(self._handle, self._surface,
                                              self._gl_unsigned_byte, 1, 1):
            raise ContextError("OSMesaMakeCurrent failed")

    def _destroy(self) -> None:
        _living_osmesa.pop(ctypes.cast(self._handle, ctypes.c_void_p).value, None)
        self._osmesa.OSMesaDestroyContext(self._handle)
        self._handle = None


class EGLContext(Context):
    platform = "egl"
    _display: Any = None

    def __init__(self) -> None:
        super().__init__()
        from OpenGL import EGL  # OpenGL only after render.gl.binding chose the platform

        self._egl = EGL
        display = EGLContext._shared_display(EGL)
        config = EGL.EGLConfig()
        count = EGL.EGLint()
        attribs = (EGL.EGLint * 11)(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT,
                                    EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT,
                                    EGL.EGL_RED_SIZE, 8, EGL.EGL_DEPTH_SIZE, 24,
                                    EGL.EGL_NONE, 0, 0)
        if not EGL.eglChooseConfig(display, attribs, ctypes.pointer(config), 1, ctypes.pointer(count)) \
                or count.value < 1:
            raise ContextError("EGL found no config for an OpenGL pbuffer context")
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            raise ContextError("EGL cannot bind the desktop OpenGL API")
        pb = (EGL.EGLint * 5)(EGL.EGL_WIDTH, 1, EGL.EGL_HEIGHT, 1, EGL.EGL_NONE)
        self._surface = EGL.eglCreatePbufferSurface(display, config, pb)
        ctx_attribs = (EGL.EGLint * 3)(EGL.EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL.EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL.EGL_NONE)
        self._handle = EGL.eglCreateContext(display, config, EGL.EGL_NO_CONTEXT, ctx_attribs)
        if not self._handle:
            raise ContextError("eglCreateContext failed to make a compatibility-profile context")
        self._egl_display = display
        self.make_current()
        self._made()

    @staticmethod
    def _shared_display(EGL: Any) -> Any:
        if EGLContext._display is not None:
            return EGLContext._display
        display, device_problem = EGLContext._device_display(EGL)
        if not display:
            display = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not display or not EGL.eglInitialize(display, ctypes.pointer(major), ctypes.pointer(minor)):
            raise ContextError("EGL could not initialise a display (no GPU driver or Mesa EGL?)"
                               + (f"; device platform: {device_problem}" if device_problem else ""))
        EGLContext._display = display
        return display

    @staticmethod
    def _device_display(EGL: Any) -> tuple[Any, str | None]:
        """The first EGL device (a GPU), or (None, why) where there is none."""
        try:
            # OpenGL only after render.gl.binding chose the platform
            from OpenGL.EGL.EXT.device_base import eglQueryDevicesEXT
            from OpenGL.EGL.EXT.platform_base import eglGetPlatformDisplayEXT
            from OpenGL.EGL.EXT.platform_device import EGL_PLATFORM_DEVICE_EXT
        except ImportError as exc:
            return None, str(exc)
        devices = (EGL.EGLDeviceEXT * 8)()
        n = EGL.EGLint()
        try:
            if not eglQueryDevicesEXT(8, devices, ctypes.pointer(n)) or n.value < 1:
                return None, "no devices"
            return eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[0], None), None
        except Exception as exc:  # missing extension entry points raise various errors
            return None, str(exc)

    def make_current(self) -> None:
        if self._closed:
            raise ContextError("the context was closed")
        if not self._egl.eglMakeCurrent(self._egl_display, self._surface, self._surface, self._handle):
            raise ContextError("eglMakeCurrent failed")

    def _destroy(self) -> None:
        egl = self._egl
        egl.eglMakeCurrent(self._egl_display, egl.EGL_NO_SURFACE, egl.EGL_NO_SURFACE, egl.EGL_NO_CONTEXT)
        egl.eglDestroySurface(self._egl_display, self._surface)
        egl.eglDestroyContext(self._egl_display, self._handle)
        self._handle = None


def create_context(platform: str | None = None) -> Context:
    """A new offscreen OpenGL context (GL 2.1+ compatibility, 1x1 surface), made current.

    Parameters
    ----------
    platform : str, optional
        ``"osmesa"`` or ``"egl"``; default ``$PYSTIPPLE_GL``, else the platform PyOpenGL
        is bound to, else OSMesa.  Fixed for the process at its first context.

    Returns
    -------
    Context
        Use it as a context manager, or ``close()`` it; its ``resources`` hold its GL
        objects.

    Raises
    ------
    pystipple.errors.ContextError
        No context could be made (the message names the missing Debian package).

    Examples
    --------
    >>> import pystipple as ps
    >>> with ps.create_context() as context:
    ...     context.platform in ("osmesa", "egl")
    True
    """
    choice = gl_platform(platform)
    try:
        return OSMesaContext() if choice == "osmesa" else EGLContext()
    except ContextError:
        raise
    except Exception as exc:  # ctypes/PyOpenGL failures become one clear message
        raise ContextError(f"cannot create an {choice} context: {exc}") from exc


@contextmanager
def preserve_current_context(unless: Hashable | None = None) -> Iterator[None]:
    """Make whatever context is current on entry (another library's, say VTK's) current again on exit.

    A stage of someone else's pipeline may run while their context is
    current (VTK updating a texture's input mid-render); drawing leaves ours
    current, and their next GL call would land in it.  Mesa's OSMesa and EGL
    share one record of the current context, so with OSMesa a current EGL
    context (VTK's EGL window) is bound afresh too: EGL alone believes it
    still current and would not rebind it.  Nothing is restored when the
    context current on entry has the key ``unless`` (one being destroyed).
    """
    choice = gl_platform()
    if choice == "osmesa":
        from OpenGL import osmesa  # OpenGL only after render.gl.binding chose the platform

        handle = osmesa.OSMesaGetCurrentContext()
        address = ctypes.cast(handle, ctypes.c_void_p).value if handle else None
        saved = None
        if address and (choice, address) != unless:
            width, height, _, buffer = osmesa.OSMesaGetColorBuffer(handle)
            kind = osmesa.OSMesaGetIntegerv(osmesa.OSMESA_TYPE)
            saved = (handle, buffer, int(kind), width, height)
        ours = _living_osmesa.get(address)  # None: another library's context
        with foreign_egl_kept():
            try:
                yield
            finally:
                # One of ours may have been closed meanwhile (garbage collection):
                # binding a destroyed context would crash.
                if saved is not None and (ours is None or _living_osmesa.get(address) == ours):
                    osmesa.OSMesaMakeCurrent(*saved)
    else:
        from OpenGL import EGL  # OpenGL only after render.gl.binding chose the platform

        bound = (EGL.eglGetCurrentDisplay(), EGL.eglGetCurrentSurface(EGL.EGL_DRAW),
                 EGL.eglGetCurrentSurface(EGL.EGL_READ), EGL.eglGetCurrentContext())
        try:
            yield
        finally:
            address = ctypes.cast(bound[3], ctypes.c_void_p).value if bound[3] else None
            if address and bound[0] and (choice, address) != unless:
                EGL.eglMakeCurrent(*bound)


@contextmanager
def foreign_egl_kept() -> Iterator[None]:
    """With OSMesa: a foreign EGL context current on entry (VTK's) is bound afresh on exit.

    The part of ``preserve_current_context`` that every frame can afford: it
    costs next to nothing unless libEGL is loaded and has a current context.
    """
    global _egl_guards
    saved = _current_foreign_egl() if _egl_guards == 0 else None
    _egl_guards += 1
    try:
        yield
    finally:
        _egl_guards -= 1
        # Only the outermost guard rebinds: inside, pystipple is still drawing
        # (a window garbage-collected mid-frame closes inside a guard).
        if _egl_guards == 0:
            _rebind_egl(saved)


# handle address -> context id, for pystipple's OSMesa contexts not yet destroyed
_living_osmesa: dict[int | None, int] = {}
_EGL_DRAW, _EGL_READ = 0x3059, 0x305A
_egl_library: ctypes.CDLL | None = None
_egl_guards = 0


def _current_foreign_egl() -> tuple[ctypes.CDLL, int, int, int, int] | None:
    """The current EGL binding (library, display, draw, read, context) when ours is OSMesa."""
    if binding._platform not in (None, "osmesa"):  # not chosen yet: a window may be choosing it
        return None
    egl = _loaded_egl()
    if egl is None or not egl.eglGetCurrentContext():
        return None
    return (egl, egl.eglGetCurrentDisplay(), egl.eglGetCurrentSurface(_EGL_DRAW),
            egl.eglGetCurrentSurface(_EGL_READ), egl.eglGetCurrentContext())


def _rebind_egl(saved: tuple[ctypes.CDLL, int, int, int, int] | None) -> None:
    # Unbind first: EGL skips binding what it believes is already current.
    if saved is not None and binding._platform == "osmesa":
        egl, display, draw, read, context = saved
        egl.eglMakeCurrent(display, None, None, None)
        egl.eglMakeCurrent(display, draw, read, context)


def _loaded_egl() -> ctypes.CDLL | None:
    """libEGL through ctypes if something in this process (VTK, say) has loaded it, else None."""
    global _egl_library
    if _egl_library is None:
        # Asking the loader costs a dlopen per call: only ask once VTK, the
        # foreign EGL user we know, is in the process (it loads libEGL lazily).
        if "vtkmodules" not in sys.modules:
            return None
        try:
            lib = ctypes.CDLL("libEGL.so.1", mode=os.RTLD_NOLOAD)
        except OSError:
            return None
        for name in ("eglGetCurrentContext", "eglGetCurrentDisplay"):
            getattr(lib, name).restype = ctypes.c_void_p
            getattr(lib, name).argtypes = []
        lib.eglGetCurrentSurface.restype = ctypes.c_void_p
        lib.eglGetCurrentSurface.argtypes = [ctypes.c_int]
        lib.eglMakeCurrent.restype = ctypes.c_uint
        lib.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        _egl_library = lib
    return _egl_library
