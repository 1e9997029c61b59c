"""SplitWindow: one frame drawn in parts by several contexts on their own threads.

llvmpipe runs a context's vertex and set-up work on one thread, so a large
opaque mesh keeps one core busy while the other waits.  Here each context
draws a contiguous slice of every opaque mesh's clusters (the same
projection and the same cube levels), and the parts are merged by depth
(``render.compositing``).  Scenes with translucent actors, whose blending
depends on drawing order, are drawn whole by the first context.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING

import numpy as np

from ...machine import load_average, usable_cores
from ..compositing import composite_by_depth
from .window import OffscreenWindow

if TYPE_CHECKING:
    from ..renderer import Renderer

# Faces a frame must hold before two contexts beat one: measured on Table 1's meshes (Intel
# Xeon, 2 cores, llvmpipe, 512 x 512) the split lost below about 170k faces and won 1.10-1.14x
# at Thorax's 325k; set with a margin, because a busy machine moves the break-even up.
SPLIT_MIN_FACES = 250_000


def split_pays(renderer: Renderer, cores: int | None = None, load: float | None = None,
               min_faces: int = SPLIT_MIN_FACES) -> bool:
    """Whether a SplitWindow of two parts should draw ``renderer``'s frames (GL-free).

    Only opaque scenes split; their visible faces must reach ``min_faces``,
    and a second core must be free to draw the second part: ``cores`` (usable
    by this process) less the ``load`` average at least 1.  On a busy machine
    the split measured 0.77-0.96x: its parts then only take turns.
    """
    visible = [a for a in renderer.actors if a.visible]
    if not visible or any(a.property.translucent for a in visible):
        return False
    cores = usable_cores() if cores is None else cores
    load = load_average() if load is None else load
    return cores >= 2 and cores - load >= 1.0 \
        and sum(a.mapper.face_count for a in visible) >= min_faces


class SplitWindow:
    def __init__(self, width: int = 512, height: int | None = None, parts: int = 2,
                 platform: str | None = None) -> None:
        if parts < 1:
            raise ValueError(f"parts must be at least 1, got {parts}")
        height = width if height is None else height
        self.width, self.height, self.parts = int(width), int(height), int(parts)
        # One thread per context: a context stays current on the thread that made it.
        self._threads = [ThreadPoolExecutor(max_workers=1) for _ in range(self.parts)]
        self.windows = [t.submit(OffscreenWindow, width, height, platform).result()
                        for t in self._threads]

    def splits(self, renderer: Renderer) -> bool:
        """Whether a frame of ``renderer`` is drawn in parts (no translucent actor)."""
        visible = [a for a in renderer.actors if a.visible]
        return self.parts > 1 and bool(visible) and not any(a.property.translucent
                                                            for a in visible)

    def render(self, renderer: Renderer) -> np.ndarray:
        """Draw a frame; return it as an (H, W, 4) uint8 array, top row first."""
        if not self.splits(renderer):
            return self._threads[0].submit(self.windows[0].render, renderer).result()
        states = renderer.advance_levels(self.height, self.width)
        jobs = [thread.submit(window.render_part, renderer, states, (k, self.parts))
                for k, (thread, window) in enumerate(zip(self._threads, self.windows))]
        parts = [job.result() for job in jobs]
        image, _ = composite_by_depth([p[0] for p in parts], [p[1] for p in parts])
        records = parts[0][2]
        for record, *others in zip(records, *(p[2] for p in parts[1:]), strict=True):
            record.drawn_faces += sum(o.drawn_faces for o in others)
        renderer.last_frame = [r.as_dict() for r in records]
        return image

    def close(self) -> None:
        for thread, window in zip(self._threads, self.windows):
            thread.submit(window.close).result()
            thread.shutdown()

    def __enter__(self) -> SplitWindow:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
