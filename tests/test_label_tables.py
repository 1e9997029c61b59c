"""Label tables in the formats tools and atlases ship, detected by content."""

import pytest

from pystipple.errors import InputError
from pystipple.volumes.labels import LabelInfo
from pystipple.volumes.label_tables import read_label_table

ITKSNAP = '''################################################
# ITK-SnAP Label Description File
# File format:
# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
################################################
    0     0    0    0        0  0  0    "Clear Label"
    1   255    0    0        1  1  1    "Liver"
    2     0  255    0        1  1  1    "Portal vein"
   12     0    0  255      0.5  1  0    "Left kidney (cortex)"
'''
FREESURFER = '''#$Id: FreeSurferColorLUT.txt
#No. Label Name:                            R   G   B   A

0   Unknown                                 0   0   0   0
2   Left-Cerebral-White-Matter              245 245 245 0
17  Left-Hippocampus                        220 216 20  0

1001    ctx-lh-bankssts                     25  100 40  0
'''
SLICER = '''# Color table file GenericAnatomyColors.ctbl
# 3 values
0 background 0 0 0 0
1 tissue 128 174 128 255
2 bone 241 214 145 255
'''
AAL = "1\tPrecentral_L\t2001\n2\tPrecentral_R\t2002\n3\tFrontal_Sup_2_L\t2101\n"
PLAIN_SPACES = "1 left hippocampus\n2 right hippocampus\n10 brain stem\n"
NUMBERED_NAMES = "1 Label 1\n2 Label 2\n"
CSV_HEADER = "label_id,name,r,g,b\n1,liver,255,0,0\n2,spleen,0,128,255\n"
CSV_HEX = "index;structure;color\n4;aorta;#ff0000\n5;vena cava;#0000FF\n"
CSV_BARE = "1,liver\n2,gall bladder\n"


def write(tmp_path, text, name="labels.txt"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_itksnap_label_description(tmp_path):
    table = read_label_table(write(tmp_path, ITKSNAP))
    assert table == {1: LabelInfo("Liver", (1.0, 0.0, 0.0)),
                     2: LabelInfo("Portal vein", (0.0, 1.0, 0.0)),
                     12: LabelInfo("Left kidney (cortex)", (0.0, 0.0, 1.0))}


def test_freesurfer_colour_lut(tmp_path):
    table = read_label_table(write(tmp_path, FREESURFER, "FreeSurferColorLUT.txt"))
    assert sorted(table) == [2, 17, 1001]
    assert table[17] == LabelInfo("Left-Hippocampus", (round(220 / 255, 6), round(216 / 255, 6),
                                                       round(20 / 255, 6)))


def test_slicer_colour_table(tmp_path):
    table = read_label_table(write(tmp_path, SLICER, "anatomy.ctbl"))
    assert table == {1: LabelInfo("tissue", (round(128 / 255, 6), round(174 / 255, 6),
                                             round(128 / 255, 6))),
                     2: LabelInfo("bone", (round(241 / 255, 6), round(214 / 255, 6),
                                           round(145 / 255, 6)))}


@pytest.mark.parametrize("text,expected", [
    (AAL, {1: "Precentral_L", 2: "Precentral_R", 3: "Frontal_Sup_2_L"}),   # atlas code dropped
    (PLAIN_SPACES, {1: "left hippocampus", 2: "right hippocampus", 10: "brain stem"}),
    (NUMBERED_NAMES, {1: "Label 1", 2: "Label 2"}),                       # numbers in names kept
])
def test_plain_id_name_lists(tmp_path, text, expected):
    table = read_label_table(write(tmp_path, text))
    assert {i: info.name for i, info in table.items()} == expected
    assert all(info.color is None for info in table.values())


@pytest.mark.parametrize("text,expected", [
    (CSV_HEADER, {1: LabelInfo("liver", (1.0, 0.0, 0.0)),
                  2: LabelInfo("spleen", (0.0, round(128 / 255, 6), 1.0))}),
    (CSV_HEX, {4: LabelInfo("aorta", (1.0, 0.0, 0.0)), 5: LabelInfo("vena cava", (0.0, 0.0, 1.0))}),
    (CSV_BARE, {1: LabelInfo("liver"), 2: LabelInfo("gall bladder")}),
    ("id,name,red,green,blue\n3,tumour,0.9,0.1,0.0\n", {3: LabelInfo("tumour", (0.9, 0.1, 0.0))}),
])
def test_csv(tmp_path, text, expected):
    assert read_label_table(write(tmp_path, text, "labels.csv")) == expected


def test_a_thousand_row_atlas_is_read(tmp_path):
    text = "".join(f"{i} region_{i} {i % 256} {(3 * i) % 256} {(7 * i) % 256} 0\n"
                   for i in range(1, 1001))
    table = read_label_table(write(tmp_path, text))
    assert len(table) == 1000 and table[1000].name == "region_1000"


@pytest.mark.parametrize("text,message", [
    ("liver = 1\nspleen = 2\n", r"not a label table of a known format .*row 1"),
    ("1 liver\n1 spleen\n", "label id 1 appears twice"),
    ("# only comments\n\n", "holds no rows"),
    ("0 background\n", "holds only the background"),
    ("id,name\nliver,1\n", "not a label table"),
    ("\x00\x01binary", "not a label table"),
])
def test_unknown_format_is_one_line_naming_the_file(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(InputError, match=message) as err:
        read_label_table(path)
    assert str(err.value).startswith(f"{path}: labels: ")
    assert "\n" not in str(err.value)
