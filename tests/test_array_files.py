"""The cache's array files: what goes in comes out (dtype, shape, bytes), mapped, and a file
cut short or of another kind is refused."""

import numpy as np
import pytest

from pystipple.files.cache import ArrayStore, read_arrays, write_arrays


def arrays():
    rng = np.random.default_rng(5)
    return {"vertices": rng.normal(size=(1001, 3)) + 1e5, "faces": rng.integers(0, 1000, (77, 3)),
            "order": np.arange(13, dtype=np.int32), "index": np.arange(9, dtype=np.uint16),
            "flags": np.array([True, False, True]), "code": np.array("0123456789abcdef"),
            "format": np.array([1, 0, 1]), "scalar": np.float64(-0.0),
            "empty": np.zeros((0, 3), dtype=np.int64), "strided": np.arange(20.0)[::3],
            "fortran": np.asfortranarray(np.arange(12.0).reshape(3, 4))}


def test_arrays_come_back_as_they_went_in(tmp_path):
    given = arrays()
    path = tmp_path / "x.arrays"
    with open(path, "wb") as fh:
        write_arrays(fh, given)
    back = read_arrays(path)
    assert list(back) == list(given)
    for name, a in given.items():
        b = back[name]
        assert b.dtype == a.dtype and b.shape == a.shape, name
        assert np.ascontiguousarray(a).tobytes() == b.tobytes(), name
    assert str(back["code"]) == "0123456789abcdef" and np.signbit(back["scalar"])
    # mapped privately: writing to an array leaves the file as it was
    back["vertices"][0, 0] = 7.0
    assert read_arrays(path)["vertices"][0, 0] == given["vertices"][0, 0]
    assert back["vertices"].ctypes.data % 64 == 0  # aligned


def test_objects_are_not_kept(tmp_path):
    with open(tmp_path / "x.arrays", "wb") as fh, pytest.raises(TypeError, match="object"):
        write_arrays(fh, {"bad": np.array([None, 1], dtype=object)})


def test_a_cut_or_foreign_file_is_a_miss_and_is_rebuilt(tmp_path):
    store = ArrayStore(tmp_path)
    path = store.store("entry", arrays())
    whole = path.read_bytes()
    for broken in (whole[: len(whole) - 8], whole[:30], b"", b"PK\x03\x04 an npz archive",
                   whole.replace(b'"<f8"', b'"|O8"', 1)):
        path.write_bytes(broken)
        assert store.load("entry") is None
    assert store.misses == 5 and store.hits == 0
    store.store("entry", arrays())
    assert store.load("entry") is not None and store.hits == 1
