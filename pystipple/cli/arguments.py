"""Argument types shared by the sub-commands: the library's option parsers
(``scene.options``), their errors shown as argparse's."""

import argparse
import sys

from ..scene import options as parsers


def _argument_type(parse, name):
    def parse_argument(text):
        try:
            return parse(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    parse_argument.__name__ = name  # argparse names the type in its messages
    return parse_argument


positive_float = _argument_type(parsers.parse_positive, "positive_float")
finite_float = _argument_type(parsers.parse_float, "finite_float")
positive_int = _argument_type(parsers.parse_positive_int, "positive_int")
unit_interval = _argument_type(parsers.parse_unit, "unit_interval")
rgb = _argument_type(parsers.parse_rgb, "rgb")
line_kinds = _argument_type(parsers.parse_line_kinds, "line_kinds")
tone_terms = _argument_type(parsers.parse_tone, "tone_terms")
lod = _argument_type(parsers.parse_lod, "lod")
label_size = _argument_type(parsers.parse_label_size, "label_size")


def add_yes(p):
    p.add_argument("--yes", action="store_true",
                   help="start a render estimated at over a minute, or at more bytes than the "
                        "output's folder has free (without it, such a render is refused with "
                        "its estimate)")


def within_budget(args, estimate, out):
    """Refuse (InputError) or, with --yes, announce a render over budget (output.budget)."""
    from ..output.budget import guard  # start-up: the command line loads this only for its command

    note = guard(estimate, out, yes=args.yes)
    if note:
        print(f"pystipple {args.command}: {note}", file=sys.stderr)
