"""Numbers as text for many dots at once: whole arrays are formatted by NumPy, not per value.

A vector file of a large print holds hundreds of thousands of dots, and
Python's per-value formatting was most of the time spent writing one.
Here each field is laid out at a fixed width in a byte matrix, one row per
dot, with a mask of the bytes in use (leading zeros are not), and
``joined`` keeps the used bytes of every row in order: variable-width
text, the same as ``"%.1f" % v`` for values whose tenfold is exact in
binary (the half-pixel and quarter-pixel centroids dots have), within the
last digit's rounding otherwise.
"""

import numpy as np


def decimal_fields(values, decimals=1, leading_zero=True):
    """(bytes (N, W) uint8, used (N, W) bool) of non-negative ``values`` with ``decimals``
    decimals; ``leading_zero=False`` writes 0.56 as .56."""
    values = np.asarray(values, dtype=np.float64)
    if values.size and not (np.all(np.isfinite(values)) and values.min() >= 0.0):
        raise ValueError("decimal_fields takes finite values >= 0")
    scaled = np.rint(values * 10.0 ** decimals).astype(np.int64)
    whole = scaled // 10 ** decimals
    top = int(whole.max()) if whole.size else 0
    int_width = max(1, len(str(top)))
    width = int_width + (1 + decimals if decimals else 0)
    digits = np.empty((len(values), int_width + decimals), dtype=np.uint8)
    rest = scaled.astype(np.int32) if top < 2 ** 31 // 10 ** (decimals + 1) else scaled
    for column in range(int_width + decimals - 1, -1, -1):  # least significant first
        rest, digit = np.divmod(rest, 10)
        digits[:, column] = digit
    digits += ord("0")
    out = np.empty((len(values), width), dtype=np.uint8)
    used = np.ones((len(values), width), dtype=bool)
    out[:, :int_width] = digits[:, :int_width]
    if decimals:
        out[:, int_width] = ord(".")
        out[:, int_width + 1:] = digits[:, int_width:]
    # digits of the whole part in use: all but the leading zeros, at least one
    count = np.ones(len(values), dtype=np.int64)
    for k in range(1, int_width):
        count += whole >= 10 ** k
    used[:, :int_width] = np.arange(int_width) >= (int_width - count)[:, None]
    if not leading_zero and decimals:
        used[:, int_width - 1] &= whole > 0
    return out, used


def joined(parts, rows):
    """One bytes object of ``rows`` rows, each the concatenation of ``parts`` in order:
    a ``bytes`` constant (the same in every row) or a (bytes, used) pair of
    ``decimal_fields``."""
    blocks, masks = [], []
    for part in parts:
        if isinstance(part, (bytes, str)):
            text = part.encode("ascii") if isinstance(part, str) else part
            blocks.append(np.broadcast_to(np.frombuffer(text, dtype=np.uint8), (rows, len(text))))
            masks.append(np.ones((rows, len(text)), dtype=bool))
        else:
            block, used = part
            blocks.append(block)
            masks.append(used)
    if rows == 0:
        return b""
    return np.concatenate(blocks, axis=1)[np.concatenate(masks, axis=1)].tobytes()
