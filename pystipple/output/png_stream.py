"""A PNG written band by band: rows go to zlib as they come, so memory stays one band.

Only what a stippled render needs: 8-bit RGB, no interlace, filter "none",
and UTF-8 text chunks (iTXt) for the title, command line and version.
"""

import struct
import zlib

import numpy as np

from ..files.atomic import atomic_output
from ..errors import InputError

SIGNATURE = b"\x89PNG\r\n\x1a\n"
CHUNK_BYTES = 1 << 16  # IDAT payload per chunk
ROW_BYTES = 1 << 22  # raw bytes handed to zlib per call


def _chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def text_chunk(keyword, text):
    """An iTXt chunk: Latin-1 keyword (1-79 characters), UTF-8 text, uncompressed."""
    key = keyword.encode("latin-1")
    if not 1 <= len(key) <= 79 or b"\x00" in key:
        raise InputError(f"PNG keyword must be 1-79 Latin-1 characters, got {keyword!r}",
                         "png", "text")
    return _chunk(b"iTXt", key + b"\x00\x00\x00\x00\x00" + text.encode("utf-8"))


class PNGStream:
    """Writes an RGB PNG of ``width`` x ``height`` to an open binary file, rows top first."""

    def __init__(self, file, width, height, text=None, level=6):
        for name, value in (("width", width), ("height", height)):
            if not (isinstance(value, (int, np.integer)) and 1 <= value < 2 ** 31):
                raise InputError(f"must be a positive integer, got {value!r}", "png", name)
        self.file, self.width, self.height = file, int(width), int(height)
        self.rows_written = 0
        self._zlib = zlib.compressobj(level)
        self._pending = bytearray()
        file.write(SIGNATURE)
        file.write(_chunk(b"IHDR", struct.pack(">IIBBBBB", self.width, self.height, 8, 2, 0, 0, 0)))
        for keyword, value in (text or {}).items():
            file.write(text_chunk(keyword, str(value)))

    def write_rows(self, rows):
        """Append ``rows`` (n, width, 3 or 4) uint8; an alpha channel is dropped."""
        rows = np.asarray(rows)
        if rows.ndim != 3 or rows.shape[1] != self.width or rows.shape[2] not in (3, 4) \
                or rows.dtype != np.uint8:
            raise InputError(f"expected (n, {self.width}, 3) uint8 rows, got {rows.shape} "
                             f"{rows.dtype}", "png", "rows")
        if self.rows_written + len(rows) > self.height:
            raise InputError(f"{self.rows_written + len(rows)} rows exceed the height "
                             f"{self.height}", "png", "rows")
        step = max(1, ROW_BYTES // (3 * self.width))  # a few MB at a time: no band-sized copies
        for start in range(0, len(rows), step):
            part = rows[start:start + step]
            raw = np.zeros((len(part), 1 + 3 * self.width), dtype=np.uint8)  # filter byte 0
            raw[:, 1:] = part[..., :3].reshape(len(part), -1)
            self._pending += self._zlib.compress(raw)
            self.rows_written += len(part)
            self._flush(final=False)

    def _flush(self, final):
        while len(self._pending) >= CHUNK_BYTES or (final and self._pending):
            self.file.write(_chunk(b"IDAT", bytes(self._pending[:CHUNK_BYTES])))
            del self._pending[:CHUNK_BYTES]

    def close(self):
        if self.rows_written != self.height:
            raise InputError(f"only {self.rows_written} of {self.height} rows were written",
                             "png", "rows")
        self._pending += self._zlib.flush()
        self._flush(final=True)
        self.file.write(_chunk(b"IEND", b""))


def write_png_bands(path, width, height, bands, text=None):
    """Write the row bands an iterable yields (top first) to ``path``, atomically."""
    with atomic_output(path) as tmp, open(tmp, "wb") as f:
        png = PNGStream(f, width, height, text)
        for band in bands:
            png.write_rows(band)
        png.close()
    return path
