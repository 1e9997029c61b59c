"""``pystipple bench``: the benchmarks of the source tree's ``bench/`` folder.

``pystipple bench table1 --out DIR --frames N`` runs the paper's Table 1
beside the peers, ``pystipple bench error-vs-time ...`` the error study and
``pystipple bench hit-rules ...`` the hit rules' bars, blobs and tone error;
each takes the options of ``python -m bench.table1`` / ``python -m
bench.error_vs_time`` / ``python -m bench.hit_rules``, listed by ``--help``.
The benchmarks ship with the source tree, not with an installed package.
"""

import argparse
import importlib
import sys
from pathlib import Path

BENCHMARKS = {"table1": ("bench.table1", "the paper's Table 1 beside the peers (fps per row)"),
              "error-vs-time": ("bench.error_vs_time", "tone and surface error against run time"),
              "batch": ("bench.batch", "batch throughput: 1 and 2 local workers, and Dask"),
              "hit-rules": ("bench.hit_rules", "bars, blobs and tone error of each hit rule"),
              "tone": ("bench.tone", "tone from shape: precompute time, accuracy, tone error")}


def _load(module):
    """The benchmark module, or None outside a source checkout."""
    root = Path(__file__).resolve().parents[2]
    if not (root / "bench" / "__init__.py").is_file():
        return None
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    return importlib.import_module(module)


def register(sub):
    p = sub.add_parser("bench", help="benchmarks: the paper's Table 1, error against run time, "
                                     "hit rules",
                       description="Run the benchmarks of the source tree's bench/ folder: the "
                                   "paper's Table 1 beside the peers, the error study, or the "
                                   "hit rules' bars, blobs and tone error.")
    which = p.add_subparsers(dest="benchmark", metavar="BENCHMARK", required=True)
    for name, (module, summary) in BENCHMARKS.items():
        loaded = _load(module)
        q = which.add_parser(name, help=summary, description=summary + ".")
        q.set_defaults(run=run, bench_module=module, bench_available=loaded is not None)
        if loaded is not None:
            loaded.build_parser(q)
        else:  # accept anything, so run() can say where the benchmarks are
            q.add_argument("options", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    return p


def run(args):
    from ..errors import InputError  # start-up: the command line loads this only for its command

    if not args.bench_available:
        raise InputError("the benchmarks ship with the source tree: run from a checkout of "
                         "pystipple", "bench")
    module = _load(args.bench_module)
    module.run(args)
    return 0
