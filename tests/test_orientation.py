"""Patient orientation, end to end: a marker phantom in every format, seen from every named view.

The phantom is a large centre cube with a smaller cube beside it at the
patient's right, one anterior and one superior.  Each format's own writer
(nibabel, mrcfile, an InVesalius-style archive, trimesh) stores it; the
scene pipeline reads it, builds the surfaces and renders them.  The
radiological convention then fixes, for every view, on which side of the
image each marker lands and which cube hides which.
"""

import io
import math
import plistlib
import tarfile

import numpy as np
import pytest

from conftest import needs_cranium, needs_liver
from pystipple.errors import InputError
from pystipple.scene import build_scene, load_scene, scene_to_renderer
from pystipple.scene.model import VIEWS
from pystipple.volumes.orientation import axis_codes, volume_axis_codes
from pystipple.volumes.readers import read_nifti, write_nifti
from pystipple.volumes.volume import Volume

SIZE = 96
CENTRE_HALF, MARKER_HALF, OFFSET = 5.0, 3.0, 14.0  # mm
# Marker -> its offset from the centre in LPS (x = left, y = posterior, z = superior).
MARKERS = {"centre": (0.0, 0.0, 0.0), "right": (-OFFSET, 0.0, 0.0),
           "anterior": (0.0, -OFFSET, 0.0), "superior": (0.0, 0.0, OFFSET)}
COLOURS = {"centre": (0.9, 0.9, 0.9), "right": (1.0, 0.0, 0.0), "anterior": (0.0, 1.0, 0.0),
           "superior": (0.0, 0.0, 1.0)}
LABELS = {"centre": 1, "right": 2, "anterior": 3, "superior": 4}
# Per view, the patient directions (LPS unit vectors) shown towards the image's
# left and top, and the one pointing at the viewer.
LEFT, POSTERIOR, SUPERIOR = np.eye(3)
EXPECTED = {
    "anterior": {"image_left": -LEFT, "image_up": SUPERIOR, "towards_viewer": -POSTERIOR},
    "posterior": {"image_left": LEFT, "image_up": SUPERIOR, "towards_viewer": POSTERIOR},
    "left": {"image_left": -POSTERIOR, "image_up": SUPERIOR, "towards_viewer": LEFT},
    "right": {"image_left": POSTERIOR, "image_up": SUPERIOR, "towards_viewer": -LEFT},
    "superior": {"image_left": LEFT, "image_up": -POSTERIOR, "towards_viewer": SUPERIOR},
    "inferior": {"image_left": -LEFT, "image_up": -POSTERIOR, "towards_viewer": -SUPERIOR},
}


def test_expected_table_is_a_rotation_matching_views():
    for view, e in EXPECTED.items():
        right, up, out = -e["image_left"], e["image_up"], e["towards_viewer"]
        assert np.allclose(np.cross(right, up), out)  # a camera, not a mirror
        direction, view_up = VIEWS[view]
        assert np.allclose(direction, -out) and np.allclose(view_up, up)


# -- the phantom ----------------------------------------------------------------------
def labels_at(points_lps, centre_lps):
    """Label of each world point (LPS mm): 0 outside every cube."""
    out = np.zeros(points_lps.shape[:-1], dtype=np.int16)
    for name, offset in MARKERS.items():
        half = CENTRE_HALF if name == "centre" else MARKER_HALF
        inside = np.abs(points_lps - (np.asarray(centre_lps) + offset)).max(axis=-1) < half
        out[inside] = LABELS[name]
    return out


def index_grid(shape):
    g = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), axis=-1)
    return np.concatenate([g, np.ones(shape + (1,))], axis=-1).astype(np.float64)


def rotation(axis, degrees):
    a = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    t = math.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def ras_affine(linear, shape, centre_ras):
    """Affine with the given 3x3 part whose grid centre lands on ``centre_ras``."""
    a = np.eye(4)
    a[:3, :3] = linear
    a[:3, 3] = np.asarray(centre_ras) - linear @ ((np.asarray(shape) - 1) / 2.0)
    return a


def phantom_in_ras_grid(affine, shape, centre_lps):
    world_ras = index_grid(shape) @ affine.T
    lps = world_ras[..., :3] * np.array([-1.0, -1.0, 1.0])
    return labels_at(lps, centre_lps)


