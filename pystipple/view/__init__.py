"""The interactive viewer: frames drawn offscreen on one GL thread, streamed to a browser page.

``controls`` (the turntable camera), ``state`` (the panel), ``protocol`` (the
messages), ``engine`` (the GL thread: frames, rest, save, export), ``saving``
(the view as a scene file), ``server`` (tornado: page, websocket, token) and
``app`` (``pystipple view`` as a call).
"""
