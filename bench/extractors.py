"""Label map to surfaces: which extractor, on speed and on surface error (issue 23).

    python -m bench.extractors --out bench/results

Speed: every one of the 117 labels of the body phantom at 1.5 mm (333 x 333 x
600), each as its own surface.  Error: the neck phantom's structures 2-12
against their analytic surfaces (``volumes.neck_phantom``), mean and 95th
percentile distance of points sampled on the surface, in mm.  Extractors:

- ``skimage-box``: pystipple's own, scikit-image marching cubes inside each
  label's box (the same surface as on the whole grid);
- ``skimage-box+taubin10``: the same with 10 Taubin iterations (pymeshlab), a
  smoothed surface from the ``volumes`` extra;
- ``vtk-flying-edges``: vtkDiscreteFlyingEdges3D, all labels in one pass;
- ``vtk-surface-nets``: vtkSurfaceNets3D, all labels in one pass, smoothed
  (VTK's defaults), each label's surface the boundary polygons it is on;
- ``zmesh``: zmesh's multi-label marching cubes, one pass, when installed.

Writes ``extractors.{json,md}``.  Timings on a loaded machine are preliminary.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from bench.timing import cpu_model  # noqa: E402
from pystipple.geometry.mesh import Mesh  # noqa: E402

SAMPLES = 6000


def skimage_box(volume, labels, smooth=False):
    from pystipple.surfaces.extraction import extract_surface
    from pystipple.surfaces.smoothing import smooth as taubin
    from pystipple.volumes.label_boxes import label_boxes

    from pystipple.errors import InputError

    boxes = label_boxes(volume)
    out = {}
    for label in labels:
        mesh = extract_surface(volume, labels=label, boxes=boxes)
        if smooth:
            try:
                mesh = taubin(mesh, "taubin", 10)
            except InputError:  # the volume guard refused a thin structure: kept unsmoothed
                pass
        out[label] = mesh
    return out


def _vtk_image(volume):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    assert np.allclose(volume.direction, np.eye(3))  # both phantoms are axis-aligned
    data = np.ascontiguousarray(volume.data.transpose(2, 1, 0)).astype(np.int16)  # x fastest
    image = vtkImageData()
    image.SetDimensions(volume.shape)
    image.SetSpacing(volume.spacing)
    image.SetOrigin(volume.origin)
    image.GetPointData().SetScalars(numpy_to_vtk(data.ravel(), deep=1))
    return image


def _polys(polydata, keep):
    """Triangles of ``polydata`` whose cells ``keep`` selects, as a Mesh."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    points = vtk_to_numpy(polydata.GetPoints().GetData()).astype(np.float64)
    cells = vtk_to_numpy(polydata.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    faces = cells[keep]
    used = np.unique(faces)
    remap = np.full(len(points), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(points[used], remap[faces])


def vtk_flying_edges(volume, labels):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkFiltersGeneral import vtkDiscreteFlyingEdges3D

    edges = vtkDiscreteFlyingEdges3D()
    edges.SetInputData(_vtk_image(volume))
    edges.GenerateValues(max(labels), 1, max(labels))
    edges.ComputeNormalsOff()
    edges.ComputeGradientsOff()
    edges.Update()
    out = edges.GetOutput()
    scalars = vtk_to_numpy(out.GetPointData().GetScalars())
    cells = vtk_to_numpy(out.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    label_of = scalars[cells[:, 0]]
    return {label: _polys(out, label_of == label) for label in labels}


def vtk_surface_nets(volume, labels):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkFiltersCore import vtkSurfaceNets3D

    nets = vtkSurfaceNets3D()
    nets.SetInputData(_vtk_image(volume))
    nets.GenerateLabels(max(labels), 1, max(labels))
    nets.SetOutputMeshTypeToTriangles()
    nets.Update()
    out = nets.GetOutput()
    sides = vtk_to_numpy(out.GetCellData().GetArray("BoundaryLabels"))
    return {label: _polys(out, (sides[:, 0] == label) | (sides[:, 1] == label))
            for label in labels}


def zmesh_mesher(volume, labels):
    import zmesh

    mesher = zmesh.Mesher(tuple(float(s) for s in volume.spacing))
    mesher.mesh(np.asfortranarray(volume.data), close=True)
    out = {}
    for label in labels:
        m = mesher.get(label, normals=False, reduction_factor=0)
        # close=True pads the grid by one voxel: its vertices sit one voxel further on
        out[label] = Mesh(np.asarray(m.vertices, np.float64) + volume.origin
                          - np.asarray(volume.spacing), np.asarray(m.faces, np.int64))
    return out


EXTRACTORS = {"skimage-box": skimage_box,
              "skimage-box+taubin10": lambda v, labels: skimage_box(v, labels, smooth=True),
              "vtk-flying-edges": vtk_flying_edges, "vtk-surface-nets": vtk_surface_nets,
              "zmesh": zmesh_mesher}


def neck_error(make):
    from pystipple.geometry.surface_error import distance_to_sdf
    from pystipple.volumes import neck_phantom as nph

    neck = nph.neck_phantom()
    labels = [s.label for s in nph.STRUCTURES if s.label != 1]
    meshes = make(neck, labels)
    d = np.concatenate([distance_to_sdf(meshes[i], nph.ground_truth(i, neck), SAMPLES)
                        for i in labels])
    return {"mean_mm": round(float(d.mean()), 4), "p95_mm": round(float(np.percentile(d, 95)), 4)}


def body_speed(make, volume):
    labels = sorted(int(v) for v in np.unique(volume.data) if v)
    start = time.process_time(), time.perf_counter()
    meshes = make(volume, labels)
    cpu, wall = time.process_time() - start[0], time.perf_counter() - start[1]
    return {"wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
            "faces": int(sum(m.face_count for m in meshes.values()))}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    p.add_argument("--spacing", type=float, default=1.5, help="body phantom voxel size, mm")
    p.add_argument("--note", default="preliminary: measured on a loaded machine")
    args = p.parse_args(argv)
    from pystipple.volumes.body_phantom import body_phantom

    body = body_phantom(args.spacing)
    rows = []
    for name, make in EXTRACTORS.items():
        try:
            row = {"extractor": name, **neck_error(make), **body_speed(make, body)}
        except ImportError as exc:
            print(f"{name}: not installed ({exc})", file=sys.stderr)
            continue
        print(row, file=sys.stderr, flush=True)
        rows.append(row)
    result = {"cpu": cpu_model(), "cores": os.cpu_count(), "note": args.note,
              "load_after": [round(v, 1) for v in os.getloadavg()],
              "body_phantom_mm": args.spacing, "rows": rows}
    from pystipple.files.atomic import atomic_output

    args.out.mkdir(parents=True, exist_ok=True)
    with atomic_output(args.out / "extractors.json") as tmp:
        tmp.write_text(json.dumps(result, indent=1))
    lines = ["# Extractors: speed on the body phantom, error on the neck phantom", "",
             f"CPU: {result['cpu']}, {result['cores']} cores; {args.note} (load after: "
             f"{result['load_after']}).  Speed: all 117 labels of the body phantom at "
             f"{args.spacing:g} mm, one process, one core unless the library threads (VTK "
             "does); the VTK and zmesh rows include splitting their one-pass output into one "
             "mesh per label in NumPy.  Error: neck phantom structures 2-12 against their "
             "analytic surfaces.", "",
             "| extractor | wall s | CPU s | faces | mean error mm | p95 error mm |",
             "|---|---:|---:|---:|---:|---:|"]
    lines += [f"| {r['extractor']} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['faces']} | "
              f"{r['mean_mm']:.3f} | {r['p95_mm']:.3f} |" for r in rows]
    with atomic_output(args.out / "extractors.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