CENTRE_LPS = (-40.0, 25.0, 300.0)  # away from the origin, as scanners put it
CENTRE_RAS = (40.0, -25.0, 300.0)
OBLIQUE = rotation((1.0, 2.0, 0.5), 25.0) @ np.array([[0, 0, 1.1], [-0.9, 0, 0], [0, 1.2, 0]])
NIFTI_CASES = {  # name -> (3x3 of the affine, how the file states it)
    "identity": (np.eye(3), "nibabel"),
    "flipped": (np.diag([-0.9, 1.1, -1.3]), "nibabel"),
    "oblique": (OBLIQUE, "nibabel"),
    "qform-only": (OBLIQUE, "qform"),
    "sform-wins": (np.diag([-0.9, 1.1, -1.3]), "both"),
}


def write_nifti_case(path, linear, how):
    import nibabel

    spacing = np.linalg.norm(linear, axis=0)
    shape = tuple(int(n) for n in np.ceil(48.0 / spacing))
    affine = ras_affine(linear, shape, CENTRE_RAS)
    data = phantom_in_ras_grid(affine, shape, CENTRE_LPS)
    assert all(np.count_nonzero(data == v) > 20 for v in LABELS.values())
    if how == "nibabel":
        image = nibabel.Nifti1Image(data, affine)
    else:
        image = nibabel.Nifti1Image(data, None)
        decoy = np.diag([1.0, -1.0, 1.0, 1.0]) @ affine  # mirrored: must not be used
        if how == "qform":
            image.set_qform(affine, code=1)
            image.set_sform(decoy, code=0)
        else:
            image.set_sform(affine, code=1)
            image.set_qform(decoy, code=1)
    nibabel.save(image, str(path))
    if how == "qform":
        assert int(nibabel.load(str(path)).header["sform_code"]) == 0


def write_mrc_case(path, spacing_xyz):
    import mrcfile

    shape = tuple(int(n) for n in np.ceil(48.0 / np.asarray(spacing_xyz)[::-1]))  # sec, row, col
    g = index_grid(shape)[..., :3]
    # MRC: x = column, y = row, z = section (taken as LPS); origin at voxel 0.
    origin = np.asarray(CENTRE_LPS) - (np.asarray(shape[::-1]) - 1) / 2.0 * spacing_xyz
    lps = origin + g[..., ::-1] * spacing_xyz
    data = labels_at(lps, CENTRE_LPS).astype(np.float32)
    with mrcfile.new(str(path)) as mrc:
        mrc.set_data(data)
        mrc.header.origin = tuple(float(v) for v in origin)


INV3_VALUE = {name: 100 * (label + 1) for name, label in LABELS.items()}  # "HU" per cube


def write_inv3_case(path):
    spacing = (0.8, 0.8, 1.25)  # column, row, slice (the plist's order)
    shape = tuple(int(n) for n in np.ceil(48.0 / np.asarray(spacing)[::-1]))
    g = index_grid(shape)[..., :3]
    # InVesalius: columns to the left, rows to the front, slices upwards.
    lps = np.stack([g[..., 2] * spacing[0], -g[..., 1] * spacing[1], g[..., 0] * spacing[2]], -1)
    lps += np.asarray(CENTRE_LPS) - lps.reshape(-1, 3).mean(axis=0)
    data = ((labels_at(lps, CENTRE_LPS) + 1) * 100).astype("<i2")
    header = {"matrix": {"dtype": "int16", "filename": "matrix.dat", "shape": list(shape)},
              "spacing": list(spacing), "name": "markers", "orientation": 1, "modality": "CT"}
    with tarfile.open(path, "w:gz") as tar:
        for name, blob in (("tmp1/main.plist", plistlib.dumps(header)),
                           ("tmp1/matrix.dat", data.tobytes())):
            info = tarfile.TarInfo(name)
            info.size = len(blob)
            tar.addfile(info, io.BytesIO(blob))


def write_mesh_case(folder, frame):
    import trimesh

    files = {}
    for name, offset in MARKERS.items():
        half = CENTRE_HALF if name == "centre" else MARKER_HALF
        centre = np.asarray(CENTRE_LPS) + offset
        if frame == "RAS":
            centre = centre * np.array([-1.0, -1.0, 1.0])
        box = trimesh.creation.box(extents=[2 * half] * 3,
                                   transform=trimesh.transformations.translation_matrix(centre))
        files[name] = folder / f"{name}-{frame}.ply"
        box.export(str(files[name]))
    return files


