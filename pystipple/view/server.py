"""The viewer's web server (tornado): one page, its frame stream, save and export.

Every request, the websocket included, needs the session's token (query
``token=`` or ``Authorization: token ...``): 401 without one, 403 with a
wrong one.  All clients share one view; each has at most ``MAX_IN_FLIGHT``
frames sent and not yet acknowledged (as jupyter_rfb does), and a client
that is behind gets the newest frame when it acknowledges, so a slow or
vanished client never queues work.  Scheduling runs on the event loop;
drawing, saving and exporting are jobs on the engine's GL thread.

A page that draws with WebGL (``/ws?draw=browser``) fetches the geometry
once (``/geometry``) and gets no frames: each input is answered with the
camera it leads to (``view``), and a panel change with each structure's
drawing settings too, so the server's turntable stays the one definition.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import secrets
from dataclasses import replace

from ..errors import PystippleError
from ..web.page import view_page
from . import protocol
from .protocol import ProtocolError

MAX_IN_FLIGHT = 2
STILL_DELAY_S = 0.15      # no input for this long: the still (lossless) frame
log = logging.getLogger("pystipple.view")


class Client:
    def __init__(self, handler, draws=False):
        self.handler = handler
        self.draws = draws       # the page draws with WebGL: views, never frames
        self.in_flight = set()   # ids of frames sent and not yet acknowledged
        self.pending = None      # the newest frame it could not take yet


class Session:
    """The shared view: its state, its clients and the frame schedule (event loop only)."""

    def __init__(self, engine, state, save_path, title, browser=None):
        self.engine = engine
        self.browser = browser      # a future of (page data, geometry bytes); None: frames only
        self.page = None            # the page, made once the browser data is there
        self.state = state
        self.save_path = save_path
        self.title = title
        self.clients = set()
        self.version = 0
        self.drawn = (-1, False)    # (version, still) of the newest frame drawn
        self.want_still = True
        self.rendering = False
        self.still_timer = None
        self.newest = None          # the newest Frame
        self.closing = False
        self.malformed = 0

    # -- input ---------------------------------------------------------------------
    def handle(self, client, text):
        """One message from a page; a malformed one is logged and dropped."""
        try:
            message = protocol.parse(text)
            self._apply(client, message)
        except (ProtocolError, PystippleError) as exc:
            self.malformed += 1
            log.warning("dropped a message: %s", exc)

    def _apply(self, client, m):
        if m.type == "ack":
            client.in_flight.discard(m["frame"])
            if client.pending is not None and len(client.in_flight) < MAX_IN_FLIGHT:
                frame, client.pending = client.pending, None
                self._send_frame(client, frame)
            self.schedule()
            return
        if m.type == "save":
            asyncio.ensure_future(self._save())
            return
        if m.type == "end":
            self._still_now()
            return
        if m.type == "rest":
            if m["version"] == self.version:  # the page rests on the view as it is now
                self._on_gl(self.engine.adopt_rest, self.state, m["cubes"])
            return
        state, cam = self.state, self.state.camera
        height = self.engine.height
        if m.type == "orbit":
            state = replace(state, camera=cam.orbited(m["dx"], m["dy"]))
        elif m.type == "pan":
            state = replace(state, camera=cam.panned(m["dx"], m["dy"], height))
        elif m.type == "wheel":
            state = replace(state, camera=cam.wheeled(m["delta"]))
        elif m.type == "view":
            state = replace(state, camera=cam.viewed(m["name"]))
        elif m.type == "structure":
            state = state.with_structure(m["name"], **m["changes"])
        elif m.type == "texture":
            state = replace(state, texture_screen_size=m["size"])
        self.state = replace(state, input_seq=max(m["seq"], self.state.input_seq))
        self.version += 1
        if m.type in protocol.MOVING:
            self.want_still = False
            self._restart_still_timer()
            self.send_view(still=False)
        else:
            self._still_now(views=m.type == "view")
            self.broadcast_text({"type": "state", **self.state.describe()})
            if m.type != "view":  # drawing settings changed: new ones, then the still view
                asyncio.ensure_future(self._send_settings(self.state, self.version))
        self.schedule()

    def _restart_still_timer(self):
        if self.still_timer is not None:
            self.still_timer.cancel()
        self.still_timer = asyncio.get_running_loop().call_later(STILL_DELAY_S, self._still_now)

    def _still_now(self, views=True):
        if self.still_timer is not None:
            self.still_timer.cancel()
            self.still_timer = None
        self.want_still = True
        if views:
            self.send_view(still=True)
        self.schedule()

    # -- pages that draw with WebGL ------------------------------------------------
    async def browser_data(self):
        """(page data, geometry bytes) for pages that draw, or None (frames only): with
        ``--server-render``, or when the data could not be made (then said once)."""
        if self.browser is None:
            return None
        try:
            return await asyncio.wrap_future(self.browser)
        except Exception as exc:
            log.warning("the page cannot draw this view itself (%s); it shows frames drawn "
                        "here", exc)
            self.browser = None
            return None

    async def page_text(self, token):
        if self.page is None:
            data = await self.browser_data()
            self.page = view_page(None if data is None else data[0],
                                  {"token": token, "width": self.engine.width,
                                   "height": self.engine.height, "title": self.title})
        return self.page

    def _on_gl(self, fn, *args):
        """Run ``fn`` on the GL thread, in order with draws, saves and exports."""
        future = self.engine.executor.submit(fn, *args)
        future.add_done_callback(
            lambda f: f.exception() and log.error("%s failed: %s", fn.__name__, f.exception()))

    def view_message(self, still, actors=None) -> str:
        """The camera of the view now, as the page's data holds a camera."""
        from ..web.scene_data import camera_data

        message = {"type": "view", "version": self.version, "still": still,
                   "input": self.state.input_seq,
                   "camera": camera_data(self.state.camera.camera(),
                                         self.engine.renderer.auto_clipping)}
        if actors is not None:
            message.update(actors)
        return json.dumps(message)

    def send_view(self, still, actors=None, clients=None):
        drawing = [c for c in (clients or self.clients) if c.draws]
        if drawing:
            text = self.view_message(still, actors)
            for client in drawing:
                self._send(client, text)

    async def _send_settings(self, state, version, clients=None):
        """Each structure's drawing settings for ``state`` (worked out on the GL thread,
        which owns the actors), then the still view, to the pages that draw."""
        if not any(c.draws for c in (clients or self.clients)):
            return
        loop = asyncio.get_running_loop()
        try:
            actors = await loop.run_in_executor(self.engine.executor,
                                                self.engine.browser_settings, state)
        except Exception as exc:  # reported; the server goes on
            log.error("drawing settings failed: %s", exc)
            return
        if version == self.version:  # else a newer change sends its own
            self.send_view(True, actors, clients)

    # -- frames --------------------------------------------------------------------
    def schedule(self):
        """Draw the next frame if the view changed (or wants its still) and some client can
        take it; one job at a time, so input between frames collapses into one."""
        if self.rendering or self.closing:
            return
        needed = self.drawn[0] != self.version or (self.want_still and not self.drawn[1])
        if not needed or not any(len(c.in_flight) < MAX_IN_FLIGHT
                                 for c in self.clients if not c.draws):
            return
        self.rendering = True
        asyncio.ensure_future(self._draw(self.state, self.version, self.want_still))

    async def _draw(self, state, version, still):
        loop = asyncio.get_running_loop()
        try:
            frame = await loop.run_in_executor(self.engine.executor, self.engine.frame, state,
                                               still)
        except Exception as exc:  # a failed frame is reported; the server goes on
            log.error("drawing a frame failed: %s", exc)
            frame = None
        finally:
            self.rendering = False
        self.drawn = (version, still)
        if frame is not None:
            self.broadcast(frame)
        self.schedule()

    def broadcast(self, frame):
        self.newest = frame
        for client in list(self.clients):
            if client.draws:
                continue
            if len(client.in_flight) < MAX_IN_FLIGHT:
                self._send_frame(client, frame)
            else:
                client.pending = frame

    def _send_frame(self, client, frame):
        client.in_flight.add(frame.id)
        self._send(client, protocol.pack_frame(frame.header(), frame.data), binary=True)

    def _send(self, client, message, binary=False):
        from tornado.websocket import WebSocketClosedError  # the view extra

        try:
            future = client.handler.write_message(message, binary=binary)
        except WebSocketClosedError:
            self.drop(client)
            return
        future.add_done_callback(lambda f: f.exception())  # a vanished client: on_close drops it

    def broadcast_text(self, obj):
        text = json.dumps(obj)
        for client in list(self.clients):
            self._send(client, text)

    # -- clients -------------------------------------------------------------------
    def join(self, client):
        self.clients.add(client)
        self._send(client, json.dumps({"type": "hello", "title": self.title,
                                       "width": self.engine.width, "height": self.engine.height,
                                       "save": self.save_path.name,
                                       "draws": client.draws, **self.state.describe()}))
        if client.draws:
            asyncio.ensure_future(self._send_settings(self.state, self.version, [client]))
        elif self.newest is not None:
            self._send_frame(client, self.newest)
        self.schedule()

    def drop(self, client):
        self.clients.discard(client)

    # -- save ----------------------------------------------------------------------
    async def _save(self):
        loop = asyncio.get_running_loop()
        state, version = self.state, self.version
        try:
            written, frame = await loop.run_in_executor(
                self.engine.executor, self.engine.save, state, self.save_path)
        except PystippleError as exc:
            log.error("saving failed: %s", exc)
            self.broadcast_text({"type": "error", "message": f"saving failed: {exc}"})
            return
        if frame is not None:
            if self.version == version:
                self.drawn = (version, True)
            self.broadcast(frame)
            if any(c.draws for c in self.clients):  # the saved still, as a view too
                self.send_view(True)
        log.info("saved %s", written)
        self.broadcast_text({"type": "saved", "name": written.name})

    async def export(self, fmt, print_size, dpi):
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self.engine.executor, self.engine.export, self.state,
                                          fmt, print_size, dpi, self.title)


