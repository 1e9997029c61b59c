"""The issue's own check: a 36-frame ``pystipple animate --json`` of the head skin, --lod 0.5
against --lod off, by its ``seconds``.

The skin (371,532 faces, ``bench.lod_simplifiers.native_head_skin``) is
written as a PLY file; its levels are built first by a one-frame
``animate --lod 0.5`` into a fresh cache folder (timed: the cold build as a
user meets it), then both modes run ``--rounds`` times, alternating, each
in its own process.

    python -m bench.lod_animate --out bench/results      # a few minutes
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def animate(ply, out, lod, frames, env):
    command = [sys.executable, "-m", "pystipple", "animate", str(ply), "-o", str(out),
               "--frames", str(frames), "--size", "512", "--json", "--no-progress",
               "--lod", str(lod)]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    if done.returncode:
        raise SystemExit(f"{' '.join(command)}: {done.stderr.strip()}")
    return json.loads(done.stdout), time.perf_counter() - start


def main(argv=None):
    import trimesh

    from .lod_simplifiers import head_skin_or_exit, machine

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("bench/results"))
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=36)
    args = parser.parse_args(argv)
    mesh = head_skin_or_exit()
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        ply = folder / "skin.ply"
        trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).export(ply)
        env = dict(os.environ, PYSTIPPLE_CACHE=str(folder / "cache"),
                   PYTHONPATH=os.pathsep.join([str(Path(__file__).resolve().parents[1]),
                                               os.environ.get("PYTHONPATH", "")]))
        _, cold = animate(ply, folder / "first", 0.5, 1, env)
        _, warm = animate(ply, folder / "again", 0.5, 1, env)
        seconds = {"off": [], "0.5": []}
        lod = None
        for round_ in range(args.rounds):
            for mode in ("off", "0.5"):
                out = folder / f"frames-{'off' if mode == 'off' else 'lod'}-{round_}"
                report, _ = animate(ply, out, mode, args.frames, env)
                seconds[mode].append(report["seconds"])
                if mode == "0.5":
                    lod = report.get("structures", [{}])[0].get("lod")
    best = {k: min(v) for k, v in seconds.items()}
    result = {**machine(), "load": os.getloadavg()[0], "faces": mesh.face_count,
              "frames": args.frames, "seconds": seconds,
              "speedup_fastest": round(best["off"] / best["0.5"], 2),
              "speedup_mean": round(sum(seconds["off"]) / sum(seconds["0.5"]), 2),
              "one_frame_cold_seconds": round(cold, 2), "one_frame_warm_seconds": round(warm, 2),
              "lod": lod}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "lod_animate.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
