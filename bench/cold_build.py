"""The cold build stage by stage, in CPU seconds, beside VTK's one-pass extractors, and
what VTK's surface nets would change in the surfaces (issue 31).

    python -m bench.cold_build --out bench/results [--cases phantom,atlas]

For each case (the 117-label body phantom at 1.5 mm; the 116-label atlas at
0.375 x 0.5 x 0.375 mm of ``bench/scene_init.py``) and its starter scene
(``pystipple scene init``), in one process:

* pystipple's build on one worker (no cache), each stage's CPU seconds: the
  build's stage clocks are pointed at ``time.process_time`` here, so a shared
  machine's load moves them less than wall time would;
* ``vtkSurfaceNets3D`` over every label in one pass (smoothed, VTK's defaults)
  and ``vtkDiscreteFlyingEdges3D`` (no smoothing), CPU seconds of this process
  (VTK may thread: their CPU seconds are all threads');
* per structure, surface nets on the structure's own mask box (the job the
  build would hand it), its CPU seconds against pystipple's extract + smooth
  of that structure, and the sampled Hausdorff distance from its surface to
  today's (``geometry.mesh_distance.sampled_hausdorff``), in mm and in voxels.

Writes ``cold_build.{json,md}``.  Turns: ``--runs`` (medians).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.timing import cpu_model, write_json  # noqa: E402

STAGES = ("read", "extract", "smooth", "prepare", "terms")


def cpu_stage_build(scene_path):
    """pystipple's cold build on one worker, the stages in CPU seconds of this process."""
    import pystipple.scene.build as build
    import pystipple.surfaces.jobs as jobs
    from pystipple.scene import build_scene, load_scene

    clock = types.SimpleNamespace(perf_counter=time.process_time, time=time.time)
    saved = build.time, jobs.time
    build.time = jobs.time = clock  # the stage clocks read CPU time (this bench only)
    try:
        start = time.process_time()
        scene = build_scene(load_scene(scene_path), progress=False, use_cache=False, workers=1)
        total = time.process_time() - start
    finally:
        build.time, jobs.time = saved
    stages = {k: round(getattr(scene.stages, k), 3) for k in STAGES}
    return scene, {"cpu_s": round(total, 3), "stages": stages, "faces": scene.face_count()}


def _image(mask_or_labels, origin=(0.0, 0.0, 0.0)):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    data = np.ascontiguousarray(mask_or_labels.transpose(2, 1, 0)).astype(np.uint8)
    image = vtkImageData()
    image.SetDimensions(mask_or_labels.shape)
    image.SetOrigin(origin)
    image.GetPointData().SetScalars(numpy_to_vtk(data.ravel(), deep=1))
    return image


def _nets(image, high):
    from vtkmodules.vtkFiltersCore import vtkSurfaceNets3D

    nets = vtkSurfaceNets3D()
    nets.SetInputData(image)
    nets.GenerateLabels(high, 1, high)
    nets.SetOutputMeshTypeToTriangles()
    nets.Update()
    return nets.GetOutput()


def one_pass(volume):
    """CPU seconds and faces of surface nets and flying edges over every label at once."""
    from vtkmodules.vtkFiltersGeneral import vtkDiscreteFlyingEdges3D

    labels = volume.data.astype(np.uint8)
    high = int(labels.max())
    out = {}
    start = time.process_time()
    polys = _nets(_image(labels), high)
    out["surface_nets"] = {"cpu_s": round(time.process_time() - start, 3),
                           "faces": polys.GetNumberOfCells()}
    start = time.process_time()
    edges = vtkDiscreteFlyingEdges3D()
    edges.SetInputData(_image(labels))
    edges.GenerateValues(high, 1, high)
    edges.ComputeNormalsOff()
    edges.ComputeGradientsOff()
    edges.Update()
    out["flying_edges"] = {"cpu_s": round(time.process_time() - start, 3),
                           "faces": edges.GetOutput().GetNumberOfCells()}
    return out


