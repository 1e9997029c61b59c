"""The VTK and pyvista examples of the docs (docs/examples) run, as a user would run them."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, subprocess_env

pytest.importorskip("pyvista", reason="the 'vtk' extra is not installed")
EXAMPLES = REPO / "docs" / "examples"


def run_example(name, *args, cwd):
    out = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd,
                         capture_output=True, text=True, env=subprocess_env(), timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "ERR|" not in out.stderr, out.stderr[-2000:]  # VTK's pipeline errors are only logged
    return out


def colours(path):
    from PIL import Image

    with Image.open(path) as png:
        assert png.format == "PNG"
        pixels = np.asarray(png.convert("RGB")).astype(int)
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return png.size, {"red": ((r - g > 60) & (r - b > 60)).mean(),
                      "blue": ((b - r > 60) & (b - g > 30)).mean(),
                      "dark": ((r < 100) & (g < 100) & (b < 100)).mean()}


def test_the_vtk_label_volume_pipeline_writes_its_png(tmp_path):
    run_example("vtk_label_pipeline.py", "out.png", "--size", "200", "150", cwd=tmp_path)
    size, seen = colours(tmp_path / "out.png")
    assert size == (200, 150)
    assert seen["red"] > 0.01 and seen["blue"] > 0.01 and seen["dark"] > 0.01, seen


def test_the_pyvista_notebook_runs_as_a_script(tmp_path):
    out = run_example("pyvista_notebook.py", "notebook.png", cwd=tmp_path)
    assert "(360, 480, 4) uint8" in out.stdout
    size, seen = colours(tmp_path / "notebook.png")
    assert size == (480, 360)
    assert seen["red"] > 0.01 and seen["blue"] > 0.01 and seen["dark"] > 0.01, seen


def test_the_adapter_benchmark_runs_and_its_outputs_parse(tmp_path):
    import json

    from bench.vtk_adapter import main

    assert main(["--subdivisions", "2", "--size", "32", "--repetitions", "1", "--frames", "1",
                 "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "vtk_adapter.json").read_text())
    assert result["faces"] == 320 and result["size"] == 32
    assert set(result["overhead_percent"]) == {"mesh", "first_frame", "frame"}
    assert "| next frame after a camera turn |" in (tmp_path / "vtk_adapter.md").read_text()
