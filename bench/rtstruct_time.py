"""RT structure set against its NIfTI twin: file to picture, cold (issue 31, goal <= 2 x).

A TotalSegmentator-size study: the body phantom's 117 classes cut to ``--slices`` axial
slices of ``--side`` x ``--side`` pixels at ``--spacing`` mm (default 0.8 mm, 500 slices,
512 px), with an EXTERNAL body outline.  The CT series is written by pydicom, the
structure set on it by rt-utils, and the same labels as a NIfTI label map by nibabel.
Each is rendered by ``pystipple render`` in a fresh process with an empty surface cache
(``--repeats`` times, interleaved); the stages come from ``--json``.

``python -m bench.rtstruct_time --out bench/results [--spacing 0.8 --slices 500 --side 512]``
writes ``rtstruct_time.json`` and ``.md`` there; the data go to a temporary folder
(``--keep DIR`` keeps them).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.timing import machine
from pystipple.volumes.body_phantom import COLORS, LABELS, body_phantom, label_table_xml
from pystipple.volumes.readers import write_nifti
from pystipple.volumes.volume import Volume

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from dicom_helpers import write_ct, write_rtstruct  # noqa: E402 (the tests' DICOM writers)

TORSO_MM = 600.0  # the slab's centre height: 400 mm there hold 95 of the phantom's classes
NODES = 5         # lymph nodes added in the fat between organs: 100+ ROIs with the body
NODE_MM = 4.0     # their radius (at least 3 voxels: smoothing keeps their volume)


def study(spacing, slices, side):
    """The phantom's slab: (labels uint8 [column, row, slice], LPS origin, names present)."""
    whole = body_phantom(spacing)
    data = whole.data
    centre = np.rint((np.asarray([0.0, 0.0, TORSO_MM]) - whole.origin) / spacing).astype(int)
    lo = np.maximum(centre - np.array([side // 2, side // 2, slices // 2]), 0)
    hi = np.minimum(lo + np.array([side, side, slices]), data.shape)
    labels = np.ascontiguousarray(data[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]])
    origin = whole.origin + lo * spacing
    present = [int(v) for v in np.unique(labels) if v]
    names = {v: LABELS[v] for v in present}
    _add_nodes(labels, spacing, names)
    return labels, origin, names


def _add_nodes(labels, spacing, names):
    """Small balls (lymph nodes) where no class lies, inside the labelled region."""
    rng = np.random.default_rng(31)
    radius = max(int(np.ceil(NODE_MM / spacing)), 3)
    g = np.arange(-radius, radius + 1)
    ball = (g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2) <= radius ** 2
    filled = np.argwhere(labels[::8, ::8, ::8] > 0) * 8  # candidate centres near organs
    value = max(LABELS) + 2
    for candidate in rng.permutation(len(filled)):
        c = filled[candidate] + rng.integers(-12, 13, 3)
        lo, hi = c - radius, c + radius + 1
        if np.any(lo < 0) or np.any(hi > labels.shape):
            continue
        box = labels[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
        if np.any(box[ball]):
            continue
        box[ball] = value
        names[value] = f"lymph_node_{value - max(LABELS) - 1}"
        value += 1
        if len(names) and value - max(LABELS) - 2 == NODES:
            break


def body_outline(labels):
    """An elliptic cylinder around every labelled voxel: the EXTERNAL contour."""
    cols, rows = np.nonzero(labels.any(axis=2))
    c0, c1, r0, r1 = cols.min(), cols.max(), rows.min(), rows.max()
    cc, rr = np.meshgrid(np.arange(labels.shape[0]), np.arange(labels.shape[1]), indexing="ij")
    inside = (((cc - (c0 + c1) / 2) / ((c1 - c0) / 2 + 4)) ** 2
              + ((rr - (r0 + r1) / 2) / ((r1 - r0) / 2 + 4)) ** 2) <= 1
    return np.repeat(inside[:, :, None], labels.shape[2], axis=2)


class _Masks:
    """name -> mask, made one at a time as rt-utils takes them (all at once would hold
    every ROI's full-size mask: 15 GB at the default size)."""

    def __init__(self, labels, names, body):
        self.labels, self.names, self.body = labels, names, body

    def __len__(self):
        return len(self.names) + bool(self.body.any())

    def items(self):
        for value, name in self.names.items():
            yield name, self.labels == value
        if self.body.any():
            yield "body", self.body


def write_study(folder, spacing, slices, side, with_body=True):
    labels, origin, names = study(spacing, slices, side)
    body = body_outline(labels)
    if not with_body:  # a label map's body cannot overlap the organs: a cavity-riddled shell
        body[:] = False
    hu = np.where(labels > 0, 40.0, np.where(body, 0.0, -1000.0)).astype(np.float32)
    body_id = max(LABELS) + 1 if with_body else None
    ct = folder / "dicom"
    t0 = time.perf_counter()
    write_ct(ct, hu, origin, spacing=(spacing, spacing), slice_step=spacing)
    t1 = time.perf_counter()
    masks = _Masks(labels, names, body)
    # the twin's table colours (its grey where the table has none): the same picture
    colors = {name: [round(255 * c) for c in COLORS.get(value, (0.8, 0.8, 0.8))]
              for value, name in names.items()}
    colors["body"] = [204, 204, 204]
    write_rtstruct(ct, ct / "RS.dcm", masks, colors, types={"body": "EXTERNAL"})
    t2 = time.perf_counter()
    twin = labels.astype(np.uint8)
    table = dict(names)
    if with_body:  # the body in the twin too: the same structures
        twin[body & (labels == 0)] = body_id
        table[body_id] = "body"
    write_nifti(Volume(twin, spacing=(spacing,) * 3, origin=origin, name="twin"),
                folder / "twin.nii.gz", extensions=[(0, label_table_xml(table))])
    return {"shape": list(labels.shape), "rois": len(masks), "body": bool(with_body),
            "write_ct_s": t1 - t0, "write_rtstruct_s": t2 - t1, "rtstruct_mb": (ct / "RS.dcm").stat().st_size / 1e6}


def render_cold(source, out, size):
    """Wall seconds of one ``pystipple render`` in a new process with an empty cache."""
    cache = tempfile.mkdtemp(prefix="pystipple-cold-")
    env = dict(os.environ, PYSTIPPLE_CACHE=cache)
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(source), "-o",
                          str(out), "--size", str(size), "--no-progress", "--json"],
                         capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    shutil.rmtree(cache, ignore_errors=True)
    if run.returncode:
        raise SystemExit(f"render {source} failed: {run.stderr.strip()[-400:]}")
    report = json.loads(run.stdout)
    return {"wall_s": wall, "stages": report.get("stages", {}),
            "structures": len(report.get("actors", report.get("structures", [])) or [])}


def markdown(result):
    r = result
    lines = [f"# RTSTRUCT vs NIfTI twin, file to picture, cold ({r['date']})", "",
             f"{r['study'].get('rois')} ROIs on {r['study'].get('shape')} voxels at "
             f"{r['spacing']} mm; "
             f"{r['machine'].get('cpu', '')}; a shared, loaded machine.", "",
             "| input | runs (s) | median (s) |", "|---|---|---|"]
    for kind in ("rtstruct", "nifti"):
        runs = r["runs"][kind]
        lines.append(f"| {kind} | {', '.join(f'{x:.1f}' for x in runs)} | "
                     f"{np.median(runs):.1f} |")
    lines += ["", f"ratio RTSTRUCT / NIfTI: **{r['ratio']:.2f}** (goal <= 2)"]
    return "\n".join(lines) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", type=Path, required=True, help="folder for the results")
    p.add_argument("--spacing", type=float, default=0.8, help="mm (default 0.8)")
    p.add_argument("--slices", type=int, default=500, help="axial slices (default 500)")
    p.add_argument("--side", type=int, default=512, help="in-plane pixels (default 512)")
    p.add_argument("--size", type=int, default=512, help="picture side (default 512)")
    p.add_argument("--repeats", type=int, default=2, help="cold renders of each (default 2)")
    p.add_argument("--keep", type=Path, help="keep the written study in this folder")
    p.add_argument("--reuse", action="store_true",
                   help="with --keep: render the study written there by an earlier run")
    p.add_argument("--no-body", action="store_true",
                   help="no EXTERNAL: the twin's body label (the body less the organs, as a "
                        "label map must store it) is no structure to build then")
    args = p.parse_args(argv)
    folder = args.keep or Path(tempfile.mkdtemp(prefix="rtstruct-bench-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        if args.reuse and args.keep is not None and (folder / "twin.nii.gz").is_file():
            written = {"reused": str(folder), "rois": None}
        else:
            written = write_study(folder, args.spacing, args.slices, args.side, not args.no_body)
        print(f"wrote {written}", file=sys.stderr)
        runs, stages = {"rtstruct": [], "nifti": []}, {"rtstruct": [], "nifti": []}
        for _ in range(args.repeats):  # interleaved: the machine's load hits both alike
            for kind, source in (("rtstruct", folder / "dicom" / "RS.dcm"),
                                 ("nifti", folder / "twin.nii.gz")):
                done = render_cold(source, folder / f"{kind}.png", args.size)
                runs[kind].append(done["wall_s"])
                stages[kind].append(done["stages"])
                print(f"{kind}: {done['wall_s']:.1f} s", file=sys.stderr)
        result = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                  "spacing": args.spacing, "study": written, "runs": runs, "stages": stages,
                  "ratio": float(np.median(runs["rtstruct"]) / np.median(runs["nifti"])),
                  "machine": machine(), "note": "taken on a shared, loaded machine"}
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "rtstruct_time.json").write_text(json.dumps(result, indent=1))
        (args.out / "rtstruct_time.md").write_text(markdown(result))
        print(markdown(result))
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
