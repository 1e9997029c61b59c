"""Which simplifier makes the levels of detail: speed and measured error on a native mesh.

The head CT's skin at marching-cubes step 1 (largest component, Taubin 10,
-300 HU as the Table 1 rows use: 371,532 faces with the Debian package
invesalius-examples) is simplified to 1/2, 1/4 and 1/8 of its faces by

* pymeshlab's quadric edge collapse (the project's decimation settings),
* fast-simplification (Fast-Quadric-Mesh-Simplification),
* meshoptimizer's ``simplify`` (its error reported with SimplifyErrorAbsolute),

each measured the same way: ``geometry.mesh_distance.sampled_hausdorff``
against the full mesh (largest and 99th-percentile distance both ways,
exact point-to-surface distances).  Then the chain pystipple builds
(``surfaces.levels.build_levels``: fast-simplification's collapses replayed
per level, repaired where closer, errors by ``fast_hausdorff``) is timed
and measured.  The simplifiers that are not installed are skipped and
listed as such.

    python -m bench.lod_simplifiers --out bench/results
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

from .meshes import SKIN_HU


def native_head_skin():
    """The head skin at marching-cubes step 1, as a Mesh (None without the head CT)."""
    from dataclasses import replace

    from pystipple.errors import InputError
    from pystipple.scene import build_scene, load_scene

    scenes = Path(__file__).resolve().parents[1] / "scenes"
    loaded = load_scene(scenes / "head.toml")
    spec = next(s for s in loaded.structures if s.name == "skin")
    full = replace(spec, threshold=SKIN_HU, filters=dict(spec.filters, decimate=0, step=1))
    try:
        return build_scene(replace(loaded, structures=[full]), progress=False).built[0].mesh
    except InputError:
        return None


def _pymeshlab(mesh, target):
    """pymeshlab's quadric edge collapse with the project's decimation settings (the
    simplifier of the first level chains)."""
    import pymeshlab

    from pystipple.geometry.mesh import Mesh

    c = mesh.center
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices - c, mesh.faces.astype(np.int32)))
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(target), preservenormal=True,
                                                preservetopology=True, optimalplacement=True,
                                                planarquadric=True, qualitythr=0.3,
                                                autoclean=True)
    m = ms.current_mesh()
    faces = np.asarray(m.face_matrix(), dtype=np.int64)
    used = np.unique(faces)
    remap = np.full(len(m.vertex_matrix()), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(np.asarray(m.vertex_matrix(), float)[used] + c, remap[faces]), None


def _fast_simplification(mesh, target):
    import fast_simplification

    from pystipple.geometry.mesh import Mesh

    c = mesh.center
    v, f = fast_simplification.simplify(mesh.vertices - c, mesh.faces.astype(np.int32),
                                        target_reduction=1.0 - target / mesh.face_count)
    return Mesh(np.asarray(v, float) + c, np.asarray(f)), None


def _meshoptimizer(mesh, target):
    import meshoptimizer

    from pystipple.geometry.mesh import Mesh

    c = mesh.center
    index = np.ascontiguousarray(mesh.faces.reshape(-1).astype(np.uint32))
    out = np.zeros_like(index)
    error = np.zeros(1, np.float32)
    count = meshoptimizer.simplify(out, index, np.ascontiguousarray(
        (mesh.vertices - c).astype(np.float32)), target_index_count=3 * int(target),
        target_error=1e9, options=meshoptimizer.SIMPLIFY_ERROR_ABSOLUTE, result_error=error)
    faces = out[:count].reshape(-1, 3).astype(np.int64)
    used = np.unique(faces)
    remap = np.full(len(mesh.vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(mesh.vertices[used], remap[faces]), float(error[0])


SIMPLIFIERS = {"pymeshlab": ("pymeshlab", _pymeshlab),
               "fast-simplification": ("fast_simplification", _fast_simplification),
               "meshoptimizer": ("meshoptimizer", _meshoptimizer)}


def run(mesh, fractions=(2, 4, 8)):
    import importlib.util

    from pystipple.geometry.mesh_distance import distance_target, sampled_hausdorff
    from pystipple.surfaces.levels import build_levels

    target = distance_target(mesh)
    rows, skipped = [], []
    for name, (module, simplify) in SIMPLIFIERS.items():
        if importlib.util.find_spec(module) is None:
            skipped.append(name)
            continue
        for fraction in fractions:
            start = time.perf_counter()
            level, claim = simplify(mesh, mesh.face_count // fraction)
            seconds = time.perf_counter() - start
            d = sampled_hausdorff(level, mesh, reference_target=target)
            rows.append({"simplifier": name, "target": f"1/{fraction}", "faces": level.face_count,
                         "seconds": round(seconds, 2), "hausdorff_mm": round(d.distance, 4),
                         "forward_p99_mm": round(d.forward_p99, 4),
                         "backward_p99_mm": round(d.backward_p99, 4),
                         "reported_error_mm": None if claim is None else round(claim, 4)})
            print(json.dumps(rows[-1]), flush=True)
    start = time.perf_counter()
    chain = build_levels(mesh)
    chain_seconds = time.perf_counter() - start
    return {"rows": rows, "skipped": skipped,
            "chain": {"seconds": round(chain_seconds, 1), "faces": chain.face_counts,
                      "error_mm": [round(float(e), 4) for e in chain.errors]}}


def head_skin_or_exit():
    """``native_head_skin()``, or the command stops saying what to install."""
    mesh = head_skin_or_exit()
    return mesh


def head_skin_main(argv, description, run, name):
    """The command line of a bench that measures the head skin: ``run(mesh)``'s result with
    the machine, written to ``--out``/``name``.json and printed."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", type=Path, default=Path("bench/results"))
    args = parser.parse_args(argv)
    result = run(head_skin_or_exit())
    result.update(machine())
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"{name}.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


def machine():
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in
                   subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines()
                   if line.startswith("Model name"))
    except Exception:
        cpu = platform.processor()
    import os

    return {"cpu": cpu, "cores": os.cpu_count()}


def markdown(result):
    lines = [f"Head skin, marching-cubes step 1: {result['faces']:,} faces. "
             f"{result['machine']['cpu']}, {result['machine']['cores']} cores.", "",
             "| simplifier | target | faces | seconds | Hausdorff (mm) | p99 level->full | "
             "p99 full->level | its own error (mm) |", "|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        lines.append(f"| {r['simplifier']} | {r['target']} | {r['faces']:,} | {r['seconds']} | "
                     f"{r['hausdorff_mm']} | {r['forward_p99_mm']} | {r['backward_p99_mm']} | "
                     f"{'' if r['reported_error_mm'] is None else r['reported_error_mm']} |")
    c = result["chain"]
    lines += ["", f"pystipple's chain (fast-simplification, replayed and repaired): "
                  f"{c['seconds']} s",
              "", "| level | faces | error (mm) |", "|---|---|---|"]
    lines += [f"| {k} | {f:,} | {e} |" for k, (f, e) in enumerate(zip(c["faces"], c["error_mm"]))]
    if result["skipped"]:
        lines += ["", "Not installed, skipped: " + ", ".join(result["skipped"])]
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("bench/results"))
    args = parser.parse_args(argv)
    mesh = head_skin_or_exit()
    result = run(mesh)
    result.update(faces=mesh.face_count, machine=machine())
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "lod_simplifiers.json").write_text(json.dumps(result, indent=1) + "\n")
    (args.out / "lod_simplifiers.md").write_text(markdown(result))
    print(markdown(result))


if __name__ == "__main__":
    main()
