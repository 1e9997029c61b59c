"""What a label's name says it is (``scene.anatomy``), and the looks and groups the starter
scene gives each body system."""

import numpy as np
import pytest

from pystipple.render.lines import Lines
from pystipple.render.tone import Tone
from pystipple.scene.anatomy import SYSTEMS, anatomy, usual_color
from pystipple.scene.starter import LOOKS, SECTIONS

# TotalSegmentator's ``total`` task (v2) as it splits it into the five parts its models
# are trained on (organs, vertebrae, cardiac, muscles, ribs): every class name, by part.
TS_ORGANS = ["spleen", "kidney_right", "kidney_left", "gallbladder", "liver", "stomach",
             "pancreas", "adrenal_gland_right", "adrenal_gland_left", "lung_upper_lobe_left",
             "lung_lower_lobe_left", "lung_upper_lobe_right", "lung_middle_lobe_right",
             "lung_lower_lobe_right", "esophagus", "trachea", "thyroid_gland", "small_bowel",
             "duodenum", "colon", "urinary_bladder", "prostate"]
TS_CYSTS = ["kidney_cyst_left", "kidney_cyst_right"]  # in the organs part; findings
TS_VERTEBRAE = (["sacrum", "vertebrae_S1"] + [f"vertebrae_L{n}" for n in range(5, 0, -1)]
                + [f"vertebrae_T{n}" for n in range(12, 0, -1)]
                + [f"vertebrae_C{n}" for n in range(7, 0, -1)])
TS_ARTERIES = ["aorta", "brachiocephalic_trunk", "subclavian_artery_right",
               "subclavian_artery_left", "common_carotid_artery_right",
               "common_carotid_artery_left", "iliac_artery_left", "iliac_artery_right"]
TS_VEINS = ["pulmonary_vein", "brachiocephalic_vein_left", "brachiocephalic_vein_right",
            "superior_vena_cava", "inferior_vena_cava", "portal_vein_and_splenic_vein",
            "iliac_vena_left", "iliac_vena_right"]
TS_HEART = ["heart", "atrial_appendage_left"]     # in the cardiac part with the vessels
TS_BONES = ["humerus_left", "humerus_right", "scapula_left", "scapula_right",
            "clavicula_left", "clavicula_right", "femur_left", "femur_right", "hip_left",
            "hip_right", "skull"]                  # in the muscles part
TS_MUSCLES = ["gluteus_maximus_left", "gluteus_maximus_right", "gluteus_medius_left",
              "gluteus_medius_right", "gluteus_minimus_left", "gluteus_minimus_right",
              "autochthon_left", "autochthon_right", "iliopsoas_left", "iliopsoas_right"]
TS_NERVOUS = ["spinal_cord", "brain"]             # in the muscles part too
TS_RIBS = ([f"rib_{side}_{n}" for side in ("left", "right") for n in range(1, 13)]
           + ["sternum", "costal_cartilages"])


def test_totalsegmentator_total_classes_fall_in_its_own_parts():
    every = (TS_ORGANS + TS_CYSTS + TS_VERTEBRAE + TS_ARTERIES + TS_VEINS + TS_HEART
             + TS_BONES + TS_MUSCLES + TS_NERVOUS + TS_RIBS)
    assert len(every) == len(set(every)) == 117     # the whole v2 class map
    expected = {**{n: ("organ", None) for n in TS_ORGANS + TS_HEART + TS_NERVOUS},
                **{n: ("focus", None) for n in TS_CYSTS},
                **{n: ("bone", "vertebrae") for n in TS_VERTEBRAE},
                **{n: ("artery", "arteries") for n in TS_ARTERIES},
                **{n: ("vein", "veins") for n in TS_VEINS},
                **{n: ("bone", "bones") for n in TS_BONES},
                **{n: ("muscle", "muscles") for n in TS_MUSCLES},
                **{n: ("bone", "rib cage") for n in TS_RIBS}}
    got = {n: (anatomy(n).system, anatomy(n).group) for n in every}
    assert got == expected


