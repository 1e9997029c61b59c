"""``pystipple bench``: the benchmarks of the source tree's ``bench/`` folder.

``pystipple bench table1 ...`` runs the paper's Table 1 beside the peers and
``pystipple bench error-vs-time ...`` the error study, ``pystipple bench
hit-rules ...`` the hit rules' artefacts; the options are those of
``python -m bench.table1`` / ``bench.error_vs_time`` / ``bench.hit_rules``.
"""

import importlib
import sys
from pathlib import Path

BENCHMARKS = {"table1": "bench.table1", "error-vs-time": "bench.error_vs_time",
              "hit-rules": "bench.hit_rules"}


def _load(module):
    from ..errors import InputError

    root = Path(__file__).resolve().parents[2]
    if (root / "bench" / "__init__.py").is_file() and str(root) not in sys.path:
        sys.path.insert(0, str(root))  # the benchmarks ship with the source tree only
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise InputError(f"the benchmarks are not available ({exc}); run from a source checkout",
                         "bench") from None


def register(sub):
    p = sub.add_parser("bench", help="benchmarks: the paper's Table 1, error against run time, "
                                     "hit rules",
                       description="Run the benchmarks of the source tree's bench/ folder: the "
                                   "paper's Table 1 beside the peers, the error study, or the "
                                   "hit rules' bars, blobs and tone error.")
    which = p.add_subparsers(dest="benchmark", metavar="BENCHMARK", required=True)
    for name, module in BENCHMARKS.items():
        q = which.add_parser(name, help=f"see python -m {module} --help")
        q.set_defaults(run=run, bench_module=module)
        # Parsers are built lazily in run(): importing bench here would slow every command.
        q.add_argument("options", nargs="*", help="options of the benchmark (after --)")
    return p


def run(args):
    module = _load(args.bench_module)
    module.run(module.build_parser().parse_args(args.options))
    return 0
