"""The ``pystipple`` command: one module per sub-command, each with ``register``."""

import argparse
import os
import sys

# llvmpipe's threads need the cores: OpenBLAS's own threads, started by NumPy products
# on big arrays, spin against them and slow whole frames (Kidney's row of Table 1 ran
# 13 % faster with one).  Set before NumPy loads; a caller's own setting wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ..errors import PystippleError  # noqa: E402

COMMANDS = ("render", "texture", "animate", "batch", "scene", "view", "bench")


def build_parser():
    parser = argparse.ArgumentParser(
        prog="pystipple",
        description="Stipple medical surfaces offscreen with multi-cube texture mapping "
                    "(no GPU or display needed).")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    import importlib

    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the outputs' metadata
    try:
        return args.run(args) or 0
    except PystippleError as exc:
        print(f"pystipple {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"pystipple {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
