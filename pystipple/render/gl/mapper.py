"""MeshBuffers: the OpenGL mapper, a StippleMapper's arrays in GL buffers, drawn.

Only upload and draw live here; the geometry is prepared GL-free by
``render.mapper.StippleMapper``.
"""

from __future__ import annotations

import ctypes
from collections.abc import Hashable
from typing import TYPE_CHECKING

import numpy as np

from ...errors import GLError

if TYPE_CHECKING:
    from ..mapper import StippleMapper


class MeshBuffers:
    """Vertex and index buffers of one mapper in the current context."""

    def __init__(self, mapper: StippleMapper) -> None:
        # OpenGL only after render.gl.binding chose the platform
        from OpenGL import GL
        from OpenGL.error import GLError as PyOpenGLError

        self.mapper = mapper
        # Tone.shape_key -> buffer of the tone_shape attribute
        self._tone_buffers: dict[Hashable, int] = {}
        self.names: tuple[int, ...] = tuple(int(b) for b in GL.glGenBuffers(2))
        self._index_type = (GL.GL_UNSIGNED_SHORT if mapper.index_data.dtype == np.uint16
                            else GL.GL_UNSIGNED_INT)
        for target, name, data in ((GL.GL_ARRAY_BUFFER, self.names[0], mapper.vertex_data),
                                   (GL.GL_ELEMENT_ARRAY_BUFFER, self.names[1], mapper.index_data)):
            GL.glBindBuffer(target, name)
            try:
                GL.glBufferData(target, data.nbytes, data, GL.GL_STATIC_DRAW)
                failed = GL.glGetError() == GL.GL_OUT_OF_MEMORY
            except (PyOpenGLError, MemoryError):
                failed = True
            if failed:
                self.delete()
                raise GLError(f"{mapper.name}: cannot allocate a {data.nbytes / 2**20:.0f} MiB GL "
                              f"buffer for {mapper.face_count} faces (out of memory)")
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)

    def tone_buffer(self, key: Hashable, values: np.ndarray) -> int:
        """A buffer of one float per vertex (``StippleMapper.tone_shape``), uploaded once."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        if key not in self._tone_buffers:
            name = int(GL.glGenBuffers(1))
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, name)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, values.nbytes, values, GL.GL_STATIC_DRAW)
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
            self._tone_buffers[key] = name
        return self._tone_buffers[key]

    def draw(self, ranges: tuple[np.ndarray, np.ndarray] | None = None,
             attribute: tuple[int, int] | None = None) -> int:
        """Draw with the bound program (legacy gl_Vertex / gl_Normal); return the faces sent.

        ``ranges``: (first, count) triangle runs from ``StippleMapper.draw_ranges``,
        or None for every triangle.  ``attribute``: (location, buffer) of one
        float per vertex (``tone_buffer``) fed to the program alongside.
        """
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        if attribute is not None:
            location, buffer = attribute
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, buffer)
            GL.glEnableVertexAttribArray(location)
            GL.glVertexAttribPointer(location, 1, GL.GL_FLOAT, GL.GL_FALSE, 4, ctypes.c_void_p(0))
        try:
            return self._draw(ranges)
        finally:
            if attribute is not None:
                GL.glDisableVertexAttribArray(attribute[0])

    def _draw(self, ranges: tuple[np.ndarray, np.ndarray] | None) -> int:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        vbo, ibo = self.names
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 24, ctypes.c_void_p(0))
        GL.glNormalPointer(GL.GL_FLOAT, 24, ctypes.c_void_p(12))
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ibo)
        if ranges is None:
            drawn = self.mapper.face_count
            GL.glDrawElements(GL.GL_TRIANGLES, self.mapper.index_data.size, self._index_type,
                              ctypes.c_void_p(0))
        else:
            first, count = ranges
            drawn = int(count.sum())
            if len(first):
                offsets = first * 3 * self.mapper.index_data.itemsize
                GL.glMultiDrawElements(GL.GL_TRIANGLES, (count * 3).astype(np.int32),
                                       self._index_type,
                                       (ctypes.c_void_p * len(first))(*offsets.tolist()), len(first))
        GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)
        return drawn

    def delete(self) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        if self.names:
            GL.glDeleteBuffers(2, list(self.names))
            self.names = ()
        if self._tone_buffers:
            GL.glDeleteBuffers(len(self._tone_buffers), list(self._tone_buffers.values()))
            self._tone_buffers = {}
