"""One-line notes on stderr: what a reader chose or skipped (not errors).

A scene reads a volume once for its labels and once to build, so each note is
said once per process.
"""

import sys

_SAID: set = set()


def note(text: str) -> None:
    """Print ``pystipple: note: text`` on stderr, unless this process said it already."""
    if text not in _SAID:
        _SAID.add(text)
        print(f"pystipple: note: {text}", file=sys.stderr)
