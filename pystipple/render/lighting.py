"""Light and material, and the float64 NumPy twin of the vertex shader's intensity."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError


def _finite_number(value: Any, owner: str, name: str, low: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value):
        raise InputError(f"expected a finite number, got {value!r}", owner, name)
    if low is not None and value < low:
        raise InputError(f"must be at least {low}, got {value}", owner, name)
    return float(value)


@dataclass(frozen=True)
class Light:
    """A directional light given in eye space (a headlight by default).

    Parameters
    ----------
    direction : tuple of 3 float, optional
        From the surface towards the light, in eye coordinates (x right, y up, z towards
        the viewer); finite and non-zero, any length.

    Examples
    --------
    >>> import pystipple as ps
    >>> ps.Light((0.0, 0.0, 1.0)).direction  # straight from the eye
    (0.0, 0.0, 1.0)
    """

    direction: tuple[float, float, float] = (-0.3, 0.4, 1.0)

    def __post_init__(self) -> None:
        try:
            d = tuple(float(c) for c in self.direction)
        except (TypeError, ValueError):
            raise InputError(f"expected three numbers, got {self.direction!r}", "light",
                             "direction") from None
        if len(d) != 3 or not all(math.isfinite(c) for c in d) or not any(d):
            raise InputError(f"expected a finite, non-zero 3-vector, got {self.direction!r}",
                             "light", "direction")
        object.__setattr__(self, "direction", d)

    def unit_direction(self) -> np.ndarray:
        d = np.asarray(self.direction, dtype=np.float64)
        return d / np.linalg.norm(d)


@dataclass(frozen=True)
class Material:
    """Reflection coefficients of the per-vertex diffuse + specular intensity.

    Parameters
    ----------
    ambient : float, optional
        Light reflected whatever the normal, in [0, 1].
    diffuse : float, optional
        Lambertian reflection, in [0, 1]; default 1.
    specular : float, optional
        Phong highlight weight, in [0, 1]; 0 compiles it out.
    shininess : float, optional
        Phong exponent, >= 0; default 20.
    two_sided : bool, optional
        Faces turned away from the viewer are lit with their normal flipped (OpenGL's
        two-sided model), so a side facing away from the light is dark; False lights both
        sides like the front.

    Examples
    --------
    >>> import pystipple as ps
    >>> glossy = ps.Material(diffuse=0.8, specular=0.3, shininess=40.0)
    >>> glossy.specular, glossy.two_sided
    (0.3, True)
    """

    ambient: float = 0.0
    diffuse: float = 1.0
    specular: float = 0.0
    shininess: float = 20.0
    two_sided: bool = True

    def __post_init__(self) -> None:
        for name in ("ambient", "diffuse", "specular", "shininess"):
            object.__setattr__(self, name, _finite_number(getattr(self, name), "material", name,
                                                          low=0.0))
        if not isinstance(self.two_sided, (bool, np.bool_)):
            raise InputError(f"expected true or false, got {self.two_sided!r}", "material",
                             "two_sided")
        object.__setattr__(self, "two_sided", bool(self.two_sided))

    def replace(self, **changes: Any) -> Material:
        return dataclasses.replace(self, **changes)


def normal_matrix(model_view: npt.ArrayLike) -> np.ndarray:
    m = np.asarray(model_view, dtype=np.float64)[:3, :3]
    return np.linalg.inv(m).T


def vertex_intensity(positions: npt.ArrayLike, normals: npt.ArrayLike,
                     model_view: npt.ArrayLike, light: Light, material: Material,
                     orthographic: bool = False, back: bool = False) -> np.ndarray:
    """Reflected intensity per vertex, exactly as surface.vert computes it (unclamped).

    ``back``: the intensity of the side seen from behind (a face turned away
    from the viewer).  With ``material.two_sided`` that side is lit with its
    normal flipped (OpenGL's two-sided model), so it is dark where the front
    is lit; otherwise both sides are lit like the front.
    """
    mv = np.asarray(model_view, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64) @ normal_matrix(mv).T
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    if back and material.two_sided:
        n = -n
    l = light.unit_direction()
    ndl = np.maximum(n @ l, 0.0)
    intensity = material.ambient + material.diffuse * ndl
    if material.specular > 0.0:
        if orthographic:
            view = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
        else:
            eye = np.asarray(positions, dtype=np.float64) @ mv[:3, :3].T + mv[:3, 3]
            view = -eye / np.maximum(np.linalg.norm(eye, axis=-1, keepdims=True), 1e-30)
        h = l + view
        h /= np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-30)
        ndh = np.maximum(np.einsum("...i,...i->...", n, h), 0.0)
        intensity = intensity + material.specular * np.where(ndl > 0.0, ndh ** material.shininess, 0.0)
    return intensity
