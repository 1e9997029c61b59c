"""VTK and pyvista data sets as pystipple meshes, moved as whole arrays.

A ``vtkPolyData`` (pyvista's ``PolyData`` is one) whose polygons are all
triangles is taken as it is: its point and connectivity arrays become NumPy
views.  Anything else is made so first: polygons and strips are split into
triangles, and other data sets (``vtkUnstructuredGrid``) give their outer
surface.  Point normals of the data set, where it has them, are kept.
"""

from __future__ import annotations

from typing import Any
from ..errors import InputError
from ..extras import require
from .mesh import Mesh

FEATURE = "VTK meshes"


def is_vtk_object(obj: object) -> bool:
    """True for any VTK object (pyvista's data sets included), without importing VTK."""
    return callable(getattr(obj, "IsA", None)) and callable(getattr(obj, "GetClassName", None))


def triangle_surface(data: Any, where: str = "mesh") -> Any:
    """A ``vtkPolyData`` of triangles only for ``data`` (a data set or an algorithm)."""
    core = require("vtkmodules.vtkFiltersCore", FEATURE)
    if data.IsA("vtkAlgorithm"):  # a source or filter: take what it makes
        data.Update()
        data = data.GetOutputDataObject(0)
    if data is None or data.IsA("vtkCompositeDataSet"):
        kind = "nothing" if data is None else data.GetClassName()
        raise InputError(f"expected one surface, got {kind} (pass its blocks one by one)", where)
    if not data.IsA("vtkDataSet"):
        raise InputError(f"a {data.GetClassName()} is not a data set with a surface", where)
    if not data.IsA("vtkPolyData"):
        geometry = require("vtkmodules.vtkFiltersGeometry", FEATURE)
        surface = geometry.vtkDataSetSurfaceFilter()
        surface.SetInputData(data)
        surface.Update()
        data = surface.GetOutput()
    polys = data.GetPolys()
    if data.GetNumberOfStrips() == 0 and polys.GetNumberOfCells() > 0 and polys.IsHomogeneous() == 3:
        return data
    triangles = core.vtkTriangleFilter()
    triangles.PassVertsOff()
    triangles.PassLinesOff()
    triangles.SetInputData(data)
    triangles.Update()
    return triangles.GetOutput()


def from_vtk(data: Any, name: str = "mesh", source: str | None = None) -> Mesh:
    """A Mesh from a VTK or pyvista data set (or a VTK algorithm: its first output)."""
    numpy_support = require("vtkmodules.util.numpy_support", FEATURE)
    where = source or name
    surface = triangle_surface(data, where)
    points = surface.GetPoints()
    if points is None or surface.GetPolys().GetNumberOfCells() == 0:
        raise InputError("the data set holds no surface triangles", where, "faces")
    vertices = numpy_support.vtk_to_numpy(points.GetData())
    faces = numpy_support.vtk_to_numpy(surface.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    normals = surface.GetPointData().GetNormals()
    if normals is not None:
        normals = numpy_support.vtk_to_numpy(normals)
        if normals.shape != vertices.shape:  # not three components per point: not normals
            normals = None
    return Mesh(vertices, faces, normals, name=name, source=source)
