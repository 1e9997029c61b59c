"""What other tools do with a label map, each run as its own Python process by
``bench/time_to_picture.py``:

    python -m bench.peer_surfaces surface-nets LABELS.nii.gz
    python -m bench.peer_surfaces flying-edges LABELS.nii.gz
    python -m bench.peer_surfaces ts-preview LABELS.nii.gz

``surface-nets``: VTK's vtkSurfaceNets3D over every label in one pass, with its
own smoothing (VTK's defaults), triangles out.  ``flying-edges``: 3D Slicer's
"Show 3D" way, vtkDiscreteFlyingEdges3D over every label in one pass, then
vtkWindowedSincPolyDataFilter (20 iterations, pass band 0.01).  ``ts-preview``:
the way TotalSegmentator's preview makes its surfaces, written afresh:
per label a mask of the whole grid, vtkMarchingCubes, 20 iterations of
vtkSmoothPolyDataFilter (relaxation 0.1) and normals.  Each prints one JSON
object: the triangles made and the seconds inside the process after imports.
Needs the ``vtk`` extra.
"""

import json
import sys
import time


def _read(path):
    from vtkmodules.vtkIOImage import vtkNIFTIImageReader

    reader = vtkNIFTIImageReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def _labels(image):
    import numpy as np
    from vtkmodules.util.numpy_support import vtk_to_numpy

    values = vtk_to_numpy(image.GetPointData().GetScalars())
    return [int(v) for v in np.unique(values) if v > 0]


def surface_nets(path):
    from vtkmodules.vtkFiltersCore import vtkSurfaceNets3D

    image = _read(path)
    high = max(_labels(image))
    nets = vtkSurfaceNets3D()
    nets.SetInputData(image)
    nets.GenerateLabels(high, 1, high)
    nets.SetOutputMeshTypeToTriangles()
    nets.Update()
    return nets.GetOutput().GetNumberOfCells()


def flying_edges(path):
    from vtkmodules.vtkFiltersCore import vtkWindowedSincPolyDataFilter
    from vtkmodules.vtkFiltersGeneral import vtkDiscreteFlyingEdges3D

    image = _read(path)
    high = max(_labels(image))
    edges = vtkDiscreteFlyingEdges3D()
    edges.SetInputData(image)
    edges.GenerateValues(high, 1, high)
    edges.ComputeNormalsOff()
    smooth = vtkWindowedSincPolyDataFilter()
    smooth.SetInputConnection(edges.GetOutputPort())
    smooth.SetNumberOfIterations(20)
    smooth.SetPassBand(0.01)
    smooth.BoundarySmoothingOff()
    smooth.FeatureEdgeSmoothingOff()
    smooth.NonManifoldSmoothingOn()
    smooth.NormalizeCoordinatesOn()
    smooth.Update()
    return smooth.GetOutput().GetNumberOfCells()


def ts_preview(path):
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersCore import (vtkMarchingCubes, vtkPolyDataNormals,
                                           vtkSmoothPolyDataFilter)

    image = _read(path)
    values = vtk_to_numpy(image.GetPointData().GetScalars())
    faces = 0
    for label in _labels(image):
        mask = np.where(values == label, 255, 0).astype(np.uint8)  # the whole grid, per label
        grid = vtkImageData()
        grid.SetDimensions(image.GetDimensions())
        grid.SetSpacing(image.GetSpacing())
        grid.SetOrigin(image.GetOrigin())
        grid.GetPointData().SetScalars(numpy_to_vtk(mask, deep=0))
        cubes = vtkMarchingCubes()
        cubes.SetInputData(grid)
        cubes.SetValue(0, 100)
        smooth = vtkSmoothPolyDataFilter()
        smooth.SetInputConnection(cubes.GetOutputPort())
        smooth.SetNumberOfIterations(20)
        smooth.SetRelaxationFactor(0.1)
        smooth.FeatureEdgeSmoothingOff()
        smooth.BoundarySmoothingOff()
        smooth.SetConvergence(0.0)
        normals = vtkPolyDataNormals()
        normals.SetInputConnection(smooth.GetOutputPort())
        normals.SetFeatureAngle(60.0)
        normals.Update()
        faces += normals.GetOutput().GetNumberOfCells()
    return faces


METHODS = {"surface-nets": surface_nets, "flying-edges": flying_edges, "ts-preview": ts_preview}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in METHODS:
        print(f"usage: python -m bench.peer_surfaces {{{','.join(METHODS)}}} LABELS.nii.gz",
              file=sys.stderr)
        return 2
    import numpy  # noqa: F401  (imports before the clock, as for pystipple's own stages)
    import vtkmodules.vtkFiltersCore  # noqa: F401

    start = time.perf_counter()
    faces = METHODS[argv[0]](argv[1])
    print(json.dumps({"method": argv[0], "faces": int(faces),
                      "inside_s": round(time.perf_counter() - start, 3)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
