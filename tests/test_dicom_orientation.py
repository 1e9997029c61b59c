"""Orientation of DICOM structure sets and segmentations, proven by their own writers.

The marker phantom of test_orientation (a centre cube, markers at the patient's right,
front and top) is written as a CT series by pydicom, as an RTSTRUCT on it by rt-utils and
as a SEG by highdicom (TotalSegmentator's writers), and as a NIfTI label map by nibabel
on the same grid.  Each lands where anatomy says in every named (radiological) view, and
its pictures agree with the NIfTI's pixel by pixel in the named views and in views given
as directions in patient space.  The series are an axial one written top slice first and
a coronal one (a non-identity orientation without gantry tilt).
"""

import numpy as np
import pytest

from dicom_helpers import grid_points, write_ct, write_rtstruct, write_seg
from pystipple.scene import build_scene, load_scene
from test_orientation import (CENTRE_LPS, COLOURS, EXPECTED, LABELS, MARKERS, centroid,
                              labels_at, render_view, window)  # noqa: F401 (a fixture)

pytest.importorskip("rt_utils")
pytest.importorskip("highdicom")
nibabel = pytest.importorskip("nibabel")

SHAPE, SPACING = (44, 44, 30), (1.0, 1.0, 1.5)  # columns, rows, slices; mm
SERIES = {  # name -> (row direction, column direction, slices top first)
    "axial-reversed": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), True),
    "coronal": ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), False),
}
# views given as a direction in patient space (LPS) and a view-up, beside the named ones
PATIENT_VIEWS = {"left-front-top": ((-1.0, 1.0, -0.6), (0.0, 0.0, 1.0)),
                 "right-back": ((1.0, -0.4, 0.2), (0.0, 0.0, 1.0))}
MIN_AGREEMENT = 0.99


def write_phantom(folder, case):
    """CT + RTSTRUCT + SEG (each in its own folder, the CT beside the DICOM objects) and the
    NIfTI twin; returns the scenes' volume sources and how each selects a marker."""
    row, col, reverse = SERIES[case]
    row, col = np.asarray(row), np.asarray(col)
    direction = np.column_stack([row, col, np.cross(row, col)])
    linear = direction * np.asarray(SPACING)
    origin = np.asarray(CENTRE_LPS) - linear @ ((np.asarray(SHAPE) - 1) / 2.0)
    lps = grid_points(SHAPE) @ linear.T + origin
    labels = labels_at(lps, CENTRE_LPS)
    masks = {name: labels == value for name, value in LABELS.items()}
    hu = np.where(labels > 0, 40.0, -1000.0)
    order = range(SHAPE[2] - 1, -1, -1) if reverse else None
    for kind in ("rtstruct", "seg"):
        write_ct(folder / kind, hu, origin, row_dir=row, col_dir=col, spacing=SPACING[:2],
                 slice_step=SPACING[2], order=order)
    write_rtstruct(folder / "rtstruct", folder / "rtstruct" / "RS.dcm", masks)
    write_seg(folder / "seg", folder / "seg" / "SEG.dcm", masks)
    affine = np.eye(4)
    affine[:3, :3], affine[:3, 3] = linear, origin
    ras = np.diag([-1.0, -1.0, 1.0, 1.0]) @ affine
    nibabel.save(nibabel.Nifti1Image(labels.astype(np.int16), ras), str(folder / "m.nii.gz"))
    return {"rtstruct": ("rtstruct/RS.dcm", lambda n: f'"{n}"'),
            "seg": ("seg/SEG.dcm", lambda n: f'"{n}"'),
            "nifti": ("m.nii.gz", lambda n: str(LABELS[n]))}


def built_scene(folder, source, select):
    text = 'background = [1.0, 1.0, 1.0]\n[camera]\nview = "anterior"\n'
    text += f'[volumes.m]\nsource = "{source}"\n'
    for name in MARKERS:
        colour = ", ".join(str(c) for c in COLOURS[name])
        text += (f'[[structure]]\nname = "{name}"\nvolume = "m"\nlabel = {select(name)}\n'
                 f'role = "focus"\nstyle = "shade"\ncolor = [{colour}]\n')
    path = folder / f"{source.replace('/', '-')}.toml"
    path.write_text(text)
    return build_scene(load_scene(path), progress=False)


def covered(scene, window, view):
    """Per pixel, the marker name covering it ('' where none)."""
    from pystipple.render.camera import VIEWS

    if view in VIEWS:
        names, actor, _ = render_view(scene, view, window)
    else:
        from pystipple.scene import scene_to_renderer

        scene.camera.direction, scene.camera.view_up = PATIENT_VIEWS[view]
        renderer = scene_to_renderer(scene)
        names = [a.name for a in renderer.actors]
        actor = window.render_attributes(renderer)["actor"]
    lookup = np.array(names + [""], dtype=object)
    return lookup[np.where((actor >= 0) & (actor < len(names)), actor, len(names))]


@pytest.mark.parametrize("case", sorted(SERIES))
def test_markers_land_where_anatomy_says_and_agree_with_nifti(tmp_path, case, window):
    sources = write_phantom(tmp_path, case)
    scenes = {kind: built_scene(tmp_path, *sources[kind]) for kind in sources}
    for kind, scene in scenes.items():  # in the world, before any picture
        centres = {b.name: b.mesh.bounds.mean(axis=0) for b in scene.built}
        assert np.allclose(centres["centre"], CENTRE_LPS, atol=1.0), (kind, centres)
        for name, offset in MARKERS.items():
            assert np.allclose(centres[name] - centres["centre"], offset, atol=1.0), (kind, name)
    agreement = {}
    for view in list(EXPECTED) + list(PATIENT_VIEWS):
        pictures = {kind: covered(scene, window, view) for kind, scene in scenes.items()}
        twin = pictures["nifti"]
        for kind in ("rtstruct", "seg"):
            either = (pictures[kind] != "") | (twin != "")
            agreement[kind, view] = float(np.mean(pictures[kind][either] == twin[either]))
        if view not in EXPECTED:
            continue
        for kind in ("rtstruct", "seg"):  # on which side of the image each marker lands
            picture, e = pictures[kind], EXPECTED[view]
            centre = centroid(picture == "centre")
            for name, offset in MARKERS.items():
                towards = float(np.dot(offset, e["towards_viewer"]))
                if name == "centre" or towards != 0:
                    continue
                d_row, d_col = centroid(picture == name) - centre
                left, up = float(np.dot(offset, e["image_left"])), float(np.dot(offset, e["image_up"]))
                main = -d_col if left else -d_row
                assert np.sign(main) == np.sign(left or up) and abs(main) > 5, (kind, view, name)
    print(f"{case}: pixel agreement with the NIfTI twin (covered pixels): " + ", ".join(
        f"{kind} {view} {value:.4f}" for (kind, view), value in sorted(agreement.items())))
    assert min(agreement.values()) >= MIN_AGREEMENT, agreement