def write_case(folder, case):
    """Write the phantom in ``case``'s format; the scene's volume and structure lines."""
    label_lines = {n: f'volume = "m"\nlabel = {LABELS[n]}' for n in MARKERS}
    if case.startswith("nifti-"):
        write_nifti_case(folder / "m.nii.gz", *NIFTI_CASES[case[len("nifti-"):]])
        return 'source = "m.nii.gz"', label_lines
    if case == "mrc":  # no voxel size in the header: the scene states it
        write_mrc_case(folder / "m.mrc", np.array([1.0, 0.9, 1.5]))
        return 'source = "m.mrc"\nspacing = [1.0, 0.9, 1.5]', label_lines
    if case == "inv3":
        write_inv3_case(folder / "m.inv3")
        return 'source = "m.inv3"', {n: f'volume = "m"\nlabel = {INV3_VALUE[n]}' for n in MARKERS}
    frame = case.split("-")[1]
    files = write_mesh_case(folder, frame)
    frame_line = "" if frame == "LPS" else f'\nframe = "{frame}"'  # LPS is the default
    return None, {n: f'mesh = "{files[n].name}"{frame_line}' for n in MARKERS}


def scene_file(folder, case):
    volume, structures = write_case(folder, case)
    text = 'background = [1.0, 1.0, 1.0]\n[camera]\nview = "anterior"\n'
    if volume:
        text += f"[volumes.m]\n{volume}\n"
    for name in MARKERS:
        colour = ", ".join(str(c) for c in COLOURS[name])
        text += (f'[[structure]]\nname = "{name}"\n{structures[name]}\nrole = "focus"\n'
                 f'style = "shade"\ncolor = [{colour}]\n')
    path = folder / "markers.toml"
    path.write_text(text)
    return path


CASES = [f"nifti-{n}" for n in NIFTI_CASES] + ["mrc", "inv3", "mesh-RAS", "mesh-LPS"]


@pytest.fixture(scope="module")
def window():
    from pystipple.render.gl.window import OffscreenWindow

    with OffscreenWindow(SIZE) as w:
        yield w


def render_view(scene, view, window):
    """Per pixel, which marker covers it (None where none), and the shaded image."""
    direction, up = VIEWS[view]
    scene.camera.direction, scene.camera.view_up = direction, up
    renderer = scene_to_renderer(scene)
    names = [a.name for a in renderer.actors]
    actor = window.render_attributes(renderer)["actor"]
    return names, actor, window.render(renderer)[..., :3].astype(int)


def centroid(mask):
    rows, cols = np.nonzero(mask)
    return np.array([rows.mean(), cols.mean()])


@pytest.mark.parametrize("case", CASES)
def test_markers_land_where_the_radiological_convention_says(tmp_path, case, window):
    scene = build_scene(load_scene(scene_file(tmp_path, case)), progress=False)
    centres = {b.name: b.mesh.bounds.mean(axis=0) for b in scene.built}
    for name, offset in MARKERS.items():  # in the world before any picture
        assert np.allclose(centres[name] - centres["centre"], offset, atol=1.0), (name, centres)
    if case != "inv3":  # an InVesalius project stores no origin
        assert np.allclose(centres["centre"], CENTRE_LPS, atol=1.0), centres
    for view, e in EXPECTED.items():
        names, actor, image = render_view(scene, view, window)
        pixels = {n: actor == names.index(n) for n in MARKERS}
        counts = {n: int(np.count_nonzero(m)) for n, m in pixels.items()}
        centre = centroid(pixels["centre"])
        for name, offset in MARKERS.items():
            if name == "centre":
                continue
            towards = float(np.dot(offset, e["towards_viewer"]))
            if towards < 0:  # behind the larger centre cube: hidden
                assert counts[name] == 0, (view, name, counts)
                continue
            assert counts[name] > 30, (view, name, counts)
            d_row, d_col = centroid(pixels[name]) - centre
            left, up = float(np.dot(offset, e["image_left"])), float(np.dot(offset, e["image_up"]))
            if towards > 0:  # in front of the centre, so over it (perspective shifts it a little)
                rows, cols = np.nonzero(pixels["centre"])
                r, c = np.rint(centroid(pixels[name])).astype(int)
                assert rows.min() < r < rows.max() and cols.min() < c < cols.max(), (view, name)
                assert pixels[name][r, c] and counts["centre"] > counts[name] // 4, (view, counts)
            else:
                main, other = (-d_col, d_row) if left else (-d_row, d_col)
                assert np.sign(main) == np.sign(left or up) and abs(main) > 10, (view, name, d_row, d_col)
                assert abs(other) < 0.2 * abs(main), (view, name, d_row, d_col)
        # the pictures show each marker's own flat colour
        for name in MARKERS:
            if counts[name]:
                mean = image[pixels[name]].mean(axis=0)
                hue = np.asarray(COLOURS[name]) > 0.5
                assert np.all(mean[hue] > mean[~hue].max(initial=0) + 60) if (~hue).any() else \
                    np.ptp(mean) < 20, (view, name, mean)


