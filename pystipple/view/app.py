"""``pystipple view`` as a library call: open the input, start the engine, serve until told to stop."""

from __future__ import annotations

import asyncio
import logging
import signal
import sys
import threading
import webbrowser
from pathlib import Path

from ..errors import InputError
from ..extras import require

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def resolve_save_path(input_path, save=None) -> Path:
    """Where ``save`` writes: ``--save`` (which must not exist yet), or NAME-view.toml
    beside the input (the next free name when it exists)."""
    from .saving import check_save_path, default_save_path

    if save is None:
        return default_save_path(input_path)
    path = check_save_path(save)
    if path.exists():
        raise InputError("exists; the viewer never overwrites a file: remove it or name another",
                         path, "--save")
    return path


def _log_to_stderr():
    log = logging.getLogger("pystipple.view")
    if not log.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("pystipple view: %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        log.propagate = False
    logging.getLogger("tornado.access").setLevel(logging.ERROR)  # its lines would show tokens
    return log


def run_viewer(input_path, width=512, height=512, host="127.0.0.1", port=0, save=None,
               open_browser=True, announce=print, platform=None, progress=True,
               lines_moving=True, lod=None, labels=None, label_style="names",
               label_size=None, server_render=False) -> int:
    """Serve the view of ``input_path`` until SIGINT or SIGTERM; ``announce(url)`` is called
    first thing once the server listens.  The page draws with WebGL where the browser has
    it (the geometry is sent once) and shows frames drawn here otherwise, or always with
    ``server_render``.  Returns the exit status (0)."""
    require("tornado", "pystipple view (the web server)")
    from .engine import ViewEngine, initial_state
    from .server import serve
    from .source import open_source

    log = _log_to_stderr()
    save_path = resolve_save_path(input_path, save)
    source = open_source(input_path, progress=progress, lod=lod)
    engine = ViewEngine(source, width, height, platform=platform, lines_moving=lines_moving,
                        labels=labels, label_style=label_style, label_size=label_size)
    engine.executor.submit(engine.open).result()
    state = initial_state(source)
    # The page's data is made on the GL thread while the server starts listening.
    browser = None if server_render else engine.executor.submit(engine.browser_data, state)
    if host not in LOOPBACK:
        log.warning("listening on %s, not only this machine: anyone who can reach it and has "
                    "the link sees the data", host)

    def ready(url):
        announce(url)
        if open_browser:
            threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()

    async def main():
        stop = asyncio.Event()
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, stop.set)
        session = await serve(engine, state, save_path, source.title, host=host, port=port,
                              ready=ready, stop=stop, browser=browser)
        log.info("stopped (%d frames drawn, %d malformed messages dropped)", engine.frames,
                 session.malformed)

    try:
        asyncio.run(main())
    finally:
        engine.shutdown()
    return 0