@pytest.mark.parametrize("name, system, group", [
    ("liver_tumor", "focus", None), ("lung_nodules", "focus", None),
    ("Lesion 2", "focus", None), ("metastasis", "focus", None),
    ("intracerebral_hemorrhage", "focus", None),
    ("carotid arteries", "artery", "arteries"), ("jugular veins", "vein", "veins"),
    ("internal_jugular_vein_left", "vein", "veins"), ("liver_vessels", "vessel", "vessels"),
    ("pulmonary_artery", "artery", "arteries"), ("coronary_arteries", "artery", "arteries"),
    ("sternocleidomastoid", "muscle", "muscles"), ("deep neck muscles", "muscle", "muscles"),
    ("inferior_rectus_muscle_right", "muscle", "muscles"),
    ("sterno_thyroid_left", "muscle", "muscles"), ("thyroid_cartilage", "bone", "bones"),
    ("thyroid_gland", "organ", None), ("thyroid", "organ", None),
    ("vertebrae", "bone", "vertebrae"), ("L3", "bone", "vertebrae"),
    ("intervertebral_discs", "bone", "vertebrae"), ("ribs", "bone", "rib cage"),
    ("soft tissue", "body", None), ("body_trunc", "body", None), ("skin", "body", None),
    ("subcutaneous_fat", "body", None),
    # brain atlas regions are organs, whatever muscle or bone their names recall
    ("Rectus_L", "organ", None), ("Temporal_Pole_Sup_R", "organ", None),
    ("Cerebelum_Crus1_L", "organ", None), ("Vermis_1_2", "organ", None),
    ("Precentral_L", "organ", None), ("distribution", "organ", None),
    ("label 7", "organ", None), ("", "organ", None),
])
def test_names_of_other_tools_and_atlases(name, system, group):
    assert (anatomy(name).system, anatomy(name).group) == (system, group)


def test_every_system_has_a_look_that_outlines_and_tones_it():
    assert set(LOOKS) == set(SYSTEMS) == set(SECTIONS)
    for system, look in LOOKS.items():
        assert Lines(width=look.line_width, color=look.line_color).silhouette
        assert Tone.of(look.tone) is not None, system
    assert LOOKS["focus"].style == "shade"
    assert {s for s, look in LOOKS.items() if look.style == "color-stipple"} == {
        "organ", "artery", "vein", "vessel", "muscle", "body"}
    # bones: a light stipple (lit everywhere, fewer dots) that stays opaque
    assert LOOKS["bone"].style == "stipple" and LOOKS["bone"].ambient > 0
    assert LOOKS["bone"].opacity == LOOKS["bone"].dot_opacity == 1.0
    # muscles and the body surface faint and see-through, organs and vessels opaque
    assert LOOKS["body"].opacity < LOOKS["muscle"].opacity < 0.5
    assert LOOKS["organ"].opacity == LOOKS["artery"].opacity == 1.0


def test_usual_colours_red_arteries_blue_veins_and_palette_for_the_unknown():
    red, blue = usual_color("aorta", "artery"), usual_color("iliac_vena_left", "vein")
    assert red[0] > 0.8 > 0.2 > red[1] and blue[2] > 0.8 > 0.4 > blue[0]
    assert usual_color("liver", "organ") != usual_color("spleen", "organ")
    assert usual_color("Precentral_L", "organ") is None       # the palette's hues
    assert usual_color("liver_tumor", "focus") is None        # the starter's focus colours


def starter(tmp_path, names, boxes, spacing=2.0, table=True):
    """A label map of ``names`` (index boxes, painted in order) and its starter scene text."""
    import nibabel

    from pystipple.scene.starter import starter_scene

    data = np.zeros((40, 40, 40), np.uint8)
    for label, box in enumerate(boxes, 1):
        data[tuple(slice(a, b) for a, b in box)] = label
    affine = np.diag([-spacing, -spacing, spacing, 1.0])   # RAS: index i runs to the left
    nibabel.save(nibabel.Nifti1Image(data, affine), str(tmp_path / "seg.nii.gz"))
    if table:
        (tmp_path / "seg.txt").write_text("".join(f"{i} {n}\n" for i, n in enumerate(names, 1)))
    return starter_scene(tmp_path / "seg.nii.gz", tmp_path / "s.toml")


