"""OffscreenWindow: an offscreen context and framebuffer; images come back as NumPy arrays."""

from contextlib import contextmanager

import numpy as np

from . import context as gl_context
from ...atomic_file import atomic_output
from ...errors import GLError, InputError

MAX_SIZE = 16384


def check_gl_errors(where):
    """Raise GLError if OpenGL recorded an error since the last check."""
    from OpenGL import GL

    codes = []
    for _ in range(16):
        code = GL.glGetError()
        if code == GL.GL_NO_ERROR:
            break
        codes.append(int(code))
    if codes:
        names = {0x500: "GL_INVALID_ENUM", 0x501: "GL_INVALID_VALUE", 0x502: "GL_INVALID_OPERATION",
                 0x505: "GL_OUT_OF_MEMORY", 0x506: "GL_INVALID_FRAMEBUFFER_OPERATION"}
        raise GLError(f"{where}: " + ", ".join(names.get(c, hex(c)) for c in codes))


@contextmanager
def gl_call_errors():
    """Turn PyOpenGL's per-call errors (debug mode) into GLError naming the call."""
    from OpenGL.error import GLError as PyOpenGLError

    try:
        yield
    except PyOpenGLError as exc:
        call = getattr(exc.baseOperation, "__name__", str(exc.baseOperation))
        raise GLError(f"{call} failed: {exc.description or hex(exc.err)}") from None


class OffscreenWindow:
    """Renders a Renderer into an RGBA8 + depth framebuffer of ``width`` x ``height``."""

    def __init__(self, width=512, height=None, platform=None):
        height = width if height is None else height
        for name, value in (("width", width), ("height", height)):
            if not (isinstance(value, (int, np.integer)) and 1 <= value <= MAX_SIZE):
                raise InputError(f"must be an integer in [1, {MAX_SIZE}], got {value!r}", "window", name)
        self.width, self.height = int(width), int(height)
        self.context = gl_context.create_context(platform)
        self._pixels = np.empty((self.height, self.width, 4), dtype=np.uint8)
        self._fbo, self._renderbuffers = self._framebuffer([("rgba8", None)])
        self._attribute_fbo = None

    def _framebuffer(self, colors):
        from OpenGL import GL

        fbo = int(GL.glGenFramebuffers(1))
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        formats = {"rgba8": GL.GL_RGBA8, "rgba32f": GL.GL_RGBA32F}
        names = []
        for index, (kind, _) in enumerate(colors):
            rb = int(GL.glGenRenderbuffers(1))
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, formats[kind], self.width, self.height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0 + index,
                                         GL.GL_RENDERBUFFER, rb)
            names.append(rb)
        depth = int(GL.glGenRenderbuffers(1))
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, self.width, self.height)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, depth)
        names.append(depth)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise GLError(f"framebuffer {self.width}x{self.height} incomplete (status {hex(int(status))}); "
                          "out of memory?")
        GL.glDrawBuffers(len(colors), [GL.GL_COLOR_ATTACHMENT0 + i for i in range(len(colors))])
        return fbo, names

    def render(self, renderer, read=True):
        """Draw a frame; return it as an (H, W, 4) uint8 array, top row first."""
        from OpenGL import GL

        self.context.make_current()
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._fbo)
        with gl_call_errors():
            renderer.draw(self.width, self.height)
        check_gl_errors("render")
        if not read:
            GL.glFinish()
            return None
        return self.read_pixels()

    def read_pixels(self):
        from OpenGL import GL

        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._fbo)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, self._pixels)
        return self._pixels[::-1].copy()

    def read_depth(self):
        """Window-space depth in [0, 1] of the last frame, (H, W) float32, top row first."""
        from OpenGL import GL

        depth = np.empty((self.height, self.width), dtype=np.float32)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._fbo)
        GL.glReadPixels(0, 0, self.width, self.height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, depth)
        return depth[::-1].copy()

    def render_attributes(self, renderer):
        """The stipple stage's inputs per pixel: position (anchor-relative), intensity, normal.

        Returns a dict of arrays, top row first: ``position``, ``intensity``,
        ``normal`` (float32), ``actor`` (index into ``renderer.actors``, -1
        where no surface covers the pixel) and ``mask`` (covered pixels).
        """
        from OpenGL import GL

        self.context.make_current()
        if self._attribute_fbo is None:
            self._attribute_fbo = self._framebuffer([("rgba32f", None), ("rgba32f", None)])
        fbo = self._attribute_fbo[0]
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        with gl_call_errors():
            renderer.draw(self.width, self.height, style="attributes")
        check_gl_errors("attributes pass")
        out = []
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, fbo)
        for index in range(2):
            buf = np.empty((self.height, self.width, 4), dtype=np.float32)
            GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0 + index)
            GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, GL.GL_FLOAT, buf)
            out.append(buf[::-1].copy())
        first, second = out
        actor = np.rint(second[..., 3]).astype(np.int64) - 1
        return {"position": first[..., :3], "intensity": first[..., 3],
                "normal": second[..., :3], "actor": actor, "mask": actor >= 0}

    def write_png(self, path, image=None):
        """Write ``image`` (or the last frame) as an RGB PNG, atomically."""
        from PIL import Image

        if image is None:
            image = self._pixels[::-1]
        with atomic_output(path) as tmp:
            Image.fromarray(np.ascontiguousarray(image[..., :3])).save(tmp, format="PNG")
        return path

    def close(self):
        from OpenGL import GL

        if self.context.closed:
            return
        self.context.make_current()
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        for fbo, names in filter(None, [(self._fbo, self._renderbuffers), self._attribute_fbo]):
            GL.glDeleteFramebuffers(1, [fbo])
            GL.glDeleteRenderbuffers(len(names), names)
        self.context.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
