"""The viewer's messages: what the page may send (checked), and the frames it gets.

Page to server: one JSON object per text message, ``{"type": ..., ...}``;
anything else is refused with a ProtocolError, which the server logs and
drops.  No message names a file.

Server to page: frames as single binary messages, a 4-byte big-endian
header length, a JSON header (frame id, MIME type, still or moving, the
newest input it shows) and the encoded image; and JSON text messages for
the panel's state and the results of save.  A page that draws with WebGL
(``/ws?draw=browser``) gets no frames: it gets the camera of each input
(``camera``) and each structure's drawing settings (``actors``), and says
which cube edges it shows once at rest (``rest``), so that save and export
draw what it shows.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass

from ..render.styles import STYLES
from ..scene.model import VIEWS

MAX_MESSAGE_BYTES = 64 * 1024
MAX_DRAG_PIXELS = 100_000.0
MAX_WHEEL = 100_000.0
MAX_SEQ = 2 ** 53  # a JavaScript number's exact integers
MAX_CUBE = 1e300    # a cube edge the page reports (finite, positive)


class ProtocolError(ValueError):
    """A message the server does not take (logged and dropped)."""


@dataclass(frozen=True)
class Message:
    type: str
    fields: dict

    def __getitem__(self, key):
        return self.fields[key]

    def get(self, key, default=None):
        return self.fields.get(key, default)


def _number(obj, key, low, high, required=True):
    if key not in obj:
        if required:
            raise ProtocolError(f"{obj['type']!r} needs {key!r}")
        return None
    value = obj[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ProtocolError(f"{key!r} must be a finite number, got {value!r:.40}")
    if not low <= value <= high:
        raise ProtocolError(f"{key!r} must lie in [{low:g}, {high:g}], got {value!r}")
    return float(value)


def _boolean(obj, key):
    if key not in obj:
        return None
    if not isinstance(obj[key], bool):
        raise ProtocolError(f"{key!r} must be true or false, got {obj[key]!r:.40}")
    return obj[key]


def _text(obj, key, choices=None, required=True):
    if key not in obj:
        if required:
            raise ProtocolError(f"{obj['type']!r} needs {key!r}")
        return None
    value = obj[key]
    if not isinstance(value, str) or len(value) > 1000:
        raise ProtocolError(f"{key!r} must be a string, got {type(value).__name__}")
    if choices is not None and value not in choices:
        raise ProtocolError(f"{key!r} must be one of {', '.join(choices)}, got {value!r:.40}")
    return value


def _seq(obj):
    value = obj.get("seq", 0)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEQ:
        raise ProtocolError(f"'seq' must be a whole number in [0, 2**53], got {value!r:.40}")
    return value


def _cubes(obj):
    """``cubes``: structure name -> the cube edge the page's levels have at rest."""
    value = obj.get("cubes")
    if not isinstance(value, dict) or len(value) > 10_000:
        raise ProtocolError("'cubes' must be an object of structure names and cube edges")
    out = {}
    for name, size in value.items():
        if len(name) > 1000:
            raise ProtocolError("a structure name in 'cubes' is longer than 1000 characters")
        out[name] = _number({"type": "rest", "size": size}, "size", 1e-300, MAX_CUBE)
    return out


# type -> the fields it carries, each read by a checker
_FIELDS = {
    "ack": lambda o: {"frame": int(_number(o, "frame", 0, MAX_SEQ))},
    "orbit": lambda o: {"dx": _number(o, "dx", -MAX_DRAG_PIXELS, MAX_DRAG_PIXELS),
                        "dy": _number(o, "dy", -MAX_DRAG_PIXELS, MAX_DRAG_PIXELS)},
    "pan": lambda o: {"dx": _number(o, "dx", -MAX_DRAG_PIXELS, MAX_DRAG_PIXELS),
                      "dy": _number(o, "dy", -MAX_DRAG_PIXELS, MAX_DRAG_PIXELS)},
    "wheel": lambda o: {"delta": _number(o, "delta", -MAX_WHEEL, MAX_WHEEL)},
    "view": lambda o: {"name": _text(o, "name", tuple(VIEWS))},
    "end": lambda o: {},
    "structure": lambda o: {"name": _text(o, "name"),
                            "changes": {k: v for k, v in (
                                ("visible", _boolean(o, "visible")),
                                ("style", _text(o, "style", STYLES, required=False)),
                                ("opacity", _number(o, "opacity", 0.0, 1.0, required=False)),
                                ("lines", _boolean(o, "lines")),
                                ("tone", _boolean(o, "tone"))) if v is not None}},
    "texture": lambda o: {"size": _number(o, "size", 1.0, 4096.0)},
    "save": lambda o: {},
    "rest": lambda o: {"version": int(_number(o, "version", 0, MAX_SEQ)), "cubes": _cubes(o)},
}
KNOWN_KEYS = {"ack": {"frame"}, "orbit": {"dx", "dy"}, "pan": {"dx", "dy"},
              "wheel": {"delta"}, "view": {"name"}, "end": set(),
              "structure": {"name", "visible", "style", "opacity", "lines", "tone"},
              "texture": {"size"}, "save": set(), "rest": {"version", "cubes"}}
MOVING = ("orbit", "pan", "wheel")  # inputs drawn lossy until they stop


def parse(text) -> Message:
    """Check one message from the page; raise ProtocolError for anything malformed."""
    if isinstance(text, bytes):
        raise ProtocolError("binary messages are not taken")
    if len(text) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message of {len(text)} characters (at most {MAX_MESSAGE_BYTES})")
    try:
        obj = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise ProtocolError(f"not JSON: {exc}") from None
    if not isinstance(obj, dict) or not isinstance(obj.get("type"), str):
        raise ProtocolError("expected an object with a string 'type'")
    kind = obj["type"]
    if kind not in _FIELDS:
        raise ProtocolError(f"unknown type {kind!r:.40}")
    unknown = set(obj) - KNOWN_KEYS[kind] - {"type", "seq"}
    if unknown:
        raise ProtocolError(f"unknown key {sorted(unknown)[0]!r:.40} in {kind!r}")
    fields = _FIELDS[kind](obj)
    fields["seq"] = _seq(obj)
    if kind == "structure" and not fields["changes"]:
        raise ProtocolError("'structure' changes nothing")
    return Message(kind, fields)


# -- frames ---------------------------------------------------------------------------
def pack_frame(header: dict, image: bytes) -> bytes:
    """One binary message: header length (4 bytes, big-endian), JSON header, image."""
    head = json.dumps(header, separators=(",", ":")).encode()
    return struct.pack(">I", len(head)) + head + image


def unpack_frame(data: bytes):
    """(header, image bytes) of a ``pack_frame`` message."""
    if len(data) < 4:
        raise ProtocolError("frame shorter than its header length")
    (size,) = struct.unpack(">I", data[:4])
    if 4 + size > len(data):
        raise ProtocolError("frame header runs past the message")
    return json.loads(data[4:4 + size]), bytes(data[4 + size:])
