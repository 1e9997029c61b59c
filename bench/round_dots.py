"""Round against square dots in rendered frames: ink per covered pixel and frame time.

    python bench/round_dots.py [--size 256] [--frames 5]

Writes bench/results/round_dots.json: for a sphere and a torus at 2, 3, 4
and 6 px per texel, the share of covered pixels that are ink with each dot
shape (round dots are meant to keep it) and the median frame time.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pystipple.render.renderer import Renderer  # noqa: E402
from pystipple.render.gl.window import OffscreenWindow  # noqa: E402
from pystipple.texture.tone_texture import default_texture  # noqa: E402

RESULTS = ROOT / "bench" / "results"


def meshes():
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh

    return {"sphere": from_trimesh(trimesh.creation.icosphere(4), name="sphere"),
            "torus": from_trimesh(trimesh.creation.torus(1.0, 0.4, major_sections=96,
                                                         minor_sections=48), name="torus")}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--size", type=int, default=256, help="window size in pixels (default 256)")
    p.add_argument("--frames", type=int, default=5, help="timed frames per case (default 5)")
    args = p.parse_args(argv)
    texture = default_texture()
    rows = []
    with OffscreenWindow(args.size, args.size) as window:
        for name, mesh in meshes().items():
            for px in (2, 3, 4, 6):
                row = {"mesh": name, "texel_px": px}
                for shape in ("square", "round"):
                    r = Renderer(texture=texture)
                    r.add_actor(mesh, style="stipple", texture_screen_size=px * texture.size,
                                dot_shape=shape)
                    r.reset_camera()
                    r.camera.elevation(30).zoom(1.3)
                    image = window.render(r)
                    mask = window.render_attributes(r)["mask"]
                    times = []
                    for _ in range(args.frames):
                        start = time.perf_counter()
                        window.render(r)
                        times.append(1000.0 * (time.perf_counter() - start))
                    row[shape] = {"ink": float(np.mean(image[..., 0][mask] < 128)),
                                  "frame_ms": float(np.median(times)),
                                  "dots": r.last_frame[0]["dots"]}
                row["ink_ratio"] = row["round"]["ink"] / row["square"]["ink"]
                print(f"{name:>6} {px} px/texel: ink square {row['square']['ink']:.4f} round "
                      f"{row['round']['ink']:.4f} (x{row['ink_ratio']:.3f}); frame "
                      f"{row['square']['frame_ms']:.1f} -> {row['round']['frame_ms']:.1f} ms")
                rows.append(row)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "round_dots.json").write_text(json.dumps({"window": args.size, "rows": rows},
                                                        indent=1))
    print("wrote bench/results/round_dots.json")


if __name__ == "__main__":
    main()
