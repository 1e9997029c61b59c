"""The benchmark code on tiny meshes and few frames: it runs, its outputs parse.

No test here asserts a speed.
"""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from bench import error_vs_time, table1
from bench.timing import llvmpipe_threads
from conftest import subprocess_env
from bench.face_count import to_face_count, within


@pytest.mark.parametrize("target", [200, 1000, 5298])
def test_face_count_hits_its_target(target):
    import trimesh

    tm = trimesh.creation.icosphere(2)  # 320 faces: both decimation and refinement
    vertices, faces = to_face_count(tm.vertices, tm.faces, target)
    assert within(len(faces), target)
    assert abs(len(faces) - target) <= max(0.005 * target, 1)
    assert trimesh.Trimesh(vertices, faces).is_watertight


def test_table1_runs_and_its_outputs_parse(tmp_path):
    args = table1.build_parser().parse_args(
        ["--out", str(tmp_path), "--synthetic", "--polygons-scale", "0.005", "--frames", "2",
         "--warmup", "1", "--rows", "Kidney", "Thorax", "--size", "96", "--quiet"])
    table1.run(args)
    report = json.loads((tmp_path / "table1.json").read_text())
    assert [r["model"] for r in report["rows"]] == ["Kidney", "Thorax"]
    for row in report["rows"]:
        assert within(row["polygons"], round(row["polygons_paper"] * 0.005))
        assert {"shade", "stipple", "plain", "plain_culled", "stipple_lod"} <= set(row["modes"])
        # Meshes this small get no levels: --lod draws every face, the same image.
        assert row["lod"]["faces"] == row["polygons"] and row["lod"]["level"] == 0
        assert row["lod"]["silhouette_differs"] == 0.0
        for m in row["modes"].values():
            assert m["frames"] == 2 and m["fps"] == pytest.approx(1000.0 / m["ms"], rel=1e-6)
        assert row["ratio"] == pytest.approx(row["modes"]["stipple"]["fps"] / row["modes"]["shade"]["fps"])
        for style, b in row["breakdown"].items():  # the parts add up to the frame
            parts = b["python_ms"] + b["vertex_ms"] + b["fragment_ms"]
            assert parts == pytest.approx(row["modes"][style]["ms"], rel=1e-9)
            assert b["readback_ms"] == pytest.approx(
                row["modes"][f"{style}_read"]["ms"] - row["modes"][style]["ms"], rel=1e-9)
            assert b["front_to_back_speedup"] == pytest.approx(
                row["modes"][f"{style}_unordered"]["ms"] / row["modes"][style]["ms"], rel=1e-9)
    machine = report["machine"]
    assert machine["cpu"] and "llvmpipe" in machine["gl_renderer"]
    assert machine["llvmpipe_threads"] == llvmpipe_threads()  # what this process runs
    assert report["command"].startswith("python -m bench.table1")
    with open(tmp_path / "table1.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["model"] for r in rows] == ["Kidney", "Thorax"]
    assert float(rows[0]["stipple_fps"]) == pytest.approx(report["rows"][0]["modes"]["stipple"]["fps"],
                                                          rel=1e-3)
    dots = report["dot_count"]
    counts = [d["dark_pixels"] for d in dots["rows"]]
    assert counts[0] > counts[-1]  # a dimmer light draws more dots
    for name in ("table1.png", "dot_count.png", "table1.md", "dot_count.csv", "command.txt"):
        assert (tmp_path / name).stat().st_size > 0
    assert "| Kidney |" in (tmp_path / "table1.md").read_text()
    assert "Cost per frame in ms" in (tmp_path / "table1.md").read_text()
    goals = report["goals"]
    assert goals["min_ratio"] == min(r["ratio"] for r in report["rows"])
    assert goals["ratio_met"] == (goals["min_ratio"] >= 0.95)
    thorax = report["rows"][1]
    assert goals["thorax_stipple_fps"] == thorax["modes"]["stipple"]["fps"]
    assert goals["thorax_over_plain"] == thorax["stipple_over_plain"]
    assert "Goals: stippling/shading >= 0.95" in (tmp_path / "table1.md").read_text()
    for row, csv_row in zip(report["rows"], rows):  # lines on/off, in the same run
        assert row["lines_cost"] == pytest.approx(
            row["modes"]["stipple_lines"]["ms"] / row["modes"]["stipple"]["ms"] - 1.0)
        assert float(csv_row["lines_cost"]) == pytest.approx(row["lines_cost"], abs=1e-4)
        assert f"| {row['model']} | {row['modes']['stipple']['fps']:.1f} |" in (
            tmp_path / "table1.md").read_text()


def test_table1_lines_mode_draws_silhouettes_and_creases():
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.render.gl.window import OffscreenWindow

    box = from_trimesh(trimesh.creation.box((1.0, 0.8, 0.6)).subdivide().subdivide())
    with OffscreenWindow(64) as window:
        draw = table1._lines_mode(box, window, 2.0)
        draw(0)
        image = window.read_pixels()
    counts = draw.renderer.last_frame[0]["lines"]
    assert counts["crease"] == 12 * 4 and counts["silhouette"] > 0  # 12 edges, 4 pieces each
    assert np.count_nonzero(image[..., :3].sum(axis=2) < 100) > 50


def test_cli_reaches_the_benchmarks(tmp_path):
    from pystipple.cli import main

    code = main(["bench", "table1", "--out", str(tmp_path), "--synthetic", "--polygons-scale",
                 "0.005", "--frames", "1", "--warmup", "0", "--rows", "Kidney", "--no-peers",
                 "--no-dot-count", "--size", "64", "--quiet"])
    assert code == 0
    assert json.loads((tmp_path / "table1.json").read_text())["rows"][0]["model"] == "Kidney"


def test_cli_help_lists_the_benchmark_options():
    out = subprocess.run([sys.executable, "-m", "pystipple", "bench", "table1", "--help"],
                         capture_output=True, text=True, env=subprocess_env())
    assert out.returncode == 0, out.stderr
    for option in ("--out", "--frames", "--warmup", "--rows", "--no-peers", "--size"):
        assert option in out.stdout


@pytest.mark.parametrize("threads", ["1", "3"])
def test_llvmpipe_threads_are_counted_not_assumed(threads):
    code = ("from bench.timing import llvmpipe_threads\n"
            "from pystipple.render.gl.window import OffscreenWindow\n"
            "from pystipple.render.renderer import Renderer\n"
            "import trimesh\n"
            "r = Renderer(); r.add_actor(trimesh.creation.icosphere(1)); r.reset_camera()\n"
            "with OffscreenWindow(32) as w:\n    w.render(r)\n    print(llvmpipe_threads())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env(LP_NUM_THREADS=threads))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-1] == threads


def test_error_vs_time_runs_and_its_outputs_parse(tmp_path):
    args = error_vs_time.build_parser().parse_args(
        ["--out", str(tmp_path), "--synthetic", "--polygons-scale", "0.02", "--frames", "2",
         "--warmup", "0", "--every", "1", "--size", "96", "--surface-targets", "3000", "--quiet"])
    error_vs_time.run(args)
    report = json.loads((tmp_path / "error_vs_time.json").read_text())
    assert len(report["renderer"]) == 3 * 3 * 2 * 2
    assert all(0.0 <= r["error"] <= 1.0 and r["frame_ms"] > 0 for r in report["renderer"])
    surface = report["surface"]["rows"]
    assert surface[0]["mean_distance_mm"] == pytest.approx(0.0, abs=1e-6)  # the reference itself
    assert any(r["target_faces"] == 3000 for r in surface)
    for name in ("error_vs_time.png", "error_vs_time_renderer.csv", "error_vs_time_surface.csv"):
        assert (tmp_path / name).stat().st_size > 0


def test_tone_error_and_pareto():
    mask = np.ones((8, 8), dtype=bool)
    flat = np.full((8, 8), 0.5)
    assert error_vs_time.tone_error(flat, flat, mask, 3) == 0.0
    checker = (np.indices((8, 8)).sum(axis=0) % 2).astype(float)  # 50 % dots
    assert error_vs_time.tone_error(checker, flat, mask, 2) < 0.01
    assert error_vs_time.pareto([(1, 5), (2, 3), (3, 4), (4, 1)]) == [0, 1, 3]


def test_hit_rule_measures_find_blobs_and_bars_and_spare_the_texture():
    from bench import hit_rules
    from pystipple.texture.tone_texture import default_texture

    texture = default_texture()
    h = w = 96
    image = np.full((h, w, 3), 255, np.uint8)
    mask = np.ones((h, w), bool)
    image[10:16, 10:16] = 0  # 6x6 solid square at T_s = 1: a blob (area 36 >= 16, fill 1)
    for k in range(12):  # a diagonal bar 2 px wide, 12 px long
        image[40 + k, 30 + k:32 + k] = 0
    image[70, 5:10] = 0  # 5 px: too short for a bar
    att = {"mask": mask, "intensity": np.full((h, w), 0.5, np.float32)}
    m = hit_rules.measure(image, att, texture, 1)
    assert m["blob_ink"] == 36 and m["blobs"] == 1
    assert m["bars"] == 1 and m["bar_ink"] == 2 * 12
    assert m["ink"] == 36 + 24 + 5
    # The texture tiled at one px per texel, at every tone: no blob, no bar, tone exact.
    for intensity in np.linspace(0.02, 0.98, 7):
        reach = intensity - 0.5 / 255
        dark = np.tile(texture.grey / 255.0 >= reach, (6, 6))
        img = np.repeat(np.where(dark, 0, 255).astype(np.uint8)[..., None], 3, axis=-1)
        att = {"mask": np.ones(dark.shape, bool),
               "intensity": np.full(dark.shape, intensity, np.float32)}
        m = hit_rules.measure(img, att, texture, 1)
        assert m["blob_ink"] == 0 and m["bar_ink"] == 0
        assert m["tone_error"] < 1e-12 and m["local_tone_error"] < 1e-12


def test_hit_rules_bench_runs_from_the_cli_and_clamp_draws_the_artefacts(tmp_path):
    from pystipple.cli import main

    code = main(["bench", "hit-rules", "--quick", "--size", "128", "--out", str(tmp_path),
                 "--rules", "clamp", "wrap"])
    assert code == 0
    results = json.loads((tmp_path / "hit_rules.json").read_text())
    s = results["summary"]
    assert results["default_rule"] == "wrap" and set(s) == {"clamp", "wrap"}
    assert len(results["renders"]) == 3 * 3 * 2  # meshes x T_s x rules, one view
    assert s["wrap"]["blob_share"] <= 0.005 and s["wrap"]["bar_share"] <= 0.01
    assert s["clamp"]["blob_share"] + s["clamp"]["bar_share"] > 0.01
    assert s["clamp"]["tone_error"] > s["wrap"]["tone_error"]
    assert (tmp_path / "hit_rules.png").stat().st_size > 0


def test_time_to_picture_peers_and_report_on_a_tiny_phantom(tmp_path):
    pytest.importorskip("vtkmodules")
    from bench import peer_surfaces, time_to_picture
    from pystipple.volumes.body_phantom import write_body_phantom

    seg = tmp_path / "b.nii.gz"
    write_body_phantom(seg, spacing=20.0)
    faces = {m: f(seg) for m, f in peer_surfaces.METHODS.items()}
    assert faces["flying-edges"] == faces["ts-preview"] > 1000  # both marching cubes
    assert faces["surface-nets"] > 1000
    row = {"peak_pss_mb": 100.0, "peak_rss_mb": 90.0}
    rows = [{"step": "scene init", "wall_s": 1.0, **row},
            {"step": "render cold", "wall_s": 8.0, "faces": 10, **row,
             "stages": {"read": 0.5, "extract": 3.0, "prepare": 2.0, "wall": 4.0, "draw": 1.0}},
            {"step": "render warm", "wall_s": 2.0, "faces": 10, **row,
             "stages": {"cache": 0.2, "wall": 0.2, "draw": 0.9}},
            {"step": "render cold (before)", "wall_s": 20.0, "faces": 10, "same_picture": True,
             "stages": {"wall": 9.0, "draw": 8.0}, "peak_pss_mb": 2000.0, "peak_rss_mb": 1.0},
            {"step": "render warm (before)", "wall_s": 5.0, "faces": 10, **row},
            {"step": "surface-nets", "wall_s": 2.5, "faces": 9, "inside_s": 1.0, **row},
            {"step": "frame time", "wall_s": 3.0, "first_frame_ms": 500.0, "frame_ms": 90.0,
             **row}]
    summary = time_to_picture.summarise("tiny", rows)
    assert summary["cold_vs_surface_nets"] == 3.2 and summary["warm_vs_surface_nets"] == 0.8
    assert summary["stages_vs_surface_nets"] == {"read": 0.2, "extract": 1.2, "prepare": 0.8,
                                                 "draw": 0.4}
    # the older tree's renders: compared, not counted in this tree's peak
    assert summary["peak_mb"] == 100.0
    assert summary["before"] == {"cold_s": 20.0, "warm_s": 5.0, "cold_speedup": 2.5,
                                 "warm_speedup": 2.5, "same_picture": True,
                                 "cold_vs_surface_nets": 8.0,
                                 "stages_vs_surface_nets": {"draw": 3.2}}
    assert summary["goals_met"] == {"cold_vs_surface_nets": False, "warm_vs_surface_nets": True,
                                    "peak_mb": True}
    result = {"command": "x", "note": "test", "cases": {"tiny": rows}, "summary": [summary],
              "machine": {"cpu": "cpu", "cores": 2, "load_before": "0", "load_after": "0"}}
    time_to_picture.write_results(tmp_path, result)
    assert json.loads((tmp_path / "time_to_picture.json").read_text())["summary"] == [summary]
    text = (tmp_path / "time_to_picture.md").read_text()
    assert "| render cold | 8.00 |  |" in text and "cold_vs_surface_nets 3.2 (goal <= 2: missed)" in text
    assert "| extract | 3.00 | 1.20 |" in text
    assert "pixels identical to the cold render's above" in text and "2.5 x" in text
    from PIL import Image

    assert Image.open(tmp_path / "time_to_picture.png").size[0] > 500


def test_time_to_picture_takes_the_median_of_paired_turns():
    from bench import time_to_picture

    row = {"peak_pss_mb": 1.0, "peak_rss_mb": 1.0}
    rows = []
    # a loaded second turn slows both: the ratio of each turn is what counts
    for turn, (cold, nets) in enumerate([(6.0, 2.0), (30.0, 10.0), (8.0, 2.0)]):
        rows += [{"step": "render cold", "wall_s": cold, "run": turn, "cpu_s": cold, **row,
                  "stages": {"extract": cold / 2, "wall": cold}},
                 {"step": "surface-nets", "wall_s": nets, "run": turn, "cpu_s": nets, **row}]
    summary = time_to_picture.summarise("turns", rows)
    assert summary["cold_vs_surface_nets"] == 3.0
    assert summary["cold_vs_surface_nets_runs"] == [3.0, 3.0, 4.0]
    medians = {r["step"]: r for r in time_to_picture.median_rows(rows)}
    assert medians["render cold"]["wall_s"] == 8.0 and medians["render cold"]["runs"] == 3
    assert medians["render cold"]["stages"]["extract"] == 4.0


def test_cold_build_stages_beside_surface_nets_on_a_tiny_phantom(tmp_path):
    pytest.importorskip("vtkmodules")
    from bench import cold_build

    case = cold_build.run_case("phantom", tmp_path, runs=1, spacing=20.0)
    med = case["median"]
    assert set(med["stages"]) == set(cold_build.STAGES) and med["stages"]["extract"] > 0
    # the stages are part of the whole build's CPU time
    assert sum(med["stages"].values()) <= med["pystipple_cpu_s"] * 1.05
    assert case["surface_nets_faces"] > 1000 and med["surface_nets_cpu_s"] > 0
    rows = case["structures"]
    assert rows and all(r["nets_faces"] > 0 for r in rows)
    # surface nets' own smoothing keeps it within a couple of voxels of today's surfaces
    assert 0.0 < min(r["hausdorff_voxels"] for r in rows) and \
        max(r["hausdorff_voxels"] for r in rows) < 3.0
    result = {"command": "x", "cpu": "cpu", "cores": 2, "note": "test", "runs": 1,
              "distance_spacing": 0.5,
              "cases": [case], "load": "0"}
    cold_build.write(tmp_path / "out", result)
    text = (tmp_path / "out" / "cold_build.md").read_text()
    assert "| **whole build** |" in text and "surface nets, all labels, smoothed" in text
