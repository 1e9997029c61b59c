"""``pystipple texture``: generate a self-similar tone texture, or measure one."""

import argparse
import json
import sys
import time

from ..errors import InputError
from .arguments import positive_int, unit_interval

DESCRIPTION = """\
Generate the grey-level stipple texture that encodes every tone and every
scale (paper section 4.3), or measure any such PNG.  A texel is black where
its grey g reaches the intensity I (g >= I): the brightest dark tone has the
highest grey, texels that never turn black are 0.  The default method,
self-similar, makes every dot persist across a cube split (a 2x2 patch of the
texture holds a dot inside the footprint of every dot of the texture itself)
while keeping each tone blue noise.  Goals checked at 16x16 / 8 tones:
persistence 1.0, periodogram peak <= 8, rho >= 0.6, coverage within one texel.
"""

EPILOG = """\
examples:
  pystipple texture -o tex.png --json
  pystipple texture -o bayer.png --method bayer
  pystipple texture --measure tex.png --json
"""


def register(subparsers):
    # start-up: the command line loads this only for its command
    from ..texture.synthesis import DEFAULT_METHOD, METHODS, SIZES

    parser = subparsers.add_parser(
        "texture", help="generate or measure a self-similar tonal stipple texture",
        description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("-o", "--output", metavar="PNG", help="write the generated texture here")
    what.add_argument("--measure", metavar="PNG",
                      help="measure an existing texture (any grey PNG) instead of generating")
    parser.add_argument("--size", type=positive_int, default=16,
                        help=f"texels per side, one of {', '.join(map(str, SIZES))} (default 16)")
    parser.add_argument("--tones", type=positive_int, default=8,
                        help="tones including white (default 8, as in the paper)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--method", choices=sorted(METHODS), default=DEFAULT_METHOD,
                        help=f"generator (default {DEFAULT_METHOD})")
    parser.add_argument("--max-coverage", type=unit_interval, default=0.5,
                        help="black coverage of the darkest tone; the ramp is linear from "
                             "white (default 0.5)")
    parser.add_argument("--iterations", type=positive_int, default=None,
                        help="self-similar: annealing moves per tone (default 200 per texel)")
    parser.add_argument("--json", action="store_true",
                        help="print the metrics and goals as JSON on stdout")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(run=run)
    return parser


def run(args):
    # start-up: the command line loads this only for its command
    from ..texture import metrics as tone_metrics
    from ..files.atomic import check_output_path
    from ..texture.synthesis import SIZES, generate
    from ..texture.tone_texture import ToneTexture, check_texture_output, linear_ramp

    if args.measure is not None:
        texture = ToneTexture.load(args.measure)
        ramp = linear_ramp(texture.tones, args.max_coverage)
        report = {"measured": str(args.measure)}
    else:
        if args.size not in SIZES:
            raise InputError(f"must be one of {', '.join(map(str, SIZES))}, got {args.size}",
                             "--size")
        if not 2 <= args.tones <= 255:
            raise InputError(f"must lie in [2, 255], got {args.tones}", "--tones")
        check_output_path(check_texture_output(args.output))
        ramp = linear_ramp(args.tones, args.max_coverage)
        options = {}
        if args.method == "self-similar" and args.iterations is not None:
            options["iterations"] = args.iterations
        started = time.perf_counter()
        texture = generate(args.method, size=args.size, tones=args.tones, seed=args.seed,
                           ramp=ramp, progress=not args.no_progress, **options)
        seconds = time.perf_counter() - started
        texture.save(args.output)
        command = (f"pystipple texture -o {args.output} --size {args.size} --tones {args.tones} "
                   f"--seed {args.seed} --method {args.method} --max-coverage {args.max_coverage:g}")
        if args.iterations is not None:
            command += f" --iterations {args.iterations}"
        report = {"command": command, "output": str(args.output), "method": args.method,
                  "seed": args.seed,
                  "seconds": round(seconds, 3),
                  "restarts": texture.restarts}
    metrics = tone_metrics.measure(texture, ramp)
    report["metrics"] = metrics
    report["goals"] = tone_metrics.goals(metrics)
    report["goals_met"] = tone_metrics.goals_met(metrics)
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(summary(report))
    return 0


def summary(report):
    """Plain-text report: what was made or measured, the ramp, and each goal."""
    m = report["metrics"]
    head = report.get("output") or report.get("measured")
    lines = [f"{head}: {m['size']}x{m['size']}, {m['tones']} tones"]
    if "method" in report:
        lines[0] += f", {report['method']} seed {report['seed']} in {report['seconds']:.1f} s"
    lines.append("tone ramp (coverage, darkest last): "
                 + " ".join(f"{t['coverage']:.3f}" for t in m["per_tone"]))
    lines.append(tone_metrics_format(m))
    lines.append("all goals met" if report["goals_met"] else "some goals missed (see above)")
    return "\n".join(lines)


def tone_metrics_format(metrics):
    # start-up: the command line loads this only for its command
    from ..texture.metrics import format_goals

    return format_goals(metrics)
