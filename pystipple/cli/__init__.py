"""The ``pystipple`` command: one module per sub-command, each with ``register``."""

import argparse
import importlib
import os
import sys

# llvmpipe's threads need the cores: OpenBLAS's own threads, started by NumPy products
# on big arrays, spin against them and slow whole frames (Kidney's row of Table 1 ran
# 13 % faster with one).  Set before NumPy loads; a caller's own setting wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ..errors import PystippleError  # noqa: E402
from ..files import signals  # noqa: E402

COMMANDS = ("render", "texture", "animate", "batch", "scene", "view", "examples", "bench")


def build_parser():
    parser = argparse.ArgumentParser(
        prog="pystipple",
        description="Stipple medical surfaces offscreen with multi-cube texture mapping "
                    "(no GPU or display needed).")
    from .. import __version__  # start-up: the command line loads this only for its command

    parser.add_argument("--version", action="version", version=f"pystipple {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv=None):
    words = list(sys.argv[1:] if argv is None else argv)
    if words[:1] == ["batch"] and not {w.split("=")[0] for w in words} & {
            "--scheduler", "-h", "--help"}:
        # start-up: the command line loads this only for its command
        from ..batch.local_pool import start_fork_server

        start_fork_server()  # local workers to come: their imports overlap this start-up
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = words  # for the outputs' metadata
    prog = f"pystipple {args.command}"
    try:
        # SIGTERM and SIGHUP unwind as Ctrl-C does: no partial output, workers stopped
        with signals.stop_on_signals(prog):
            return args.run(args) or 0
    except PystippleError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:  # Ctrl-C, or signals.Stopped
        print(f"{prog}: {signals.stop_message(exc)}", file=sys.stderr)
        return signals.exit_status(exc)
    except BrokenPipeError:  # whoever read stdout has gone (``--json | head``): say no more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a command killed by it


if __name__ == "__main__":
    sys.exit(main())
