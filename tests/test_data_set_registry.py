"""A scene's named volumes come from the data-set registry (``volumes.data_sets.DATA_SETS``):
``VolumeSource`` asks it and names none itself, so a new data set is one row."""

import ast
import inspect

import pytest

from pystipple.errors import InputError
from pystipple.volumes import data_sets
from pystipple.volumes.data_sets import DATA_SETS, DataSet, VolumeSource, resolve_source
from pystipple.volumes.labels import LabelInfo


def test_volume_source_names_no_data_set():
    tree = ast.parse(inspect.getsource(VolumeSource))
    named = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
             and isinstance(n.value, str) and n.value in DATA_SETS]
    assert named == []
    assert "phantom:neck" in DATA_SETS and data_sets.BUILTIN_SOURCES == tuple(DATA_SETS)


def test_a_new_data_set_is_one_registry_row(monkeypatch, tmp_path):
    made = []
    table = {3: LabelInfo("toy organ", (0.5, 0.5, 0.5))}
    toy = DataSet("toy:ball", lambda: made.append("loaded") or "a volume",
                  files=lambda: [tmp_path / "toy.raw"], labels=lambda: dict(table))
    (tmp_path / "toy.raw").write_bytes(b"toy")
    monkeypatch.setitem(DATA_SETS, toy.name, toy)
    source = resolve_source("toy:ball", tmp_path, "scene.toml")
    assert source.data_set is toy
    source.check("scene.toml")
    assert source.label_table() == table
    assert source.load() == "a volume" and made == ["loaded"]
    before = source.fingerprint()["files"]
    (tmp_path / "toy.raw").write_bytes(b"another toy")
    assert source.fingerprint()["files"] != before  # the key follows the data set's files


def test_a_missing_data_set_names_the_scene_field(monkeypatch):
    def missing():
        raise InputError("not installed; run: pip install toy-data", "toy-data", "source")

    monkeypatch.setitem(DATA_SETS, "toy:gone", DataSet("toy:gone", lambda: None, missing))
    with pytest.raises(InputError) as caught:
        VolumeSource("toy:gone").check("scene.toml: volumes.a", "source")
    assert str(caught.value).startswith("scene.toml: volumes.a: source: not installed")
    with pytest.raises(InputError, match="unknown data set"):
        resolve_source("toy:nothing", ".", "scene.toml")


def test_the_phantom_loads_through_the_registry():
    source = resolve_source("phantom:neck", ".", "scene.toml")
    volume = source.load()
    assert volume.data.ndim == 3
    names = {info.name for info in source.label_table().values()}
    assert len(names) >= 3
