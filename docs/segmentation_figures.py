"""Render the first-picture figures of docs/segmentations.md: what ``pystipple scene init``
writes for a segmentation, rendered as written.  Run from the repository root:

    python docs/segmentation_figures.py

The data are generated (``bench/segmentation_cases.py``, the neck phantom) into a
temporary folder: a TotalSegmentator-like folder of 106 masks, the neck phantom as a
NIfTI label map with an ITK-SNAP label file, and a 116-label brain atlas with an
``id name`` table beside it.  Each is turned into a scene by ``scene init`` and rendered
by ``render``, as a user would; the atlas also from the patient's left (``--azimuth 90``).
"""

import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.segmentation_cases import write_brain_atlas, write_torso_masks  # noqa: E402
from pystipple.cli import main  # noqa: E402

DOCS = ROOT / "docs"


def command(*args):
    start = time.perf_counter()
    code = main([str(a) for a in args])
    if code:
        raise SystemExit(f"pystipple {' '.join(map(str, args))} failed")
    return time.perf_counter() - start


def first_picture(segmentation, folder, size, *extra, labels=None):
    """``scene init`` then ``render``; returns the image and the seconds each took."""
    scene = folder / (Path(segmentation).name.split(".")[0] + ".toml")
    init = command("scene", "init", segmentation, "-o", scene, "--force",
                   *(("--labels", labels) if labels else ()))
    images, times = [], []
    for k, view in enumerate(extra or ((),)):
        png = folder / f"{scene.stem}-{k}.png"
        times.append(command("render", scene, "-o", png, "--size", size, "--no-progress",
                             *view))
        images.append(np.asarray(Image.open(png).convert("RGB")))
    return images, init, times


def neck_label_map(folder):
    from pystipple.volumes.neck_phantom import STRUCTURES, neck_phantom
    from pystipple.volumes.readers import write_nifti

    path = write_nifti(neck_phantom(), folder / "neck.nii.gz")
    rows = []
    for s in STRUCTURES:  # an ITK-SNAP label file: the phantom's own colours
        r, g, b = (int(round(255 * c)) for c in s.color)
        rows.append(f'{s.label} {r} {g} {b} 1 1 1 "{s.name}"\n')
    (folder / "neck.txt").write_text("".join(rows), encoding="utf-8")
    return path


def main_figures():
    cpu = platform.processor() or platform.machine()
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in
                   Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    with tempfile.TemporaryDirectory(prefix="pystipple-figures-") as tmp:
        folder = Path(tmp)
        torso = write_torso_masks(folder / "segmentations")
        (image,), init, (render,) = first_picture(torso, folder, 640)
        Image.fromarray(image).save(DOCS / "segmentation_torso.png", optimize=True)
        print(f"torso: scene init {init:.1f} s, render {render:.1f} s")

        neck = neck_label_map(folder)
        (image,), init, (render,) = first_picture(neck, folder, 512)
        Image.fromarray(image).save(DOCS / "segmentation_neck.png", optimize=True)
        print(f"neck: scene init {init:.1f} s, render {render:.1f} s")

        atlas, _ = write_brain_atlas(folder / "atlas.nii.gz")
        images, init, times = first_picture(atlas, folder, 400, (), ("--azimuth", "90"))
        gap = np.full((400, 8, 3), 255, np.uint8)
        Image.fromarray(np.concatenate([images[0], gap, images[1]], axis=1)).save(
            DOCS / "segmentation_atlas.png", optimize=True)
        print(f"atlas: scene init {init:.1f} s, render {times[0]:.1f} s + {times[1]:.1f} s")
    print(f"CPU: {cpu}")


if __name__ == "__main__":
    main_figures()
