"""A VTK pipeline from a label volume to a stippled PNG, with pystipple as one of its stages.

    vtkImageData (labels) -> vtkDiscreteFlyingEdges3D (one label each)
      -> vtkWindowedSincPolyDataFilter -> StippleImageFilter -> vtkPNGWriter

Run:  python vtk_label_pipeline.py [out.png] [--size WIDTH HEIGHT]
(needs pip install 'pystipple[vtk]').  The label volume is made here with
NumPy: an organ (label 1), a tumour inside it (2) and a vessel through it
(3), in millimetres, in pystipple's LPS world (x left, y posterior, z up).
"""

import argparse

import numpy as np
import vtk
from vtkmodules.util.numpy_support import numpy_to_vtk

from pystipple.render.property import Property
from pystipple.vtk import StippleImageFilter

SPACING = (1.5, 1.5, 1.5)
ORIGIN = (-72.0, -60.0, -48.0)
SHAPE = (96, 80, 64)  # i along x, j along y, k along z


def label_volume():
    """A vtkImageData of unsigned-char labels: 0 outside, 1 organ, 2 tumour, 3 vessel."""
    axes = [o + s * np.arange(n) for o, s, n in zip(ORIGIN, SPACING, SHAPE)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    labels = np.zeros(SHAPE, dtype=np.uint8)
    labels[(x / 60.0) ** 2 + (y / 42.0) ** 2 + (z / 34.0) ** 2 < 1.0] = 1
    labels[(x - 18.0) ** 2 + (y + 12.0) ** 2 + (z - 8.0) ** 2 < 14.0 ** 2] = 2
    labels[(x + 20.0) ** 2 + (y - 5.0) ** 2 < 6.0 ** 2] = 3  # a vertical vessel
    image = vtk.vtkImageData()
    image.SetDimensions(*SHAPE)
    image.SetSpacing(*SPACING)
    image.SetOrigin(*ORIGIN)
    # VTK runs x fastest: Fortran order of the (i, j, k) array.
    scalars = numpy_to_vtk(labels.ravel(order="F"), deep=1)
    scalars.SetName("labels")
    image.GetPointData().SetScalars(scalars)
    return image


def surface_of(image, label, iterations=20):
    """Flying edges around one label, then windowed-sinc smoothing (no shrinkage)."""
    edges = vtk.vtkDiscreteFlyingEdges3D()
    edges.SetInputData(image)
    edges.SetValue(0, label)
    edges.ComputeScalarsOff()
    smooth = vtk.vtkWindowedSincPolyDataFilter()
    smooth.SetInputConnection(edges.GetOutputPort())
    smooth.SetNumberOfIterations(iterations)
    smooth.SetPassBand(0.05)
    smooth.NormalizeCoordinatesOn()
    smooth.BoundarySmoothingOff()
    smooth.NonManifoldSmoothingOn()
    normals = vtk.vtkPolyDataNormals()  # pystipple uses point normals where there are some
    normals.SetInputConnection(smooth.GetOutputPort())
    normals.SplittingOff()
    return edges, smooth, normals


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", nargs="?", default="vtk_label_pipeline.png",
                        help="PNG to write (default: %(default)s)")
    parser.add_argument("--size", nargs=2, type=int, default=(640, 480),
                        metavar=("WIDTH", "HEIGHT"), help="image size in pixels")
    args = parser.parse_args(argv)

    image = label_volume()
    stages = []  # VTK does not keep an output port's producer alive: hold every stage
    stipple = StippleImageFilter()
    looks = {
        1: Property(style="stipple", color=(0.55, 0.35, 0.30), opacity=0.25, dot_opacity=0.8),
        2: Property(style="shade", color=(0.90, 0.20, 0.25)),
        3: Property(style="color-stipple", color=(0.20, 0.35, 0.85)),
    }
    for port, (label, look) in enumerate(looks.items()):
        stages.append(surface_of(image, label))
        stipple.SetInputConnection(port, stages[-1][-1].GetOutputPort())
        stipple.SetProperty(port, look)
    stipple.SetSize(*args.size)

    camera = vtk.vtkCamera()  # anterior view, turned a little to the patient's left
    camera.SetFocalPoint(0.0, 0.0, 0.0)
    camera.SetPosition(0.0, -250.0, 0.0)
    camera.SetViewUp(0.0, 0.0, 1.0)
    camera.Azimuth(25.0)
    camera.Elevation(15.0)
    camera.OrthogonalizeViewUp()
    stipple.SetCamera(camera)

    writer = vtk.vtkPNGWriter()
    writer.SetInputConnection(stipple.GetOutputPort())
    writer.SetFileName(args.output)
    writer.Write()
    print(f"wrote {args.output} ({args.size[0]}x{args.size[1]})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
