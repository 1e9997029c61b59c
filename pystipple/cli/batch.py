"""``pystipple batch``: render many meshes and scenes, over worker processes or a Dask cluster."""

import argparse
import json
import sys

from ..batch.cases import COLUMNS
from . import arguments
from .input_options import add_input_options, render_options

DESCRIPTION = f"""\
Render every INPUT (mesh files, scene files, segmentations: what 'pystipple render' takes)
to DIR/NAME.png, or every row of a --manifest (CSV with a header row, or TOML with [[case]]
tables; columns: {', '.join(COLUMNS)}; size is PX or WxH, view is AZ,EL degrees, lines and
tone as the options below; relative inputs are relative to the manifest). The render
options below are the defaults of every case.

Cases run on --workers local processes (default: one per CPU), each keeping one offscreen
context for all its cases, or on the Dask cluster at --scheduler (inputs must be on a file
system the workers share, at the same path; images come back to this process, which writes
them). Each image equals `pystipple render` of that case alone, byte for byte.

A case that fails is reported and the others go on; DIR/batch.json and DIR/batch.csv list
every case (input, output, status, message, seconds, worker). Outputs already in DIR are
skipped, so a rerun resumes an interrupted batch; --force redoes them. A case whose worker
process dies is retried once. Exit status: 0 when every case is done or skipped, 1 when any
failed, 2 on bad arguments, 130 when interrupted (143 on SIGTERM, 129 on SIGHUP)."""


def register(sub):
    p = sub.add_parser("batch", help="render many meshes or scenes, in parallel or on a cluster",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="*", metavar="INPUT", help="mesh or scene files")
    p.add_argument("--manifest", metavar="FILE", help="CSV or TOML list of cases with options")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the images (made if "
                                                                "missing) and the summary")
    p.add_argument("--workers", type=arguments.positive_int, metavar="N",
                   help="local worker processes (default: one per CPU)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the Dask cluster at tcp://HOST:PORT (or tls://; TLS settings "
                        "from Dask's configuration); needs pip install 'pystipple[cluster]'")
    p.add_argument("--force", action="store_true", help="redo cases whose output exists")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    add_input_options(p, default_size=512, positional=False)
    p.add_argument("--zoom", type=arguments.positive_float, default=1.0, metavar="F",
                   help="magnify by F after fitting the object in view")
    arguments.add_yes(p)
    p.set_defaults(run=run)
    return p


def run(args):
    # start-up: the command line loads this only for its command
    from ..batch.cases import cases_from_inputs, check_unique_outputs, read_manifest
    from ..batch.run import check_budget, make_pool, run_batch
    from ..errors import InputError

    if args.workers and args.scheduler:
        raise InputError("give --workers (local processes) or --scheduler (a Dask cluster), "
                         "not both", "--workers")
    if not args.inputs and not args.manifest:
        raise InputError("give INPUT files or a --manifest", "batch")
    options = render_options(args)
    cases = cases_from_inputs(args.inputs, options)
    if args.manifest:
        cases += read_manifest(args.manifest, options)
    check_unique_outputs(cases)
    note = check_budget(cases, args.out, yes=args.yes)
    if note:
        print(f"pystipple batch: {note}", file=sys.stderr)
    with make_pool(args.workers, args.scheduler) as pool:
        if not args.no_progress:
            print(f"{len(cases)} cases on {pool.describe()}", file=sys.stderr)
        rows = run_batch(cases, args.out, pool, force=args.force, progress=not args.no_progress)
    failed = [r for r in rows if r["status"] == "failed"]
    if args.json:
        print(json.dumps({"cases": rows, "failed": len(failed)}))
    for row in failed:
        message = row["message"]
        print(f"failed: {message if row['input'] in message else row['input'] + ': ' + message}",
              file=sys.stderr)
    counts = {s: sum(r["status"] == s for r in rows) for s in ("done", "skipped", "failed")}
    print(f"{args.out}: {counts['done']} done, {counts['skipped']} skipped, "
          f"{counts['failed']} failed (summary in batch.json, batch.csv)", file=sys.stderr)
    return 1 if failed else 0
