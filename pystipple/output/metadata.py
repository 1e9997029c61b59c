"""What every output file says about itself: scene title, command line, pystipple version."""

from __future__ import annotations

import shlex
import sys

from .. import __version__


def describe(title: str = "", command: str | None = None) -> dict[str, str]:
    """The metadata dict the PNG, SVG and PDF writers record (``command`` defaults to argv)."""
    if command is None:
        command = shlex.join(["pystipple", *sys.argv[1:]])
    return {"Title": title or "", "Command": command, "Software": f"pystipple {__version__}"}
