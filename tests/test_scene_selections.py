"""Label selections in scene files: ranges, name patterns, merged groups and "<rest>"."""

import textwrap

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.scene import build_scene, load_scene

nibabel = pytest.importorskip("nibabel")
nrrd = pytest.importorskip("nrrd")

# An atlas-like label map: 1-6 "cortex" parcels, 7 and 8 ribs, 9 and 10 deep structures.
NAMES = {1: "ctx_a_L", 2: "ctx_b_L", 3: "ctx_a_R", 4: "ctx_b_R", 5: "ctx_c_L", 6: "ctx_c_R",
         7: "rib_1_L", 8: "rib_1_R", 9: "thalamus_L", 10: "thalamus_R"}


def atlas(tmp_path, table=True):
    data = np.zeros((40, 12, 12), np.uint8)
    for label in NAMES:                      # one 2x8x8 block per label along x
        data[4 * label - 3:4 * label - 1, 2:10, 2:10] = label
    nibabel.save(nibabel.Nifti1Image(data, np.eye(4)), str(tmp_path / "atlas.nii.gz"))
    if table:
        (tmp_path / "atlas.txt").write_text("".join(f"{i}\t{n}\n" for i, n in NAMES.items()))


def scene(tmp_path, structures, labels='labels = "atlas.txt"'):
    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent(f'''
        [volumes.atlas]
        source = "atlas.nii.gz"
        {labels}
        ''') + textwrap.dedent(structures))
    return path


def labels_of(loaded):
    return {s.name: s.label for s in loaded.structures}


def test_range_pattern_group_and_rest(tmp_path):
    atlas(tmp_path)
    path = scene(tmp_path, '''
        [[structure]]
        name = "cortex"
        volume = "atlas"
        label = "1-6"
        [[structure]]
        name = "ribs"
        volume = "atlas"
        label = "rib_*"
        [[structure]]
        name = "left thalamus and a parcel"
        volume = "atlas"
        label = ["thalamus_L", 1]
        [[structure]]
        name = "everything else"
        volume = "atlas"
        label = "<rest>"
        ''')
    loaded = load_scene(path)
    assert labels_of(loaded) == {"cortex": [1, 2, 3, 4, 5, 6], "ribs": [7, 8],
                                 "left thalamus and a parcel": [1, 9],
                                 "everything else": [10]}
    assert [s.label_partial for s in loaded.structures] == [True, True, False, True]
    built = build_scene(loaded, progress=False, use_cache=False)
    ribs = next(b for b in built.built if b.name == "ribs").mesh
    # one surface around both rib blocks: |x| from 25 to 30 (voxel centres 25..26 and 29..30);
    # the sign of x is the NIfTI reader's orientation business, not this test's
    np.testing.assert_allclose(np.sort(np.abs(ribs.bounds[:, 0])), [24.5, 30.5], atol=1e-6)
    rest = next(b for b in built.built if b.name == "everything else").mesh
    np.testing.assert_allclose(np.sort(np.abs(rest.bounds[:, 0])), [36.5, 38.5], atol=1e-6)


def test_range_without_table_takes_the_ids_present(tmp_path):
    atlas(tmp_path, table=False)
    path = scene(tmp_path, '''
        [[structure]]
        name = "cortex"
        volume = "atlas"
        label = "5-20"
        ''', labels="")
    loaded = load_scene(path)
    assert loaded.structures[0].label == list(range(5, 21))
    mesh = build_scene(loaded, progress=False, use_cache=False).built[0].mesh
    np.testing.assert_allclose(np.sort(np.abs(mesh.bounds[:, 0])), [16.5, 38.5],
                               atol=1e-6)  # labels 5-10 only


