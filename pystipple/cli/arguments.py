"""Argument types shared by the sub-commands; each rejects bad values with a clear message."""

import argparse
import math


def positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def finite_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def unit_interval(text):
    value = finite_float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a value in [0, 1], got {text!r}")
    return value


def rgb(text):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected R,G,B with three values in [0, 1], got {text!r}")
    values = tuple(unit_interval(p.strip()) for p in parts)
    return values


def line_kinds(text):
    """``silhouette,crease`` -> ("silhouette", "crease"); ``none`` -> ()."""
    from ..render.lines import KINDS

    names = tuple(p.strip() for p in text.split(",") if p.strip())
    if names == ("none",):
        return ()
    bad = [n for n in names if n not in KINDS]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of {', '.join(KINDS)} "
                                         f"(or none), got {text!r}")
    return names


def tone_terms(text):
    """``ao,curvature=0.3`` -> a Tone; ``none`` -> False (no tone, even where a scene has it)."""
    from ..errors import InputError
    from ..render.tone import Tone

    try:
        tone = Tone.parse(text)
    except InputError as exc:
        raise argparse.ArgumentTypeError(exc.reason) from None
    return tone if tone is not None else False