def test_nifti_codes_match_nibabel_and_round_trip(tmp_path):
    import nibabel

    for name, (linear, how) in NIFTI_CASES.items():
        path = tmp_path / f"{name}.nii.gz"
        write_nifti_case(path, linear, how)
        image = nibabel.load(str(path))
        expected = nibabel.aff2axcodes(image.header.get_best_affine())
        volume = read_nifti(path)
        assert volume_axis_codes(volume) == expected, name
        assert axis_codes(image.header.get_best_affine(), "RAS") == expected, name
        # written back in RAS, nibabel sees the same axes and the same world
        back = nibabel.load(str(write_nifti(volume, tmp_path / f"{name}-back.nii")))
        assert nibabel.aff2axcodes(back.affine) == expected, name
        assert int(back.header["sform_code"]) > 0 and int(back.header["qform_code"]) > 0
        assert np.allclose(back.affine, image.header.get_best_affine(), atol=1e-4)
        assert np.allclose(back.header.get_qform(), back.affine, atol=1e-4)
    # an LPS-indexed volume (as DICOM stores it) is L, P, S to nibabel as well
    v = Volume(np.zeros((4, 5, 6), np.int16), spacing=(0.5, 0.6, 2.0), origin=(-100.0, 50.0, 7.0))
    back = nibabel.load(str(write_nifti(v, tmp_path / "lps.nii.gz")))
    assert nibabel.aff2axcodes(back.affine) == ("L", "P", "S")
    assert np.allclose(back.affine @ [0, 0, 0, 1], [100.0, -50.0, 7.0, 1])  # RAS mm
    # a sheared grid: the sform keeps it exactly, no qform (which cannot hold a shear)
    sheared = Volume(np.zeros((3, 3, 3), np.int16), direction=[[1, 0.3, 0], [0, 1, 0], [0, 0, 1]])
    path = write_nifti(sheared, tmp_path / "sheared.nii")
    assert int(nibabel.load(str(path)).header["qform_code"]) == 0
    assert np.allclose(read_nifti(path).index_to_world(), sheared.index_to_world())


def test_axis_codes_agree_with_nibabel_on_oblique_and_sheared_affines():
    import nibabel

    from pystipple.volumes.orientation import ras_to_lps

    rng = np.random.default_rng(11)
    for _ in range(300):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        a = np.eye(4)
        a[:3, :3] = q * rng.uniform(0.2, 4.0, 3) @ (np.eye(3) + 0.2 * rng.normal(size=(3, 3)))
        a[:3, 3] = rng.uniform(-1e4, 1e4, 3)
        codes = nibabel.aff2axcodes(a)
        assert axis_codes(a, "RAS") == codes
        assert axis_codes(ras_to_lps(a), "LPS") == codes  # the letters name the patient, not the frame
    assert axis_codes(np.diag([-1.0, -1.0, 1.0]), "RAS") == ("L", "P", "S")
    assert axis_codes(np.eye(3), "LPS") == ("L", "P", "S")
    with pytest.raises(InputError, match="expected one of LPS, RAS"):
        axis_codes(np.eye(3), "XYZ")


def test_frame_key_errors(tmp_path):
    files = write_mesh_case(tmp_path, "LPS")
    base = f'[[structure]]\nname = "c"\nmesh = "{files["centre"].name}"\n'
    (tmp_path / "bad.toml").write_text(base + 'frame = "ras"\n')
    with pytest.raises(InputError, match=r"structure 'c': frame: expected one of LPS, RAS"):
        load_scene(tmp_path / "bad.toml")
    (tmp_path / "vol.toml").write_text(
        '[volumes.n]\nsource = "phantom:neck"\n[[structure]]\nname = "t"\nvolume = "n"\n'
        'label = "tumour"\nframe = "RAS"\n')
    with pytest.raises(InputError, match="structure 't': frame: 'frame' is for a 'mesh'"):
        load_scene(tmp_path / "vol.toml")


