"""VTK's own mesh files (legacy ``.vtk``, XML ``.vtp``), read into pystipple's LPS world.

3D Slicer states the coordinate system a model file is written in: legacy
files carry ``SPACE=RAS`` or ``SPACE=LPS`` in their header line, XML files
a field-data string array named ``SPACE``.  pystipple's world is LPS, so a
RAS mesh has its x and y axes negated on the way in (a half turn about z:
winding and handedness are kept).  A file that states nothing is taken as
LPS, as Slicer (4.11 and later) does.
"""

import re
from collections import namedtuple
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from .vtk_mesh import from_vtk

SPACES = ("LPS", "RAS")
FEATURE = "reading VTK files"

VtkFile = namedtuple("VtkFile", "data space")  # the data set as read, and its stated space or None


def space_in_text(text):
    """'RAS' or 'LPS' where ``text`` says ``SPACE=RAS`` / ``SPACE=LPS`` (or is just the name)."""
    if not text:
        return None
    upper = str(text).upper()
    for space in SPACES:
        if f"SPACE={space}" in upper or upper.strip() == space:
            return space
    return None


def _field_space(data):
    fields = data.GetFieldData()
    array = fields.GetAbstractArray("SPACE") if fields is not None else None
    if array is None or not array.IsA("vtkStringArray") or array.GetNumberOfValues() < 1:
        return None
    return space_in_text(array.GetValue(0))


class _Errors:
    """Collects a VTK reader's error events, so they become one InputError, not console noise."""

    CallDataType = "string0"  # VTK passes the message text to observers that ask for it

    def __init__(self, *objects):
        self.messages = []
        for obj in objects:
            obj.AddObserver("ErrorEvent", self)
            obj.AddObserver("WarningEvent", lambda *args: None)

    def __call__(self, obj, event, message=None):
        text = " ".join(str(message or event).split())
        # Drop VTK's "ERROR: In file.cxx, line N vtkClass (0x...): " prefix.
        self.messages.append(re.sub(r"^.*?\(0x[0-9a-fA-F]+\):\s*", "", text))


def read_vtk_dataset(path):
    """The data set of a ``.vtk`` or ``.vtp`` file and the coordinate system it states."""
    from ..files.formats import INPUT_FORMATS
    from .mesh_files import check_readable

    path = check_readable(path, [f for f in INPUT_FORMATS if f.function.endswith(":read_vtk")])
    where = str(path)
    if path.suffix.lower() == ".vtp":
        xml = require("vtkmodules.vtkIOXML", FEATURE)
        reader = xml.vtkXMLPolyDataReader()
        if not reader.CanReadFile(where):
            raise InputError("not a VTK XML PolyData file", path)
    else:
        legacy = require("vtkmodules.vtkIOLegacy", FEATURE)
        probe = legacy.vtkDataReader()
        probe.SetFileName(where)
        _Errors(probe)
        if probe.IsFilePolyData():
            reader = legacy.vtkPolyDataReader()
        elif probe.IsFileUnstructuredGrid():
            reader = legacy.vtkUnstructuredGridReader()
        else:
            raise InputError("not a legacy VTK file of POLYDATA or UNSTRUCTURED_GRID", path)
        reader.ReadAllNormalsOn()
        reader.ReadAllFieldsOn()
    reader.SetFileName(where)
    errors = _Errors(reader)
    reader.Update()
    data = reader.GetOutputDataObject(0)
    if errors.messages:
        raise InputError(f"cannot parse the file: {errors.messages[0]}", path)
    if data is None:
        raise InputError("the file holds no data set", path)
    if path.suffix.lower() == ".vtp":
        space = _field_space(data)
    else:
        space = space_in_text(reader.GetHeader()) or _field_space(data)
    return VtkFile(data, space)


def ras_to_lps(mesh):
    """``mesh`` turned from RAS into LPS in place (x and y negated, normals too)."""
    flip = np.array([-1.0, -1.0, 1.0])
    mesh.vertices = mesh.vertices * flip
    mesh.normals = mesh.normals * flip
    return mesh


def read_vtk(path, name=None):
    """A Mesh (in LPS) from a ``.vtk`` or ``.vtp`` file: its triangles, or its surface."""
    data, space = read_vtk_dataset(path)
    if data.GetNumberOfPoints() == 0:
        raise InputError("the file holds no points", path, "vertices")
    mesh = from_vtk(data, name=name or Path(path).stem, source=str(path))
    if space == "RAS":
        ras_to_lps(mesh)
    return mesh
