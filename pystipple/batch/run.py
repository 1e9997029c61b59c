"""Run cases on a pool, write each output as it arrives, and keep a summary.

An output that exists already is skipped (unless ``force``), so a rerun
picks up where an interrupted batch stopped.  Outputs and the summary
(``batch.json``, ``batch.csv``) are written atomically by this process.
"""

import csv
import json
import os
import time
from pathlib import Path

from ..errors import InputError
from ..files.atomic import atomic_output
from .tasks import render_case

SUMMARY_FIELDS = ("input", "output", "status", "message", "seconds", "worker")


def check_out_dir(out_dir):
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", out, "--out")
    if not out.parent.is_dir():
        raise InputError(f"folder {str(out.parent)!r} does not exist", out, "--out")
    out.mkdir(exist_ok=True)
    return out


def run_batch(cases, out_dir, pool, force=False, progress=True, task=render_case):
    """Render ``cases`` into ``out_dir`` on ``pool``; returns the summary rows (one per case).

    ``task(input, options)`` runs in a worker and returns a result dict
    (``tasks.render_case``; tests pass one that misbehaves).
    """
    out = check_out_dir(out_dir)
    rows = [{"input": c.input, "output": str(out / c.output), "status": "not run",
             "message": "", "seconds": 0.0, "worker": ""} for c in cases]
    todo = []
    for k, case in enumerate(cases):
        if not force and (out / case.output).is_file():
            rows[k].update(status="skipped", message="output exists (--force redoes it)")
        else:
            todo.append(k)
    bar = None
    if progress:
        from ..files.progress import progress_bar

        bar = progress_bar(total=len(cases), initial=len(cases) - len(todo), desc="cases",
                           unit="case", leave=True)
    failed = 0
    try:
        tasks = [(cases[k].input, cases[k].options) for k in todo]
        for index, result in pool.run(task, tasks):
            row = rows[todo[index]]
            if result["status"] == "done":
                _write_bytes(row["output"], result["png"])
            else:
                failed += 1
            row.update(status=result["status"], message=result.get("message", ""),
                       seconds=round(result.get("seconds", 0.0), 3),
                       worker=result.get("worker", ""))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(failed=failed)
    finally:
        if bar is not None:
            bar.close()
        write_summary(out, rows)
    return rows


def _write_bytes(path, data):
    with atomic_output(path) as tmp:
        Path(tmp).write_bytes(data)


def write_summary(out, rows):
    with atomic_output(Path(out) / "batch.json") as tmp:
        Path(tmp).write_text(json.dumps({"written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                                         "cases": rows}, indent=1) + "\n", encoding="utf-8")
    with atomic_output(Path(out) / "batch.csv") as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=SUMMARY_FIELDS)
            writer.writeheader()
            writer.writerows(rows)


def check_budget(cases, out_dir, yes=False):
    """Refuse a case larger than one window, and (unless ``yes``) a batch whose largest case
    is estimated at over a minute or whose images need more than the free space; returns
    the line to print when ``yes`` lets such a batch start (output.budget)."""
    from ..output import budget

    for case in cases:
        budget.check_case_size(case.output, *case.options.size)
    return budget.guard_batch([case.options.size for case in cases], out_dir, yes=yes)


def make_pool(workers=None, scheduler=None):
    """A DaskPool for ``scheduler`` (an address), else a LocalPool of ``workers`` processes."""
    if scheduler:
        from .dask_pool import DaskPool

        return DaskPool(scheduler)
    from ..machine import usable_cores
    from .local_pool import LocalPool

    return LocalPool(workers or usable_cores())
