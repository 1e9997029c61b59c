"""Small analytic test surfaces shared by the benchmarks and the tests."""

import numpy as np

from pystipple.geometry.mesh import Mesh


def height_field(k=41, half=(2.0, 2.0), bumps=((0.0, 0.0, -1.0),), center=(0.0, 0.0, 0.0)):
    """z = sum of h * max(0, 1 - r^2) over bumps (x, y, h) on a k x k grid: h < 0 digs a dish,
    h > 0 raises a dome.  Analytic normals; faces as (a, a+1, a+k+1), (a, a+k+1, a+k)."""
    sx = np.linspace(-half[0], half[0], k)
    sy = np.linspace(-half[1], half[1], k)
    x, y = np.meshgrid(sx, sy, indexing="xy")
    z = np.zeros_like(x)
    gx = np.zeros_like(x)
    gy = np.zeros_like(x)
    for bx, by, h in bumps:
        r2 = (x - bx) ** 2 + (y - by) ** 2
        inside = r2 < 1.0
        z += h * np.where(inside, 1.0 - r2, 0.0)
        gx += np.where(inside, -2.0 * h * (x - bx), 0.0)
        gy += np.where(inside, -2.0 * h * (y - by), 0.0)
    v = np.stack([x, y, z], -1).reshape(-1, 3) + np.asarray(center)
    n = np.stack([-gx, -gy, np.ones_like(x)], -1).reshape(-1, 3)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    a = (np.arange(k - 1)[None, :] + k * np.arange(k - 1)[:, None]).reshape(-1)
    faces = np.concatenate([np.stack([a, a + 1, a + k + 1], 1), np.stack([a, a + k + 1, a + k], 1)])
    return Mesh(v, faces, n, name="field")
