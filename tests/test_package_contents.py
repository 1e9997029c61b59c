"""The wheel check of .ci/package: it finds the source tree's files itself and fails on a
package, module or data file the wheel lacks (the real build runs in .ci/package)."""

import importlib.util
import zipfile

from conftest import REPO

spec = importlib.util.spec_from_file_location("wheel_contents", REPO / ".ci" / "wheel_contents.py")
wheel_contents = importlib.util.module_from_spec(spec)
spec.loader.exec_module(wheel_contents)


def fake_wheel(path, files):
    with zipfile.ZipFile(path, "w") as archive:
        record = "".join(f"{f},sha256=x,1\n" for f in sorted(files))
        archive.writestr("pystipple-0.dist-info/RECORD", record + "pystipple-0.dist-info/RECORD,,\n")
    return path


def test_the_source_side_is_found_through_the_links():
    tree = wheel_contents.source_files(REPO)
    # the shaders and the scenes reach the package through links; both are followed
    assert "pystipple/glsl120/stipple.frag" in tree
    assert "pystipple/examples/liver.toml" in tree
    assert "pystipple/files/__init__.py" in tree
    assert not [f for f in tree if "__pycache__" in f or f.endswith(".pyc")]


def test_a_complete_wheel_passes(tmp_path, capsys):
    tree = wheel_contents.source_files(REPO)
    assert wheel_contents.main([str(fake_wheel(tmp_path / "w.whl", tree)), str(REPO)]) == 0
    assert "packages" in capsys.readouterr().out


def test_a_missing_data_file_or_subpackage_fails(tmp_path, capsys):
    tree = wheel_contents.source_files(REPO)
    shader = sorted(f for f in tree if f.endswith(".frag"))[0]
    wheel = fake_wheel(tmp_path / "w.whl", tree - {shader})
    assert wheel_contents.main([str(wheel), str(REPO)]) == 1
    assert f"{shader} is missing" in capsys.readouterr().err

    without_files = {f for f in tree if not f.startswith("pystipple/files/")}
    wheel = fake_wheel(tmp_path / "w2.whl", without_files)
    assert wheel_contents.main([str(wheel), str(REPO)]) == 1
    err = capsys.readouterr().err
    assert "package pystipple.files is missing" in err
    assert "pystipple/files/formats.py is missing" in err


def test_a_data_file_no_pattern_covers_is_named(tmp_path, capsys):
    root = tmp_path / "tree"
    (root / "pystipple" / "assets").mkdir(parents=True)
    (root / "pystipple" / "__init__.py").write_text("")
    (root / "pystipple" / "assets" / "font.woff2").write_bytes(b"x")
    (root / "setup.cfg").write_text((REPO / "setup.cfg").read_text())
    wheel = fake_wheel(tmp_path / "w.whl", {"pystipple/__init__.py"})
    assert wheel_contents.main([str(wheel), str(root)]) == 1
    assert ("pystipple/assets/font.woff2 is missing (no package_data pattern in setup.cfg "
            "matches it)") in capsys.readouterr().err
