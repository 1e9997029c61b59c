"""Run ``pystipple`` in a child that pauses while one output is half written, for signal tests.

    python tests/signal_child.py NAME READY HOW pystipple-arguments...

The output whose final name is NAME (a file, or a folder of frames) pauses once
its content is in the temporary file, before the rename: READY then holds the
temporary path and the test sends its signal.  HOW is ``sleep`` (Python's own
wait, which a signal handler interrupts) or ``c-call`` (a long C call that
releases the GIL but never checks for signals, as a big GL draw or NumPy pass
does: only the watchdog of ``files.signals`` can stop it).  The child's signal
dispositions are set here, not inherited: a test suite started with SIGINT
ignored (``nohup``) still sees a child that Ctrl-C stops.
"""

import hashlib
import signal
import sys
import time
from contextlib import contextmanager
from pathlib import Path


def stall(how):
    if how == "sleep":
        time.sleep(120)
    else:  # about a minute of PBKDF2 in OpenSSL, GIL released, no signal checks
        hashlib.pbkdf2_hmac("sha256", b"pystipple", b"salt", 60_000_000)


def pausing(original, name, ready, how):
    @contextmanager
    def wrapper(path):
        with original(path) as tmp:
            yield tmp
            if Path(path).name == name and not Path(ready).exists():
                Path(ready).write_text(str(Path(tmp).resolve()))
                stall(how)
    return wrapper


def main():
    name, ready, how, *argv = sys.argv[1:]
    signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever the parent ignored
    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)
    from pystipple.files import atomic

    # Before any writer imports them by name.
    atomic.atomic_output = pausing(atomic.atomic_output, name, ready, how)
    atomic.atomic_folder = pausing(atomic.atomic_folder, name, ready, how)
    from pystipple.cli import main as cli_main

    sys.exit(cli_main(argv))


if __name__ == "__main__":
    main()
