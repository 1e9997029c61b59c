"""What the VTK adapter costs over pystipple's own path, for one mesh of about 300,000 triangles.

Paths (the same triangles, no normals given, so both compute them):

* ``mesh``: NumPy arrays -> Mesh; ``mesh_vtk``: vtkPolyData -> Mesh (``from_vtk``);
* ``first_frame``: arrays -> Mesh -> Actor -> OffscreenWindow.render, the first image;
  ``first_frame_vtk``: a modified vtkPolyData -> StippleImageFilter.Update(), its first image
  (each path keeps its one context, so neither pays for a new context or shaders);
* ``frame``: one more frame after the camera turned; ``frame_vtk``: the filter re-run by
  its vtkCamera turning (the image copied into a vtkImageData every time).

The paths take turns (interleaved repetitions), medians are reported.  Run:
``python -m bench.vtk_adapter --out bench/results`` (needs the 'vtk' extra).
"""

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np


def sphere_arrays(subdivisions):
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions, radius=50.0)
    return np.asarray(sphere.vertices, dtype=np.float64), np.asarray(sphere.faces, dtype=np.int64)


def polydata_of(vertices, faces):
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData

    points = vtkPoints()
    points.SetData(numpy_to_vtk(vertices, deep=1))
    cells = vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(faces) + 1, 3, dtype=np.int64), deep=1),
                  numpy_to_vtkIdTypeArray(faces.reshape(-1).copy(), deep=1))
    polydata = vtkPolyData()
    polydata.SetPoints(points)
    polydata.SetPolys(cells)
    return polydata


def run(subdivisions=7, size=512, repetitions=5, frames=10):
    import vtk

    from pystipple.geometry.mesh import Mesh
    from pystipple.geometry.vtk_mesh import from_vtk
    from pystipple.render.actor import Actor
    from pystipple.render.camera import Camera
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.vtk import StippleImageFilter

    vertices, faces = sphere_arrays(subdivisions)
    polydata = polydata_of(vertices, faces)
    samples = {name: [] for name in ("mesh", "mesh_vtk", "first_frame", "first_frame_vtk",
                                     "frame", "frame_vtk")}
    window = OffscreenWindow(size, size)

    def own():
        t0 = time.perf_counter()
        mesh = Mesh(vertices, faces)
        samples["mesh"].append(time.perf_counter() - t0)
        renderer = Renderer()
        renderer.add_actor(Actor(mesh))
        renderer.camera = Camera(position=(0.0, 0.0, 300.0))
        window.render(renderer)
        samples["first_frame"].append(time.perf_counter() - t0)
        for _ in range(frames):
            renderer.camera.azimuth(3.0)
            t1 = time.perf_counter()
            window.render(renderer)
            samples["frame"].append(time.perf_counter() - t1)

    stipple = StippleImageFilter(size, size)  # one filter, one context, as the own path's window
    camera = vtk.vtkCamera()
    stipple.SetCamera(camera)
    stipple.SetInputData(0, polydata)

    def through_vtk():
        t0 = time.perf_counter()
        from_vtk(polydata)
        samples["mesh_vtk"].append(time.perf_counter() - t0)
        camera.SetPosition(0.0, 0.0, 300.0)
        camera.SetFocalPoint(0.0, 0.0, 0.0)
        camera.SetViewUp(0.0, 1.0, 0.0)
        polydata.Modified()  # a new input: the filter converts and uploads it afresh
        t0 = time.perf_counter()
        stipple.Update()
        samples["first_frame_vtk"].append(time.perf_counter() - t0)
        for _ in range(frames):
            camera.Azimuth(3.0)
            t1 = time.perf_counter()
            stipple.Update()
            samples["frame_vtk"].append(time.perf_counter() - t1)

    own()  # warm-up: shader compilation, caches
    through_vtk()
    for name in samples:
        samples[name].clear()
    for _ in range(repetitions):
        own()
        through_vtk()
    window.close()
    stipple.ReleaseGraphicsResources()
    medians = {name: 1000.0 * statistics.median(values) for name, values in samples.items()}
    overhead = {what: 100.0 * (medians[f"{what}_vtk"] / medians[what] - 1.0)
                for what in ("mesh", "first_frame", "frame")}
    return {"faces": int(len(faces)), "vertices": int(len(vertices)), "size": size,
            "repetitions": repetitions, "frames_per_repetition": frames,
            "median_ms": medians, "overhead_percent": overhead}


def markdown(result, machine):
    m, o = result["median_ms"], result["overhead_percent"]
    rows = [("Mesh from the arrays", "mesh"), ("first image (Mesh, upload, draw)", "first_frame"),
            ("next frame after a camera turn", "frame")]
    lines = [f"VTK adapter cost, {result['faces']:,} triangles, {result['size']} x {result['size']}, "
             f"{machine['cpu']} ({machine['cpu_count']} cores), medians of {result['repetitions']} "
             "interleaved repetitions", "",
             "| step | pystipple's own path (ms) | through VTK (ms) | overhead |", "|---|---|---|---|"]
    for label, key in rows:
        lines.append(f"| {label} | {m[key]:.1f} | {m[key + '_vtk']:.1f} | {o[key]:+.1f} % |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    from pystipple.files.atomic import atomic_output

    from .timing import machine

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subdivisions", type=int, default=7,
                        help="icosphere subdivisions: 7 gives 327,680 triangles (default)")
    parser.add_argument("--size", type=int, default=512, help="image edge in pixels")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--frames", type=int, default=10, help="frames after each first image")
    parser.add_argument("--out", type=Path, default=None, help="folder for vtk_adapter.json/.md")
    args = parser.parse_args(argv)
    result = run(args.subdivisions, args.size, args.repetitions, args.frames)
    result["machine"] = machine()
    text = markdown(result, result["machine"])
    print(text)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        with atomic_output(args.out / "vtk_adapter.json") as tmp:
            Path(tmp).write_text(json.dumps(result, indent=2))
        with atomic_output(args.out / "vtk_adapter.md") as tmp:
            Path(tmp).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