def test_organs_in_front_of_the_focus_are_see_through_and_the_rest_opaque(tmp_path):
    """Seen from the front (the affine maps index j to LPS y = 2 j: low j is anterior), the
    stomach and the aorta lie in front of the tumour, the liver holds it, the spleen is
    beside it and the kidney behind it."""
    import tomllib

    names = ["liver", "liver_tumor", "stomach", "spleen", "kidney_left", "aorta"]
    boxes = [((10, 30), (10, 30), (10, 30)), ((16, 22), (18, 24), (16, 22)),
             ((15, 23), (2, 8), (15, 23)), ((32, 38), (15, 25), (15, 25)),
             ((16, 22), (32, 38), (16, 22)), ((18, 21), (1, 9), (17, 20))]
    text, count = starter(tmp_path, names, boxes)
    structures = {s["name"]: s for s in tomllib.loads(text)["structure"]}
    assert count == 6 and set(structures) == set(names)
    opacity = {n: s.get("opacity", 1.0) for n, s in structures.items()}
    assert opacity == {"liver": 0.5, "stomach": 0.5, "liver_tumor": 1.0, "spleen": 1.0,
                       "kidney_left": 1.0, "aorta": 1.0}
    # the aorta lies in front of the tumour too, but vessels are thin: they stay opaque
    assert "shows the focus" in text.split('name = "stomach"')[1].split("[[structure]]")[0]


def test_more_labels_than_structures_group_by_system_then_by_side_or_number(tmp_path):
    import tomllib

    names = ([f"rib_left_{n}" for n in range(1, 13)] + [f"rib_right_{n}" for n in range(1, 13)]
             + ["sternum", "vertebrae_L1", "vertebrae_L2", "sacrum", "aorta",
                "iliac_artery_left", "iliac_artery_right", "iliac_vena_left",
                "iliac_vena_right", "kidney_left", "kidney_right", "liver", "liver_tumor",
                "iliopsoas_left", "iliopsoas_right"])
    boxes = [((i % 38, i % 38 + 1), (i // 38, i // 38 + 1), (0, 1)) for i in range(len(names))]
    text, count = starter(tmp_path, names, boxes)
    scene = tomllib.loads(text)
    labels = {s["name"]: s["label"] for s in scene["structure"]}
    assert labels == {"liver_tumor": "liver_tumor", "kidney": "kidney_*", "liver": "liver",
                      "arteries": ["aorta", "iliac_artery_*"], "veins": "iliac_vena_*",
                      "rib cage": ["rib_*", "sternum"], "vertebrae": ["vertebrae_*", "sacrum"],
                      "muscles": "iliopsoas_*"}
    assert count == len(labels) == 8
    # in system order: the focus first, then organs, vessels, bones, muscles
    order = [s["name"] for s in scene["structure"]]
    assert order.index("liver_tumor") == 0 and order.index("muscles") == len(order) - 1
    assert order.index("arteries") < order.index("rib cage")
    styles = {s["name"]: s["style"] for s in scene["structure"]}
    assert styles == {"liver_tumor": "shade", "kidney": "color-stipple", "liver": "color-stipple",
                      "arteries": "color-stipple", "veins": "color-stipple",
                      "rib cage": "stipple", "vertebrae": "stipple", "muscles": "color-stipple"}


def test_unnamed_labels_get_distinct_palette_colours_and_a_table_to_edit(tmp_path):
    import tomllib

    text, count = starter(tmp_path, ["a", "b", "c"], [((0, 4), (0, 4), (0, 4)),
                                                       ((5, 9), (0, 4), (0, 4)),
                                                       ((10, 14), (0, 4), (0, 4))], table=False)
    scene = tomllib.loads(text)
    colours = [tuple(s["color"]) for s in scene["structure"]]
    assert count == 3 and len(set(colours)) == 3
    assert {s["name"] for s in scene["structure"]} == {"label 1", "label 2", "label 3"}
    assert scene["volumes"]["seg"]["labels"]["2"]["name"] == "label 2"
