"""What building a level chain costs, and how its stored errors compare with the exact measure.

For the head CT's skin at marching-cubes step 1 (371,532 faces; -300 HU,
largest component, Taubin 10, as ``bench.lod`` draws it) and for generated
meshes (a bumpy sphere, a thin bent slab, the slab 1e5 from the origin, the
sphere with zero-area and tiny triangles):

* the chain's build (``surfaces.levels.build_levels``, no cache): wall and
  CPU seconds;
* per level: the stored error (``fast_hausdorff``, taken not to decrease
  down the chain) against ``sampled_hausdorff`` (the first chains' measure:
  the same samples, every one measured exactly by pymeshlab) and, for the
  generated meshes, against the branch-and-bound's ``hausdorff_bound``
  (``seen``: a distance some point has; ``bound``: no point is farther).

    python -m bench.lod_build --out bench/results        # a few minutes
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np


def generated():
    import trimesh

    from pystipple.geometry.mesh import Mesh

    s = trimesh.creation.icosphere(6, radius=10.0)
    v = s.vertices * (1.0 + 0.08 * np.sin(3 * s.vertices[:, :1]) * np.cos(2 * s.vertices[:, 1:2]))
    bumpy = Mesh(v, s.faces, name="bumpy sphere")
    slab = trimesh.creation.box(extents=(40.0, 24.0, 0.3))
    sv, sf = trimesh.remesh.subdivide_to_size(slab.vertices, slab.faces, max_edge=0.45)
    sv = np.array(sv)
    sv[:, 2] += 4.0 * np.sin(sv[:, 0] / 4.0)
    fold = Mesh(sv, sf, name="thin bent slab")
    far = Mesh(sv + np.array([1e5, -1e5, 2e5]), sf, name="slab at 1e5")
    f = bumpy.faces
    n = len(bumpy.vertices)
    tiny = bumpy.vertices[f[100:400, 0]][:, None] + 1e-6 * np.array([[0, 0, 0], [1, 0, 0],
                                                                    [0, 1, 0]])[None]
    degenerate = Mesh(np.concatenate([bumpy.vertices, tiny.reshape(-1, 3)]),
                      np.concatenate([f, np.c_[f[:100, 0], f[:100, 0], f[:100, 1]],
                                      n + np.arange(900).reshape(300, 3)]),
                      name="sphere, degenerate and tiny triangles")
    return [bumpy, fold, far, degenerate]


def measure(mesh, bound=False):
    from pystipple.geometry.mesh_distance import (distance_target, hausdorff_bound,
                                                  sampled_hausdorff)
    from pystipple.surfaces.levels import build_levels

    start, cpu = time.perf_counter(), time.process_time()
    chain = build_levels(mesh)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    target = distance_target(mesh)
    rows = []
    for k, level in enumerate(chain.levels[1:], start=1):
        t = time.perf_counter()
        exact = sampled_hausdorff(level.mesh, mesh, reference_target=target)
        row = {"level": k, "faces": level.faces, "stored_mm": round(level.error, 5),
               "sampled_hausdorff_mm": round(exact.distance, 5),
               "sampled_seconds": round(time.perf_counter() - t, 2)}
        if bound and level.faces <= 40_000:
            b = hausdorff_bound(level.mesh, mesh, tolerance=0.02 * level.error)
            row.update(bound_seen_mm=round(b.seen, 5), bound_mm=round(b.bound, 5),
                       bound_converged=b.forward.converged and b.backward.converged)
        rows.append(row)
        print(json.dumps({"mesh": mesh.name, **row}), flush=True)
    return {"mesh": mesh.name, "faces": mesh.face_count, "build_seconds": round(wall, 2),
            "build_cpu_seconds": round(cpu, 2), "levels": rows}


def markdown(result):
    lines = [f"{result['cpu']}, {result['cores']} cores, load average {result['load']}", ""]
    for m in result["meshes"]:
        lines += [f"**{m['mesh']}** ({m['faces']:,} faces): chain built in "
                  f"{m['build_seconds']} s ({m['build_cpu_seconds']} s CPU)", "",
                  "| level | faces | stored error | sampled_hausdorff (exact) | seen (b&b) | "
                  "bound (b&b) |", "|---|---|---|---|---|---|"]
        for r in m["levels"]:
            lines.append(f"| {r['level']} | {r['faces']:,} | {r['stored_mm']} | "
                         f"{r['sampled_hausdorff_mm']} | {r.get('bound_seen_mm', '')} | "
                         f"{r.get('bound_mm', '')} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None):
    from .lod_simplifiers import head_skin_or_exit, machine

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("bench/results"))
    parser.add_argument("--no-skin", action="store_true", help="the generated meshes only")
    args = parser.parse_args(argv)
    meshes = []
    if not args.no_skin:
        skin = head_skin_or_exit()
        meshes.append(measure(skin))
    meshes += [measure(m, bound=True) for m in generated()]
    result = {**machine(), "load": os.getloadavg()[0], "meshes": meshes}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "lod_build.json").write_text(json.dumps(result, indent=1) + "\n")
    (args.out / "lod_build.md").write_text(markdown(result))
    print(markdown(result))


if __name__ == "__main__":
    main()