def test_label_table_formats_feed_scene_colours(tmp_path):
    atlas(tmp_path, table=False)
    (tmp_path / "atlas.csv").write_text("id,name,r,g,b\n7,rib_1_L,255,0,0\n8,rib_1_R,0,0,255\n")
    path = scene(tmp_path, '''
        [[structure]]
        name = "left rib"
        volume = "atlas"
        label = "rib_1_L"
        ''', labels='labels = "atlas.csv"')
    spec = load_scene(path).structures[0]
    assert spec.label == [7] and spec.property.color == (1.0, 0.0, 0.0)


def test_seg_nrrd_overlapping_segments_build_two_surfaces(tmp_path):
    layers = np.zeros((2, 16, 16, 16), np.uint8)
    layers[0, 2:14, 2:14, 2:14] = 1
    layers[1, 6:10, 6:10, 6:10] = 1
    header = {"space": "left-posterior-superior", "space directions":
              np.vstack([np.full(3, np.nan), np.eye(3)]), "space origin": np.zeros(3),
              "kinds": ["list", "domain", "domain", "domain"]}
    for n, (name, layer) in enumerate((("liver", 0), ("tumour", 1))):
        header.update({f"Segment{n}_Name": name, f"Segment{n}_Layer": str(layer),
                       f"Segment{n}_LabelValue": "1",
                       f"Segment{n}_Color": "1 0 0" if name == "tumour" else "0.8 0.6 0.5"})
    nrrd.write(str(tmp_path / "seg.seg.nrrd"), layers, header)
    path = tmp_path / "scene.toml"
    path.write_text(textwrap.dedent('''
        [volumes.seg]
        source = "seg.seg.nrrd"
        [[structure]]
        name = "liver"
        volume = "seg"
        label = "liver"
        [[structure]]
        name = "tumour"
        volume = "seg"
        label = "tumour"
        role = "focus"
        '''))
    loaded = load_scene(path)
    assert loaded.structures[1].property.color == (1.0, 0.0, 0.0)
    built = {b.name: b.mesh for b in build_scene(loaded, progress=False, use_cache=False).built}
    np.testing.assert_allclose(built["liver"].bounds, [[1.5] * 3, [13.5] * 3], atol=1e-6)
    np.testing.assert_allclose(built["tumour"].bounds, [[5.5] * 3, [9.5] * 3], atol=1e-6)


@pytest.mark.parametrize("label,message", [
    ('"11-20"', r"no label of 'atlas.nii.gz' lies in '11-20'"),
    ('"6-2"', r"a range runs from a positive id up to a larger one, got '6-2'"),
    ('"0-3"', r"a range runs from a positive id"),
    ('"1-999999"', r"a range spans at most"),
    ('"spine_*"', r"no label name in volume 'atlas.nii.gz' matches 'spine_\*'"),
    ('["<rest>", 1]', r"'<rest>' stands alone"),
])
def test_selection_errors(tmp_path, label, message):
    atlas(tmp_path)
    path = scene(tmp_path, f'''
        [[structure]]
        name = "x"
        volume = "atlas"
        label = {label}
        ''')
    with pytest.raises(InputError, match=message) as err:
        load_scene(path)
    assert str(err.value).startswith(f"{path}: structure 'x': label: ")


def test_rest_errors(tmp_path):
    atlas(tmp_path, table=False)
    rest = '''
        [[structure]]
        name = "{name}"
        volume = "atlas"
        label = "{label}"
        '''
    path = scene(tmp_path, rest.format(name="all", label="<rest>"), labels="")
    with pytest.raises(InputError, match="'<rest>' needs the volume's label table"):
        load_scene(path)
    atlas(tmp_path)
    path = scene(tmp_path, rest.format(name="a", label="<rest>") + rest.format(name="b",
                                                                              label="<rest>"))
    with pytest.raises(InputError, match=r"structure 'b': label: structure 'a' already takes"):
        load_scene(path)
    path = scene(tmp_path, rest.format(name="a", label="1-10") + rest.format(name="b",
                                                                            label="<rest>"))
    with pytest.raises(InputError, match="other structures already take every label"):
        load_scene(path)