# -- tornado handlers -------------------------------------------------------------------
def _handlers(session, token):
    # the view extra
    import tornado.web
    import tornado.websocket

    class TokenChecked:
        def prepare(self):
            given = self.get_query_argument("token", None)
            header = self.request.headers.get("Authorization", "")
            if given is None and header.lower().startswith("token "):
                given = header[6:].strip()
            if not given:
                raise tornado.web.HTTPError(401)
            if not hmac.compare_digest(given.encode(), token.encode()):
                raise tornado.web.HTTPError(403)

        def set_default_headers(self):
            self.set_header("Cache-Control", "no-store")
            self.set_header("X-Content-Type-Options", "nosniff")
            self.set_header("Referrer-Policy", "no-referrer")

    class Page(TokenChecked, tornado.web.RequestHandler):
        async def get(self):  # the figure page of pystipple.web, with the viewer's script
            page = await session.page_text(token)
            self.set_header("Content-Type", "text/html; charset=windows-1252")
            self.write(page.encode("latin-1"))  # one byte a character (web.page)

    class Export(TokenChecked, tornado.web.RequestHandler):
        async def get(self, fmt):
            print_size = self.get_query_argument("print_size", "") or None
            dpi = self.get_query_argument("dpi", "") or None
            try:
                data, name = await session.export(fmt, print_size, dpi)
            except PystippleError as exc:
                log.warning("export refused: %s", exc)
                raise tornado.web.HTTPError(400, reason=str(exc)[:200]) from None
            mime = {"png": "image/png", "svg": "image/svg+xml", "pdf": "application/pdf"}[fmt]
            self.set_header("Content-Type", mime)
            self.set_header("Content-Disposition", f'attachment; filename="{name}"')
            self.write(data)

    class Geometry(TokenChecked, tornado.web.RequestHandler):
        async def get(self):
            data = await session.browser_data()
            if data is None:  # --server-render: the page draws nothing itself
                raise tornado.web.HTTPError(404)
            self.set_header("Content-Type", "application/octet-stream")
            self.write(data[1])

    class Frames(TokenChecked, tornado.websocket.WebSocketHandler):
        def open(self):
            draws = self.get_query_argument("draw", "server") == "browser"
            if draws and (session.browser is None or not session.browser.done()):
                draws = False  # --server-render: frames for every page
            self.client = Client(self, draws=draws)
            session.join(self.client)

        def on_message(self, message):
            session.handle(self.client, message)

        def on_close(self):
            client = getattr(self, "client", None)
            if client is not None:
                session.drop(client)

    class Missing(TokenChecked, tornado.web.RequestHandler):
        def get(self, *args):
            raise tornado.web.HTTPError(404)

    return [(r"/", Page), (r"/export/(png|svg|pdf)", Export),
            (r"/geometry", Geometry), (r"/ws", Frames), (r"/(.*)", Missing)]


