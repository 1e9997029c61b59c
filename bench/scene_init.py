"""How long ``pystipple scene init`` takes on large segmentations, a fresh process each run.

    python -m bench.scene_init [--out bench/results] [--runs 3] [--torso-spacing 1.5]

Cases (generated, ``bench/segmentation_cases.py``):

* ``atlas``: the 116-label brain atlas upsampled by nearest neighbour to 0.375 x 0.5 x
  0.375 mm, 400 x 381 x 348 = 53 M voxels (one uint8 ``.nii.gz`` and its ``atlas.txt``),
  the size the issue measured a 116-label atlas at;
* ``torso``: the TotalSegmentator-like torso, 106 masks at 1.5 mm (240 x 173 x 333 =
  13.8 M voxels each, one ``.nii.gz`` per structure).

Each run is ``python -m pystipple scene init CASE -o scene.toml --force`` in a new
process (imports and reading the files included), timed by wall clock; the median of
``--runs`` is reported, with the starter's own passes over the volume (the label census,
one focus structure's box and sight lines) timed in-process.  Writes
``scene_init.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .segmentation_cases import brain_canvas, write_torso_masks
from .timing import cpu_model

ROOT = Path(__file__).resolve().parents[1]


def write_big_atlas(folder):
    import nibabel

    cv = brain_canvas(1.5)
    data = np.repeat(np.repeat(np.repeat(cv.data, 4, 0), 3, 1), 4, 2)
    affine = cv.affine_ras()
    affine[:3, :3] = affine[:3, :3] @ np.diag([0.25, 1 / 3, 0.25])
    path = folder / "atlas.nii.gz"
    nibabel.save(nibabel.Nifti1Image(data, affine), str(path))
    (folder / "atlas.txt").write_text("".join(f"{i} {n}\n" for i, n in enumerate(cv.names, 1)))
    return path, data.shape


def timed_runs(segmentation, scene, runs):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    seconds = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pystipple", "scene", "init", str(segmentation),
                        "-o", str(scene), "--force"], check=True, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        seconds.append(time.perf_counter() - start)
    return seconds


def passes(segmentation):
    """Seconds of reading the volume and of the starter's passes over it, in this process."""
    from pystipple.render.camera import VIEWS
    from pystipple.volumes.data_sets import resolve_source
    from pystipple.volumes.label_census import label_bounds, label_census, labels_in_front

    source = resolve_source(str(segmentation), ".", str(segmentation))
    start = time.perf_counter()
    volume = source.load()
    np.asarray(volume.data).max()                       # a lazy reader reads here
    out = {"read_s": time.perf_counter() - start}
    start = time.perf_counter()
    census = label_census(volume)
    out["census_s"] = time.perf_counter() - start
    start = time.perf_counter()
    box = label_bounds(volume, [census.present[0]])     # as for one focus structure
    labels_in_front(volume, box, VIEWS["anterior"][0])
    out["one_focus_s"] = time.perf_counter() - start
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(ROOT / "bench" / "results"))
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--torso-spacing", type=float, default=1.5)
    args = parser.parse_args(argv)
    results = {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
               "load_average_before": os.getloadavg(), "cases": {}}
    with tempfile.TemporaryDirectory(prefix="pystipple-bench-") as tmp:
        folder = Path(tmp)
        atlas, shape = write_big_atlas(folder)
        torso = write_torso_masks(folder / "torso", spacing=args.torso_spacing)
        for name, path, extra in (("atlas", atlas, {"shape": list(shape), "labels": 116}),
                                  ("torso", torso, {"masks": len(list(torso.iterdir())),
                                                    "spacing_mm": args.torso_spacing})):
            seconds = timed_runs(path, folder / f"{name}.toml", args.runs)
            text = (folder / f"{name}.toml").read_text()
            results["cases"][name] = {**extra, "runs_s": seconds,
                                      "median_s": statistics.median(seconds),
                                      "structures": text.count("[[structure]]"),
                                      "in_process": passes(path)}
            print(f"{name}: scene init {statistics.median(seconds):.2f} s (median of "
                  f"{args.runs}), {results['cases'][name]['structures']} structures",
                  file=sys.stderr)
    results["load_average_after"] = os.getloadavg()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scene_init.json").write_text(json.dumps(results, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
