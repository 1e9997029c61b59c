"""Framebuffer: colour renderbuffers (RGBA8 or RGBA32F) plus 24-bit depth, read back as arrays."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ...errors import GLError

_FORMATS = {"rgba8": ("GL_RGBA8", np.uint8, "GL_UNSIGNED_BYTE"),
            "rgba32f": ("GL_RGBA32F", np.float32, "GL_FLOAT")}


class Framebuffer:
    def __init__(self, width: int, height: int, colors: Iterable[str] = ("rgba8",)) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        self.width, self.height, self.colors = int(width), int(height), tuple(colors)
        self.name = int(GL.glGenFramebuffers(1))
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.name)
        self._renderbuffers: list[int] = []
        for index, kind in enumerate(self.colors):
            self._attach(getattr(GL, _FORMATS[kind][0]), GL.GL_COLOR_ATTACHMENT0 + index)
        self._attach(GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_ATTACHMENT)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            self.delete()
            raise GLError(f"framebuffer {self.width}x{self.height} incomplete "
                          f"(status {hex(int(status))}); out of memory?")
        GL.glDrawBuffers(len(self.colors),
                         [GL.GL_COLOR_ATTACHMENT0 + i for i in range(len(self.colors))])

    def _attach(self, internal_format: int, attachment: int) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        rb = int(GL.glGenRenderbuffers(1))
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal_format, self.width, self.height)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
        self._renderbuffers.append(rb)

    def bind(self) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.name)

    def read_color(self, index: int = 0, out: np.ndarray | None = None) -> np.ndarray:
        """Colour attachment ``index`` as an (H, W, 4) array, bottom row first (GL order)."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        _, dtype, gl_type = _FORMATS[self.colors[index]]
        if out is None:
            out = np.empty((self.height, self.width, 4), dtype=dtype)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.name)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0 + index)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL.glReadPixels(0, 0, self.width, self.height, GL.GL_RGBA, getattr(GL, gl_type), out)
        return out

    def read_depth(self) -> np.ndarray:
        """Window-space depth in [0, 1], (H, W) float32, bottom row first."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        depth = np.empty((self.height, self.width), dtype=np.float32)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.name)
        GL.glReadPixels(0, 0, self.width, self.height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, depth)
        return depth

    def delete(self) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        if self.name:
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
            GL.glDeleteFramebuffers(1, [self.name])
            GL.glDeleteRenderbuffers(len(self._renderbuffers), self._renderbuffers)
            self.name, self._renderbuffers = 0, []