def test_mesh_frame_is_part_of_the_cache_key(tmp_path):
    from pystipple.scene.build import structure_cache_parts
    from pystipple.files.cache import cache_key

    files = write_mesh_case(tmp_path, "RAS")
    keys = []
    for frame in ("LPS", "RAS"):
        (tmp_path / f"{frame}.toml").write_text(
            f'[[structure]]\nname = "c"\nmesh = "{files["right"].name}"\nframe = "{frame}"\n')
        scene = load_scene(tmp_path / f"{frame}.toml")
        keys.append(cache_key(structure_cache_parts(scene.structures[0], scene)))
        built = build_scene(scene, progress=False)  # the second is no stale cache hit
        x = built.built[0].mesh.bounds.mean(axis=0)[0]
        assert x == pytest.approx(OFFSET - CENTRE_LPS[0] if frame == "LPS" else CENTRE_LPS[0] - OFFSET)
    assert keys[0] != keys[1]


def world_points(volume, indices):
    m = volume.index_to_world()
    return np.asarray(indices, dtype=np.float64) @ m[:3, :3].T + m[:3, 3]


@needs_liver
def test_liver_crop_has_the_kidney_beside_the_spine_and_the_liver_in_front():
    from pystipple.volumes.liver_structures import KIDNEY_SEED
    from pystipple.volumes.readers import read_liver_ct, read_liver_labels

    ct, labels = read_liver_ct(), read_liver_labels()
    spine = np.median(world_points(ct, np.argwhere(ct.data > 250)), axis=0)
    kidney = world_points(ct, [KIDNEY_SEED])[0]
    liver = world_points(ct, np.argwhere(labels.data == 1)).mean(axis=0)
    assert kidney[0] < spine[0] - 35 and abs(kidney[1] - spine[1]) < 20  # right, level with it
    assert liver[0] < spine[0] - 35 and liver[1] < spine[1] - 40  # right and anterior
    assert liver[2] > kidney[2]  # the liver above the kidney


@needs_cranium
def test_head_ct_has_its_face_in_front():
    from scipy import ndimage

    from pystipple.volumes.readers import cranium_path, read_inv3

    head = read_inv3(cranium_path())
    body = head.data > -500
    enclosed = np.stack([ndimage.binary_fill_holes(s) for s in body]) & ~body  # sinuses, nose
    air = world_points(head, np.argwhere(enclosed)).mean(axis=0)
    bone = world_points(head, np.argwhere(head.data > 250)).mean(axis=0)
    assert air[1] < bone[1] - 40 and air[2] < bone[2] - 10  # anterior and inferior


@pytest.mark.parametrize("marker, where", [((3.0, 0.0, 0.0), "right"), ((0.0, 0.0, 3.0), "top"),
                                           ((0.0, -3.0, 0.0), "middle")])
def test_a_bare_mesh_is_seen_from_the_front(tmp_path, marker, where):
    """A mesh file is LPS and drawn from the anterior view, radiological: a marker at the
    patient's left (+x) lands on the image's right, one superior (+z) at the top, and one
    anterior (-y) in front of the centre, where it hides nothing."""
    import trimesh
    from PIL import Image

    from pystipple.cli import main

    body = trimesh.creation.icosphere(3, radius=1.0)
    dot = trimesh.creation.icosphere(2, radius=0.6)
    dot.apply_translation(marker)
    path = tmp_path / "marked.stl"
    trimesh.util.concatenate([body, dot]).export(path)
    out = tmp_path / "m.png"
    assert main(["render", str(path), "-o", str(out), "--size", "96", "--style", "shade",
                 "--no-progress"]) == 0
    from scipy import ndimage

    ink = np.asarray(Image.open(out).convert("L")) < 250
    labels, count = ndimage.label(ink)
    sizes = np.bincount(labels.ravel())[1:]
    if where == "middle":  # in front of the body: one blob, centred
        assert count == 1
        rows, cols = np.nonzero(ink)
        assert abs(rows.mean() - 47.5) < 2 and abs(cols.mean() - 47.5) < 2
        return
    assert count == 2
    body, mark = (np.array(ndimage.center_of_mass(ink, labels, k + 1))
                  for k in np.argsort(sizes)[::-1])
    row, col = mark - body
    if where == "right":
        assert col > 20 and abs(row) < 2
    else:
        assert row < -20 and abs(col) < 2
