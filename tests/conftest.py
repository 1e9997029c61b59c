import numpy as np
import pytest

from pystipple.mesh import Mesh


def plane_mesh(normal=(0.0, 0.0, 1.0), half=10.0, divisions=8, center=(0.0, 0.0, 0.0)):
    """A square plane through ``center`` facing ``normal``, split into triangles."""
    n = np.asarray(normal, dtype=np.float64)
    n /= np.linalg.norm(n)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    s = np.linspace(-half, half, divisions + 1)
    grid = np.array([[a, b] for b in s for a in s])
    vertices = np.asarray(center) + grid[:, :1] * u + grid[:, 1:] * v
    faces = []
    k = divisions + 1
    for j in range(divisions):
        for i in range(divisions):
            a = j * k + i
            faces += [[a, a + 1, a + k + 1], [a, a + k + 1, a + k]]
    return Mesh(vertices, np.array(faces), np.tile(n, (len(vertices), 1)), name="plane")


@pytest.fixture(scope="session")
def sphere():
    import trimesh

    from pystipple.mesh_source import from_trimesh

    return from_trimesh(trimesh.creation.icosphere(4), name="sphere")


@pytest.fixture(scope="session")
def torus():
    import trimesh

    from pystipple.mesh_source import from_trimesh

    return from_trimesh(trimesh.creation.torus(1.0, 0.4, major_sections=64, minor_sections=32),
                        name="torus")


@pytest.fixture(scope="module")
def window():
    from pystipple.window import OffscreenWindow

    with OffscreenWindow(160, 128) as w:
        yield w


def subprocess_env(**extra):
    """Environment for running ``python -m pystipple`` in a child, from any folder."""
    import os
    from pathlib import Path

    import pystipple

    env = dict(os.environ, **extra)
    env.pop("PYOPENGL_PLATFORM", None)  # the child chooses its own platform
    root = str(Path(pystipple.__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
    return env
