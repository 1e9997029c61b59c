"""Names moved out of their old modules keep working for one release, with a warning that
names the replacement."""

import pytest

from pystipple.errors import MovedWarning


@pytest.mark.parametrize("old_module, name, new_module", [
    ("pystipple.volumes.data_sets", "LabelInfo", "pystipple.volumes.labels"),
    ("pystipple.batch.frames", "render_animation", "pystipple.batch.animate"),
])
def test_a_moved_name_warns_with_its_new_place(old_module, name, new_module):
    import importlib

    old = importlib.import_module(old_module)
    with pytest.warns(MovedWarning, match=rf"use {new_module}\.{name}$"):
        value = getattr(old, name)
    assert value is getattr(importlib.import_module(new_module), name)
    with pytest.raises(AttributeError, match="no attribute 'NoSuchName'"):
        old.NoSuchName


def test_the_fixed_list_of_line_kinds_warns_with_the_registry():
    from pystipple.render import lines

    with pytest.warns(MovedWarning, match=r"use pystipple\.render\.lines\.line_kind_names\(\)"):
        kinds = lines.KINDS
    assert kinds == lines.line_kind_names() == ("silhouette", "crease", "suggestive")


def test_from_import_of_a_moved_name_warns_too():
    with pytest.warns(MovedWarning, match="data_sets.LabelInfo"):
        from pystipple.volumes.data_sets import LabelInfo
    assert LabelInfo("liver").name == "liver"
