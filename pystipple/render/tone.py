"""Tone from shape: which shape terms darken or lighten a structure (frozen), and the float64
twin of how ``glsl120/surface.vert`` folds them into the reflected intensity.

With reflected intensity I, per-vertex ambient occlusion o in [0, 1]
(``geometry.occlusion``), signed curvature c in [-1, 1] (concave < 0,
convex > 0; ``geometry.shape_tone``) and depth d in [0, 1] across the
scene's depth range (0: its nearest corner, 1: its farthest):

    s  = (1 - ao * o) * (1 + curvature * c)      per vertex, precomputed
    I' = I * s + depth * d * (1 - I * s)         per vertex, each frame

so occluded and concave parts get more dots, convex caps fewer, and far
context fades towards the paper.  Weights are in [0, 1]; zero leaves the
term out (its data is not even computed).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from ..errors import InputError

TERMS = ("ao", "curvature", "depth")
# What --tone ao,curvature,depth gives each term named without a weight.
DEFAULT_WEIGHTS = {"ao": 0.6, "curvature": 0.4, "depth": 0.5}
# The vertex attribute a caller's own GL program feeds (see render.gl.stipple_program).
ATTRIBUTE = "tone_shape"


@dataclass(frozen=True)
class Tone:
    """Tone from shape: how much ambient occlusion, curvature and depth darken a surface.

    The stippled intensity is the reflected light times ``(1 - ao * o) * (1 + curvature * c)``
    per vertex, moved towards white by ``depth`` with the distance from the eye.

    Parameters
    ----------
    ao : float, optional
        Weight of ambient occlusion, in [0, 1].
    curvature : float, optional
        Weight of signed curvature (concave parts darker, convex caps lighter), in [0, 1].
    depth : float, optional
        Weight of depth cueing (far parts lighter), in [0, 1].

    Examples
    --------
    >>> import pystipple as ps
    >>> ps.Tone(ao=0.6, curvature=0.4).terms
    ('ao', 'curvature')
    >>> ps.Tone.parse("ao=0.5,depth").depth  # a term without a weight gets its default
    0.5
    """

    ao: float = 0.0
    curvature: float = 0.0
    depth: float = 0.0

    def __post_init__(self) -> None:
        for name in TERMS:
            w = getattr(self, name)
            if isinstance(w, bool) or not isinstance(w, (int, float, np.integer, np.floating)) \
                    or not (math.isfinite(w) and 0.0 <= w <= 1.0):
                raise InputError(f"must be a weight in [0, 1], got {w!r}", "tone", name)
            object.__setattr__(self, name, float(w))

    @classmethod
    def of(cls, value: Tone | dict[str, float] | bool | None) -> Tone | None:
        """A Tone from a Tone, a dict of weights, True (every term at its default weight),
        or None/False; None when no weight is above zero."""
        if value is None or value is False:
            return None
        if value is True:
            value = cls(**DEFAULT_WEIGHTS)
        elif isinstance(value, dict):
            unknown = set(value) - set(TERMS)
            if unknown:
                raise InputError(f"unknown key {sorted(unknown)[0]!r} (known keys: "
                                 f"{', '.join(TERMS)})", "property", "tone")
            value = cls(**value)
        elif not isinstance(value, cls):
            raise InputError(f"expected a Tone, a table of weights or true/false, got {value!r}",
                             "property", "tone")
        return value if value.active else None

    @classmethod
    def parse(cls, text: str, source: str = "--tone") -> Tone | None:
        """``ao``, ``ao,curvature,depth``, ``ao=0.5,curvature=0.3`` or ``none`` (the CLI's)."""
        text = text.strip()
        if text.lower() == "none":
            return None
        weights: dict[str, float] = {}
        for item in text.split(","):
            name, _, weight = item.strip().partition("=")
            name = name.strip()
            if name not in TERMS:
                raise InputError(f"unknown tone term {name!r}; use {', '.join(TERMS)} or none, "
                                 f"optionally with weights (ao=0.5,depth=0.3)", source)
            if name in weights:
                raise InputError(f"{name!r} is given twice", source)
            if weight.strip():
                try:
                    value = float(weight)
                except ValueError:
                    raise InputError(f"weight of {name!r} must be a number in [0, 1], got "
                                     f"{weight.strip()!r}", source) from None
                if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                    raise InputError(f"weight of {name!r} must lie in [0, 1], got {value:g}",
                                     source)
            else:
                value = DEFAULT_WEIGHTS[name]
            weights[name] = value
        return cls.of(weights)

    @property
    def active(self) -> bool:
        return any(getattr(self, name) > 0.0 for name in TERMS)

    @property
    def uses_shape(self) -> bool:
        """Needs the per-vertex attribute (ambient occlusion or curvature)."""
        return self.ao > 0.0 or self.curvature > 0.0

    @property
    def shape_key(self) -> tuple[float, float]:
        """The weights the per-vertex attribute depends on (what its caches are keyed by)."""
        return (self.ao, self.curvature)

    @property
    def terms(self) -> tuple[str, ...]:
        return tuple(name for name in TERMS if getattr(self, name) > 0.0)

    def replace(self, **changes: Any) -> Tone:
        return dataclasses.replace(self, **changes)

    def describe(self) -> dict[str, Any]:
        return {"terms": list(self.terms), "ao": self.ao, "curvature": self.curvature,
                "depth": self.depth}


def shader_defines(tone: Tone | None) -> tuple[str, ...]:
    """The ``#define`` names ``tone`` adds to the surface program (none for None)."""
    if tone is None:
        return ()
    return tuple(name for name, on in (("DEPTH_CUE", tone.depth > 0.0),
                                       ("TONE_SHAPE", tone.uses_shape)) if on)


def shape_factor(occlusion: npt.ArrayLike, curvature: npt.ArrayLike, tone: Tone) -> np.ndarray:
    """s = (1 - ao * o) * (1 + curvature * c), float64 per vertex (the attribute's value)."""
    o = np.asarray(occlusion, dtype=np.float64)
    c = np.asarray(curvature, dtype=np.float64)
    return (1.0 - tone.ao * o) * (1.0 + tone.curvature * c)


def depth_range(bounds: npt.ArrayLike, view: npt.ArrayLike) -> tuple[float, float]:
    """(nearest, farthest) eye-space distance along the view axis of ``bounds``' corners."""
    # circle: it loads pystipple.render, whose __init__ imports this one
    from .camera import box_corners

    v = np.asarray(view, dtype=np.float64)
    depth = -(box_corners(bounds) @ v[2, :3] + v[2, 3])
    return float(depth.min()), float(depth.max())


def depth_fraction(positions: npt.ArrayLike, model_view: npt.ArrayLike,
                   near_far: tuple[float, float]) -> np.ndarray:
    """d in [0, 1] per vertex: where its eye-space depth lies in ``near_far``."""
    p = np.asarray(positions, dtype=np.float64)
    mv = np.asarray(model_view, dtype=np.float64)
    depth = -(p @ mv[2, :3] + mv[2, 3])
    near, far = near_far
    return np.clip((depth - near) * depth_scale(near_far), 0.0, 1.0)


def depth_scale(near_far: tuple[float, float]) -> float:
    """1 / (far - near), kept finite for a flat scene."""
    near, far = near_far
    return 1.0 / max(far - near, 1e-12 * max(abs(near), abs(far), 1e-30))


def toned_intensity(intensity: npt.ArrayLike, tone: Tone | None,
                    shape: npt.ArrayLike | None = None,
                    depth: npt.ArrayLike | None = None) -> np.ndarray:
    """I' from the reflected intensity I (``lighting.vertex_intensity``), exactly as
    surface.vert computes it: ``shape`` from ``shape_factor``, ``depth`` from
    ``depth_fraction`` (either None when its weights are zero)."""
    i = np.asarray(intensity, dtype=np.float64)
    if tone is None:
        return i
    if tone.uses_shape:
        i = i * np.asarray(shape, dtype=np.float64)
    if tone.depth > 0.0:
        i = i + tone.depth * np.asarray(depth, dtype=np.float64) * (1.0 - i)
    return i


class _WithTone(Protocol):
    @property
    def tone(self) -> Tone | None: ...


class _ShapeTerms(Protocol):
    def tone_shape(self, tone: Tone) -> np.ndarray: ...


class TonedActor(Protocol):
    """What ``precompute`` reads of an actor: a ``render.actor.Actor``, named by its shape
    because ``actor`` imports this module (through ``mapper`` and ``property``)."""

    @property
    def name(self) -> str: ...

    @property
    def mapper(self) -> _ShapeTerms: ...

    @property  # last: below it, "property" would name this member
    def property(self) -> _WithTone: ...


def precompute(actors: Iterable[TonedActor], progress: bool | None = False) -> list[str]:
    """Make the shape terms of every actor whose tone needs them, now rather than inside the
    first frame, with a progress bar when ``progress`` (None: on a terminal only); returns
    the names of the actors done."""
    pending = [a for a in actors if a.property.tone is not None and a.property.tone.uses_shape]
    if not pending:
        return []
    from ..files.progress import progress_bar  # start-up: on the path of every command

    bar = progress_bar(pending, desc="tone from shape", unit="structure",
                       disable=None if progress is None else not progress)
    for actor in bar:
        bar.set_postfix_str(actor.name)
        actor.mapper.tone_shape(actor.property.tone)
    return [a.name for a in pending]
