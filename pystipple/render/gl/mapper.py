"""StippleMapper: owns a mesh's GL buffers, uploaded once per context."""

import ctypes

import numpy as np

from . import context as gl_context
from ...errors import GLError
from ...geometry.mesh import Mesh
from ...geometry.cluster_culling import CLUSTER_SIZE, Clusters
from ...geometry.vertex_order import locality_order


class StippleMapper:
    """Vertex (position, normal) and index buffers of one mesh.

    Positions are stored relative to ``anchor`` (the bounding-box centre,
    float64) so that float32 keeps full precision however far the mesh lies
    from the origin.  Closed meshes are wound outward, so that back-face
    culling and the back/front passes of transparency are correct.  The
    buffers hold the triangles in a cache-friendly order (see vertex_order).
    """

    def __init__(self, mesh):
        if not isinstance(mesh, Mesh):
            raise TypeError("StippleMapper needs a pystipple.geometry.mesh.Mesh")
        self.mesh = mesh
        # The buffers freeze the geometry at upload, so its bounds are computed
        # once here too (a min/max over every vertex each frame cost ~10 ms).
        self.bounds = mesh.bounds
        self.bounds.flags.writeable = False
        self.anchor = 0.5 * (self.bounds[0] + self.bounds[1])
        self.closed = mesh.is_closed()
        faces = mesh.faces
        if self.closed and mesh.volume() < 0.0:
            faces = faces[:, ::-1]
        # Buffer order only: the Mesh keeps its own numbering.
        vertex_order, faces = locality_order(mesh.vertices, faces)
        local = (mesh.vertices[vertex_order] - self.anchor).astype(np.float32)
        self._vertex_data = np.ascontiguousarray(
            np.hstack([local, mesh.normals[vertex_order].astype(np.float32)]), dtype=np.float32)
        index_type = np.uint16 if len(mesh.vertices) < 65536 else np.uint32
        self._index_data = np.ascontiguousarray(faces.reshape(-1), dtype=index_type)
        self._buffers = {}  # context key -> (vbo, ibo)
        # Only closed meshes are back-face culled, so only they can skip clusters.
        self.clusters = None
        if self.closed and len(faces) >= 4 * CLUSTER_SIZE:
            self.clusters = Clusters.of(local, faces)

    @property
    def face_count(self):
        return self.mesh.face_count

    def _upload(self, key):
        from OpenGL import GL
        from OpenGL.error import GLError as GLError_

        vbo, ibo = (int(b) for b in GL.glGenBuffers(2))
        self._buffers[key] = (vbo, ibo)
        gl_context.on_close(key, lambda: self._release(key))
        for target, name, data in ((GL.GL_ARRAY_BUFFER, vbo, self._vertex_data),
                                   (GL.GL_ELEMENT_ARRAY_BUFFER, ibo, self._index_data)):
            GL.glBindBuffer(target, name)
            try:
                GL.glBufferData(target, data.nbytes, data, GL.GL_STATIC_DRAW)
                failed = GL.glGetError() == GL.GL_OUT_OF_MEMORY
            except (GLError_, MemoryError):
                failed = True
            if failed:
                self._release(key)
                raise GLError(f"{self.mesh.name}: cannot allocate a {data.nbytes / 2**20:.0f} MiB "
                              f"GL buffer for {self.mesh.face_count} faces (out of memory)")
        return vbo, ibo

    def _release(self, key):
        from OpenGL import GL

        buffers = self._buffers.pop(key, None)
        if buffers:
            GL.glDeleteBuffers(2, buffers)

    def release(self):
        """Delete the buffers of the current context (they go anyway when it closes)."""
        self._release(gl_context.current_context_key())

    def draw(self, cull_eye=None, cull_direction=None):
        """Draw the triangles with the bound program (legacy gl_Vertex / gl_Normal).

        With ``cull_eye`` (the eye in the buffers' anchor-relative coordinates)
        or ``cull_direction`` (an orthographic view direction), clusters of
        triangles that all face away are not sent; the caller must have
        back-face culling on, so the picture is the same.
        """
        from OpenGL import GL

        key = gl_context.current_context_key()
        vbo, ibo = self._buffers.get(key) or self._upload(key)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 24, ctypes.c_void_p(0))
        GL.glNormalPointer(GL.GL_FLOAT, 24, ctypes.c_void_p(12))
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ibo)
        kind = GL.GL_UNSIGNED_SHORT if self._index_data.dtype == np.uint16 else GL.GL_UNSIGNED_INT
        if self.clusters is not None and (cull_eye is not None or cull_direction is not None):
            culled = self.clusters.back_facing(cull_eye, cull_direction)
            first, count = self.clusters.visible_ranges(culled)
            self.drawn_faces = int(count.sum())
            if len(first):
                offsets = first * 3 * self._index_data.itemsize
                GL.glMultiDrawElements(GL.GL_TRIANGLES, (count * 3).astype(np.int32), kind,
                                       (ctypes.c_void_p * len(first))(*offsets.tolist()), len(first))
        else:
            self.drawn_faces = self.mesh.face_count
            GL.glDrawElements(GL.GL_TRIANGLES, self._index_data.size, kind, ctypes.c_void_p(0))
        GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)
