"""Peers measured beside pystipple: a bare PyOpenGL VBO loop, and pyrender.

Each peer renders one mesh into its own offscreen context at a given size and
exposes ``frame(azimuth_degrees)``, which draws one frame, reads the colour
back and returns after ``glFinish``.  pyrender is optional: ``pyrender_peer``
returns None where it is not installed.  Its compatibility shims with current
NumPy and PyOpenGL live here, not in the library.
"""

import math

import numpy as np

# One-line lit shader: the least a lit, interactive renderer has to do.
_PLAIN_VERT = """#version 120
varying float v_light;
void main() {
    gl_Position = ftransform();
    v_light = max(dot(normalize(gl_NormalMatrix * gl_Normal), vec3(0.0, 0.0, 1.0)), 0.0);
}
"""
_PLAIN_FRAG = """#version 120
varying float v_light;
void main() { gl_FragColor = vec4(vec3(v_light), 1.0); }
"""


def orbit_pose(center, radius, degrees, view_angle=30.0):
    """Camera-to-world 4x4 pose orbiting ``center`` about +y, fitting ``radius`` in view."""
    distance = radius / math.sin(math.radians(view_angle) / 2.0)
    t = math.radians(degrees)
    eye = np.asarray(center) + distance * np.array([math.sin(t), 0.0, math.cos(t)])
    back = (eye - center) / np.linalg.norm(eye - center)
    right = np.cross([0.0, 1.0, 0.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = right, up, back, eye
    return pose, distance


def perspective(view_angle, near, far):
    t = 1.0 / math.tan(math.radians(view_angle) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = t
    m[2, 2], m[2, 3], m[3, 2] = -(far + near) / (far - near), -2.0 * far * near / (far - near), -1.0
    return m


class PlainLoop:
    """A bare PyOpenGL VBO loop with a one-line lit shader (optionally culling back faces)."""

    def __init__(self, mesh, size=512, cull=False):
        from OpenGL import GL

        from pystipple.render.gl import context as gl_context

        self.name = "plain PyOpenGL" + (" (culled)" if cull else "")
        self.GL, self.size, self.cull = GL, size, cull
        self.context = gl_context.create_context()
        self._program = self._link(GL)
        v = np.asarray(mesh.vertices, dtype=np.float64)
        self.center = 0.5 * (v.min(axis=0) + v.max(axis=0))
        self.radius = 0.5 * float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
        data = np.hstack([v - self.center, mesh.normals]).astype(np.float32)
        faces = np.asarray(mesh.faces)
        if cull and mesh.volume() < 0.0:
            faces = faces[:, ::-1]
        self._indices = np.ascontiguousarray(faces.reshape(-1), dtype=np.uint32)
        self._vbo, self._ibo = (int(b) for b in GL.glGenBuffers(2))
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self._vbo)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self._ibo)
        GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, self._indices.nbytes, self._indices,
                        GL.GL_STATIC_DRAW)
        self._fbo = int(GL.glGenFramebuffers(1))
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._fbo)
        for attachment, fmt in ((GL.GL_COLOR_ATTACHMENT0, GL.GL_RGBA8),
                                (GL.GL_DEPTH_ATTACHMENT, GL.GL_DEPTH_COMPONENT24)):
            rb = int(GL.glGenRenderbuffers(1))
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, fmt, size, size)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, attachment, GL.GL_RENDERBUFFER, rb)
        self.pixels = np.empty((size, size, 4), dtype=np.uint8)
        distance = self.radius / math.sin(math.radians(15.0))
        self._projection = perspective(30.0, distance - 1.01 * self.radius,
                                       distance + 1.01 * self.radius)

    @staticmethod
    def _link(GL):
        from OpenGL.GL import shaders

        return shaders.compileProgram(shaders.compileShader(_PLAIN_VERT, GL.GL_VERTEX_SHADER),
                                      shaders.compileShader(_PLAIN_FRAG, GL.GL_FRAGMENT_SHADER))

    def frame(self, degrees):
        GL = self.GL
        self.context.make_current()
        pose, _ = orbit_pose(np.zeros(3), self.radius, degrees)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._fbo)
        GL.glViewport(0, 0, self.size, self.size)
        GL.glClearColor(1.0, 1.0, 1.0, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        if self.cull:
            GL.glEnable(GL.GL_CULL_FACE)
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixd(self._projection.T)
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixd(np.linalg.inv(pose).T)
        GL.glUseProgram(self._program)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self._vbo)
        GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self._ibo)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 24, None)
        GL.glNormalPointer(GL.GL_FLOAT, 24, GL.GLvoidp(12))
        GL.glDrawElements(GL.GL_TRIANGLES, self._indices.size, GL.GL_UNSIGNED_INT, None)
        GL.glReadPixels(0, 0, self.size, self.size, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, self.pixels)
        GL.glFinish()
        return self.pixels

    def close(self):
        self.context.close()


def _pyrender_shims():
    """Small fixes so pyrender 0.1.45 runs on NumPy 2 and PyOpenGL 3.1.10."""
    if not hasattr(np, "infty"):  # removed in NumPy 2.0, used by pyrender.Mesh.bounds
        np.infty = np.inf


class PyrenderPeer:
    """pyrender's OffscreenRenderer (OSMesa) on the same mesh: PBR default or FLAT (unlit)."""

    def __init__(self, mesh, size=512, flat=False):
        import pyrender
        import trimesh

        self.name = "pyrender " + ("FLAT" if flat else "default")
        self._pyrender = pyrender
        v = np.asarray(mesh.vertices, dtype=np.float64)
        self.center = 0.5 * (v.min(axis=0) + v.max(axis=0))
        self.radius = 0.5 * float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
        tm = trimesh.Trimesh(v, np.asarray(mesh.faces), vertex_normals=mesh.normals, process=False)
        self.scene = pyrender.Scene(ambient_light=(0.1, 0.1, 0.1), bg_color=(1.0, 1.0, 1.0, 1.0))
        self.scene.add(pyrender.Mesh.from_trimesh(tm, smooth=True))
        pose, distance = orbit_pose(self.center, self.radius, 0.0)
        camera = pyrender.PerspectiveCamera(yfov=math.radians(30.0), znear=max(distance - 1.01 * self.radius, 1e-3),
                                            zfar=distance + 1.01 * self.radius)
        self._camera = self.scene.add(camera, pose=pose)
        self._light = self.scene.add(pyrender.DirectionalLight(intensity=3.0), pose=pose)
        self._flags = pyrender.RenderFlags.FLAT if flat else pyrender.RenderFlags.NONE
        self.renderer = pyrender.OffscreenRenderer(size, size)

    def frame(self, degrees):
        from OpenGL import GL

        pose, _ = orbit_pose(self.center, self.radius, degrees)
        self.scene.set_pose(self._camera, pose)
        self.scene.set_pose(self._light, pose)
        color, _depth = self.renderer.render(self.scene, flags=self._flags)
        GL.glFinish()
        return color

    def close(self):
        self.renderer.delete()


def pyrender_available():
    try:
        import pyrender  # noqa: F401
    except Exception:  # not installed, or its import fails on this platform
        return False
    _pyrender_shims()
    return True


def pyrender_version():
    try:
        import pyrender

        return pyrender.__version__
    except Exception:
        return None