async def serve(engine, state, save_path, title, host="127.0.0.1", port=0, token=None,
                ready=None, stop=None, browser=None):
    """Serve until ``stop`` (an asyncio.Event) is set; ``ready(url)`` is called once listening.

    Returns the session (for its counters) after every client is closed.
    """
    # the view extra
    import tornado.httpserver
    import tornado.netutil
    import tornado.web

    token = token or secrets.token_urlsafe(32)
    session = Session(engine, state, save_path, title, browser)
    app = tornado.web.Application(_handlers(session, token), websocket_max_message_size=
                                  protocol.MAX_MESSAGE_BYTES, websocket_ping_interval=10,
                                  xsrf_cookies=False, compress_response=False)
    try:
        sockets = tornado.netutil.bind_sockets(port, address=host)
    except (OSError, ValueError) as exc:  # port taken, address not on this machine, ...
        from ..errors import InputError

        raise InputError(f"cannot listen on {host} port {port}: "
                         f"{getattr(exc, 'strerror', None) or exc}", "--port") from None
    server = tornado.httpserver.HTTPServer(app, max_buffer_size=1 << 20)
    server.add_sockets(sockets)
    bound = sockets[0].getsockname()
    shown = f"[{bound[0]}]" if ":" in bound[0] else bound[0]
    url = f"http://{shown}:{bound[1]}/?token={token}"
    if ready is not None:
        ready(url)
    stop = stop or asyncio.Event()
    try:
        await stop.wait()
    finally:
        session.closing = True
        server.stop()
        for client in list(session.clients):
            client.handler.close()
        await server.close_all_connections()
    return session
