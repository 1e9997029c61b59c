"""Tone from shape on a level of detail: carried from the full mesh or recomputed per level?

The head skin at marching-cubes step 1, shaded with tone from occlusion and
curvature (``Tone(ao=1, curvature=1)``), 512 x 512, the head scene's view:
the full mesh against its level at ``--lod 0.5``, once with the full mesh's
terms carried to the level (what pystipple does: each level vertex reads
its nearest full-mesh vertex) and once with the terms computed on the
level itself.  The error is the mean absolute grey difference on the
pixels both cover, and the time what the terms took.

    python -m bench.lod_tone --out bench/results
"""

from __future__ import annotations

import time

import numpy as np


def run(mesh, size=512, lod=0.5):
    import pystipple as ps
    from pystipple.render.mapper import StippleMapper
    from pystipple.render.tone import Tone

    from .lod import _renderer

    tone = Tone(ao=1.0, curvature=1.0)

    def shaded(lod_value, recompute=False):
        renderer = _renderer(mesh, "shade", lod_value)
        actor = renderer.actors[0]
        actor.property = actor.property.replace(tone=tone)
        if recompute:  # the level's own terms: a mapper that carries nothing
            made = {}

            def own(actor, index):
                if index == 0:
                    return actor.mapper
                if index not in made:
                    made[index] = StippleMapper(renderer.levels.chain(actor)[index].mesh,
                                                anchor=actor.mapper.anchor)
                return made[index]
            renderer.levels.mapper = own  # this renderer's service only
        with ps.OffscreenWindow(size, size) as window:
            start = time.perf_counter()
            image = window.render(renderer)
            seconds = time.perf_counter() - start
            mask = window.render_attributes(renderer)["mask"]
        return image, mask, seconds, actor.last_lod

    full, full_mask, full_s, _ = shaded("off")
    out = {"faces": mesh.face_count, "size": size, "lod_px": lod, "full_seconds": round(full_s, 2)}
    for name, recompute in (("carried", False), ("recomputed", True)):
        image, mask, seconds, picked = shaded(lod, recompute)
        both = full_mask & mask
        grey = lambda im: im[..., :3].astype(np.float64).mean(axis=-1) / 255.0  # noqa: E731
        out[name] = {"faces": picked["faces"] if picked else mesh.face_count,
                     "tone_error": float(np.abs(grey(full) - grey(image))[both].mean()),
                     "first_frame_seconds": round(seconds, 2)}
        print(name, out[name], flush=True)
    return out


def main(argv=None):
    from .lod_simplifiers import head_skin_main

    head_skin_main(argv, __doc__.split("\n")[0], run, "lod_tone")


if __name__ == "__main__":
    main()