def per_structure_nets(scene, volume, spacing=0.5):
    """Surface nets on each built structure's mask box: CPU seconds, and the Hausdorff
    distance of its surface to today's (samples ``spacing`` voxels apart)."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    from pystipple.geometry.mesh import Mesh
    from pystipple.geometry.mesh_distance import sampled_hausdorff
    from pystipple.scene.build import structure_field
    from pystipple.volumes.label_boxes import label_boxes

    boxes = label_boxes(volume)
    voxel = float(min(volume.spacing))
    m = np.asarray(volume.index_to_world(), dtype=np.float64)
    rows = []
    for built in scene.built:
        if built.mesh is None or built.spec.label is None:
            continue
        field = structure_field(built.spec, volume, built.spec.name, boxes)
        start = time.process_time()
        polys = _nets(_image(field.values), 1)
        cpu = time.process_time() - start
        points = vtk_to_numpy(polys.GetPoints().GetData()).astype(np.float64)
        faces = vtk_to_numpy(polys.GetPolys().GetConnectivityArray()).reshape(-1, 3)
        index = points + (np.asarray(field.start, dtype=np.float64) - 1.0)
        theirs = Mesh(index @ m[:3, :3].T + m[:3, 3], faces)
        distance = sampled_hausdorff(theirs, built.mesh, spacing=spacing * voxel)
        rows.append({"structure": built.spec.name, "faces": built.mesh.face_count,
                     "nets_faces": theirs.face_count, "nets_cpu_s": round(cpu, 4),
                     "hausdorff_mm": round(distance.distance, 3),
                     "hausdorff_voxels": round(distance.distance / voxel, 2),
                     "p99_mm": round(max(distance.forward_p99, distance.backward_p99), 3)})
    return rows


def make_case(case, work, spacing=1.5):
    """(label map path, scene path, description) of a case, written under ``work``."""
    if case == "phantom":
        from pystipple.volumes.body_phantom import write_body_phantom

        seg = work / "body.nii.gz"
        write_body_phantom(seg, spacing=spacing)
        name = f"body phantom, 117 labels at {spacing:g} mm"
    else:
        from bench.scene_init import write_big_atlas

        seg, shape = write_big_atlas(work)
        name = f"brain atlas, 116 labels at 0.375 x 0.5 x 0.375 mm ({' x '.join(map(str, shape))})"
    scene = seg.with_name(seg.name.split(".")[0] + ".toml")
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    subprocess.run([sys.executable, "-m", "pystipple", "scene", "init", str(seg), "-o",
                    str(scene), "--force"], check=True, env=env, stdout=subprocess.DEVNULL)
    return seg, scene, name


def run_case(case, work, runs, spacing=1.5, distances=0.5):
    from pystipple.volumes.data_sets import resolve_source

    seg, scene_path, name = make_case(case, work, spacing)
    volume = resolve_source(str(seg), ".", str(seg)).load()
    turns = []
    for _ in range(runs):
        scene, ours = cpu_stage_build(scene_path)
        turns.append({"pystipple": ours, **one_pass(volume)})
        print(f"  {case}: {turns[-1]}", file=sys.stderr, flush=True)
    median = {
        "pystipple_cpu_s": statistics.median(t["pystipple"]["cpu_s"] for t in turns),
        "stages": {k: round(statistics.median(t["pystipple"]["stages"][k] for t in turns), 3)
                   for k in STAGES},
        "surface_nets_cpu_s": statistics.median(t["surface_nets"]["cpu_s"] for t in turns),
        "flying_edges_cpu_s": statistics.median(t["flying_edges"]["cpu_s"] for t in turns)}
    ratios = [t["pystipple"]["cpu_s"] / t["surface_nets"]["cpu_s"] for t in turns]
    median["build_vs_surface_nets_cpu"] = round(statistics.median(ratios), 2)
    median["stages_vs_surface_nets_cpu"] = {
        k: round(v / median["surface_nets_cpu_s"], 2) for k, v in median["stages"].items()}
    structures = per_structure_nets(scene, volume, distances) if distances else []
    return {"case": name, "faces": turns[0]["pystipple"]["faces"],
            "surface_nets_faces": turns[0]["surface_nets"]["faces"], "turns": turns,
            "median": median, "structures": structures}


def write(out_dir, result):
    from pystipple.files.atomic import atomic_output

    write_json(out_dir / "cold_build.json", result)
    lines = ["# The cold build stage by stage (issue 31)", "",
             f"CPU: {result['cpu']}, {result['cores']} cores; {result['note']} (load average "
             f"{result['load']}).  CPU seconds in one process, the build on one worker; "
             f"medians of {result['runs']} turns.", "", f"Command: `{result['command']}`", ""]
    for case in result["cases"]:
        med = case["median"]
        lines += [f"## {case['case']}", "",
                  f"pystipple: {case['faces']} faces; surface nets: "
                  f"{case['surface_nets_faces']} faces.", "",
                  "| stage | CPU s | x surface nets (one pass, all labels) |", "|---|---:|---:|"]
        lines += [f"| {k} | {v:.2f} | {med['stages_vs_surface_nets_cpu'][k]:.2f} |"
                  for k, v in med["stages"].items()]
        lines += [f"| **whole build** | {med['pystipple_cpu_s']:.2f} | "
                  f"{med['build_vs_surface_nets_cpu']:.2f} |",
                  f"| surface nets, all labels, smoothed | {med['surface_nets_cpu_s']:.2f} | 1 |",
                  f"| flying edges, all labels | {med['flying_edges_cpu_s']:.2f} | "
                  f"{med['flying_edges_cpu_s'] / med['surface_nets_cpu_s']:.2f} |", ""]
        s = case["structures"]
        if s:
            h = [r["hausdorff_voxels"] for r in s]
            lines += ["Surface nets on each structure's own box, against today's surfaces "
                      f"(sampled Hausdorff, samples {result['distance_spacing']:g} voxels "
                      f"apart): median {statistics.median(h):.2f} voxels, largest "
                      f"{max(h):.2f}; their CPU seconds together "
                      f"{sum(r['nets_cpu_s'] for r in s):.2f} against extract + smooth "
                      f"{med['stages']['extract'] + med['stages']['smooth']:.2f}.", "",
                      "| structure | faces | surface nets faces | Hausdorff mm | voxels | "
                      "p99 mm |", "|---|---:|---:|---:|---:|---:|"]
            lines += [f"| {r['structure']} | {r['faces']} | {r['nets_faces']} | "
                      f"{r['hausdorff_mm']:.2f} | {r['hausdorff_voxels']:.2f} | "
                      f"{r['p99_mm']:.2f} |" for r in sorted(s, key=lambda r: -r["faces"])]
            lines.append("")
    with atomic_output(out_dir / "cold_build.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    p.add_argument("--cases", default="phantom,atlas", help="phantom, atlas or both")
    p.add_argument("--runs", type=int, default=3, help="turns per case (medians)")
    p.add_argument("--note", default="preliminary: measured on a loaded machine")
    p.add_argument("--phantom-spacing", type=float, default=1.5, help="mm (smaller: slower)")
    p.add_argument("--distance-spacing", type=float, default=0.5,
                   help="voxels between the distance samples; 0: no surface nets per "
                        "structure (an older tree's stages only)")
    args = p.parse_args(argv)
    result = {"command": " ".join(["python -m bench.cold_build"] + (argv or sys.argv[1:])),
              "cpu": cpu_model(), "cores": os.cpu_count(), "note": args.note,
              "runs": args.runs, "distance_spacing": args.distance_spacing, "cases": []}
    with tempfile.TemporaryDirectory(prefix="pystipple-cold-") as folder:
        for case in [c for c in args.cases.split(",") if c]:
            if case not in ("phantom", "atlas"):
                p.error(f"--cases: unknown {case!r}; use phantom or atlas")
            work = Path(folder) / case
            work.mkdir()
            result["cases"].append(run_case(case, work, args.runs, args.phantom_spacing,
                                            args.distance_spacing))
    result["load"] = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    write(args.out, result)
    print(json.dumps([{"case": c["case"], **c["median"]} for c in result["cases"]], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
