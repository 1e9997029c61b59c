"""Scene label errors: absent labels before any building, closest names, long lists cut short."""

import textwrap

import numpy as np
import pytest

from conftest import ball
from pystipple.errors import InputError
from pystipple.scene import build_scene, load_scene

AAL = ["Precentral", "Frontal_Sup", "Frontal_Sup_Orb", "Frontal_Mid", "Frontal_Mid_Orb",
       "Frontal_Inf_Oper", "Frontal_Inf_Tri", "Frontal_Inf_Orb", "Rolandic_Oper", "Supp_Motor_Area"]


@pytest.fixture
def ct(tmp_path):
    nibabel = pytest.importorskip("nibabel")
    data = (ball((24, 24, 24), (8, 12, 12), 5) + 2 * ball((24, 24, 24), (17, 12, 12), 4))
    nibabel.save(nibabel.Nifti1Image(data.astype(np.int16), np.eye(4)), tmp_path / "ct.nii.gz")
    return tmp_path / "ct.nii.gz"


def scene(tmp_path, labels, structures):
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent(f"""\
        [volumes.ct]
        source = "ct.nii.gz"
        labels = {labels}
        """) + structures)
    return path


def structure(name, label):
    return f'[[structure]]\nname = "{name}"\nvolume = "ct"\nlabel = {label}\n'


def one_line_error(call, *args):
    with pytest.raises(InputError) as err:
        call(*args)
    text = str(err.value)
    assert "\n" not in text
    return text


TABLE = '{ 1 = "liver", 2 = "tumour", 3 = "vessels" }'


def test_a_label_absent_from_the_volume_is_reported_before_any_surface_is_built(
        tmp_path, ct, monkeypatch):
    from pystipple.surfaces import jobs

    built = []
    real = jobs.march  # marching cubes of one structure (name: its fourth argument)
    monkeypatch.setattr(jobs, "march", lambda *a, **k: built.append(a[3]) or real(*a, **k))
    path = scene(tmp_path, TABLE, structure("liver", 1) + structure("vessels", '"vessels"'))
    text = one_line_error(build_scene, load_scene(path))
    assert text == (f"{path}: structure 'vessels': label: label 3 'vessels' is in the label "
                    "table but absent from volume 'ct' (2 labels present: 1 'liver', 2 'tumour')")
    assert built == []  # the liver, listed first, was not built either
    # with the label fixed, both build (and the check is not in the way)
    path = scene(tmp_path, TABLE, structure("liver", 1) + structure("tumour", '"tumour"'))
    names = [b.name for b in build_scene(load_scene(path)).built]
    assert names == ["liver", "tumour"] and built == ["liver", "tumour"]


def test_labels_missing_without_a_table_row(tmp_path, ct):
    path = scene(tmp_path, "{ 1 = \"liver\" }", structure("blob", "[1, 7, 9]"))
    with pytest.raises(InputError, match="label 7 is not in the label table"):
        load_scene(path)
    path = tmp_path / "t.toml"
    path.write_text('[volumes.ct]\nsource = "ct.nii.gz"\n' + structure("blob", "[1, 7, 9]"))
    text = one_line_error(build_scene, load_scene(path))
    assert text.endswith("structure 'blob': label: labels 7, 9 are absent from volume 'ct' "
                         "(2 labels present: 1, 2)")


@pytest.mark.parametrize("body, expected", [
    (structure("x", '"tumor"'), "label: no label named 'tumor' in volume 'ct.nii.gz' "
                                "(did you mean 'tumour'?) (3 labels: 1 'liver', 2 'tumour', "
                                "3 'vessels')"),
    (structure("x", 1) + 'colour = [1, 0, 0]\n', "colour: unknown key (did you mean 'color'?)"),
    (structure("x", 1) + 'style = "stiple"\n',
     "style: expected one of shade, stipple, color-stipple, got 'stiple' (did you mean "
     "'stipple'"),
    ('[[structure]]\nname = "x"\nvolume = "CT"\nlabel = 1\n',
     "volume: no volume 'CT' in [volumes] (did you mean 'ct'?)"),
    (structure("x", '"Liver"'), "(did you mean 'liver'?)"),
])
def test_unknown_names_get_the_closest_known_ones(tmp_path, ct, body, expected):
    path = scene(tmp_path, TABLE, body)
    assert expected in one_line_error(load_scene, path)


def test_a_far_off_name_gets_no_suggestion(tmp_path, ct):
    path = scene(tmp_path, TABLE, structure("x", '"femur"'))
    text = one_line_error(load_scene, path)
    assert "did you mean" not in text and "no label named 'femur'" in text


def test_long_label_lists_are_cut_with_a_count(tmp_path, ct):
    names = [f"{n}_{side}" for n in AAL for side in "LR"]
    names += [f"Region_{k}" for k in range(117 - len(names))]
    table = "{ " + ", ".join(f'{i + 1} = "{n}"' for i, n in enumerate(names)) + " }"
    path = scene(tmp_path, table, structure("x", '"Precentral_X"'))
    text = one_line_error(load_scene, path)
    assert "(did you mean 'Precentral_L' or 'Precentral_R'?)" in text
    assert ("(117 labels: 1 'Precentral_L', 2 'Precentral_R', 3 'Frontal_Sup_L', "
            "4 'Frontal_Sup_R', "
            "5 'Frontal_Sup_Orb_L', 6 'Frontal_Sup_Orb_R', 7 'Frontal_Mid_L', 8 'Frontal_Mid_R', "
            "9 'Frontal_Mid_Orb_L', 10 'Frontal_Mid_Orb_R', ... and 107 more)") in text
    assert len(text) < 500
    path = scene(tmp_path, table, structure("x", 200))
    assert "(117 ids: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, ... and 107 more)" in one_line_error(
        load_scene, path)
