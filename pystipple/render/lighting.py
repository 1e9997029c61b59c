"""Light and material, and the float64 NumPy twin of the vertex shader's intensity."""

from dataclasses import dataclass

import numpy as np


@dataclass
class Light:
    """A directional light given in eye space (a headlight by default).

    ``direction`` points from the surface towards the light.
    """

    direction: tuple = (-0.3, 0.4, 1.0)

    def unit_direction(self):
        d = np.asarray(self.direction, dtype=np.float64)
        length = np.linalg.norm(d)
        if not np.isfinite(length) or length == 0.0:
            return np.array([0.0, 0.0, 1.0])
        return d / length


@dataclass
class Material:
    """Reflection coefficients of the per-vertex diffuse + specular intensity."""

    ambient: float = 0.0
    diffuse: float = 1.0
    specular: float = 0.0
    shininess: float = 20.0
    two_sided: bool = True


def normal_matrix(model_view):
    m = np.asarray(model_view, dtype=np.float64)[:3, :3]
    return np.linalg.inv(m).T


def vertex_intensity(positions, normals, model_view, light, material, orthographic=False):
    """Reflected intensity per vertex, exactly as stipple.vert computes it (unclamped)."""
    mv = np.asarray(model_view, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64) @ normal_matrix(mv).T
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    l = light.unit_direction()
    ndl = n @ l
    ndl = np.abs(ndl) if material.two_sided else np.maximum(ndl, 0.0)
    intensity = material.ambient + material.diffuse * ndl
    if material.specular > 0.0:
        if orthographic:
            view = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
        else:
            eye = np.asarray(positions, dtype=np.float64) @ mv[:3, :3].T + mv[:3, 3]
            view = -eye / np.maximum(np.linalg.norm(eye, axis=-1, keepdims=True), 1e-30)
        h = l + view
        h /= np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-30)
        ndh = np.einsum("...i,...i->...", n, h)
        ndh = np.abs(ndh) if material.two_sided else np.maximum(ndh, 0.0)
        intensity = intensity + material.specular * np.where(ndl > 0.0, ndh ** material.shininess, 0.0)
    return intensity
