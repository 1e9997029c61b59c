"""``pystipple view`` in headless chromium: frame rate while dragging, input-to-frame latency,
time to the still frame after the mouse stops, and server memory over many frames.

    python -m bench.view                       # liver scene, 512 x 512, 10,000 frames
    python -m bench.view --frames 1000 --out /tmp/view   # a shorter memory run

Goals (issue 24): >= 15 frames/s while dragging, median latency <= 100 ms, the
still frame <= 300 ms after the mouse stops, memory flat.  Needs the view and
test extras and Debian's chromium.
"""

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.tiled_png import cpu_model

REPO = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
CHROMIUM = "/usr/bin/chromium"


def start_server(scene, size, folder, extra=()):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, "-m", "pystipple", "view", str(scene), "--size", str(size), str(size),
         "--port", "0", "--no-browser", "--no-progress", "--save", str(folder / "saved.toml"),
         *extra],
        stdout=subprocess.PIPE, stderr=open(folder / "server.log", "w"), text=True, cwd=REPO,
        env=env)
    return proc, proc.stdout.readline().strip()


def rss_mb(pid):
    import psutil

    return psutil.Process(pid).memory_info().rss / 2**20


def drag(page, seconds, radius=120, period_ms=16):
    """Move the pressed mouse in circles over the view for ``seconds``; returns the drag's
    (start, end) in the page's clock."""
    box = page.locator("#view").bounding_box()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx + radius, cy)
    page.mouse.down()
    start = page.evaluate("performance.now()")
    t0 = time.perf_counter()
    k = 0
    import math

    while time.perf_counter() - t0 < seconds:
        k += 1
        a = k * 0.05
        page.mouse.move(cx + radius * math.cos(a), cy + radius * math.sin(a) * 0.4)
        page.wait_for_timeout(period_ms)
    end = page.evaluate("performance.now()")
    page.mouse.up()
    return start, end


def measure(scene, size, drag_seconds, drags, frames, out, extra=()):
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="pystipple-bench-view-"))
    proc, url = start_server(scene, size, folder, ("--server-render", *extra))  # the stream
    result = {"scene": str(scene), "size": size, "options": list(extra), "cpu": cpu_model(), "cores": os.cpu_count(),
              "load_average_at_start": os.getloadavg()}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
            page = browser.new_page()
            page.goto(url)
            page.wait_for_function("window.pystippleView && pystippleView.stills >= 1",
                                   timeout=120000)
            rates, latencies, stills, draws = [], [], [], []
            for _ in range(drags):
                before = page.evaluate("pystippleView.moving")
                page.evaluate("pystippleView.latencies = []; pystippleView.renderMs = []")
                start, end = drag(page, drag_seconds)
                moving = page.evaluate("pystippleView.moving") - before
                rates.append(moving / ((end - start) / 1000.0))
                page.wait_for_function("pystippleView.lastHeader.still", timeout=30000)
                latencies += page.evaluate("pystippleView.latencies")
                draws += page.evaluate("pystippleView.renderMs")
                stills.append(page.evaluate("pystippleView.stillDelays.slice(-1)[0]"))
                page.wait_for_timeout(300)
            result.update({
                "frames_per_s_dragging": [round(r, 2) for r in rates],
                "frames_per_s_median": round(statistics.median(rates), 2),
                "latency_ms_median": round(statistics.median(latencies), 1),
                "latency_ms_p90": round(sorted(latencies)[int(0.9 * len(latencies))], 1),
                "still_after_stop_ms": [round(s, 1) for s in stills],
                "still_after_stop_ms_median": round(statistics.median(stills), 1),
                "server_draw_ms_median": round(statistics.median(draws), 1)})
            # Memory: keep dragging until the server has drawn ``frames`` more frames.
            samples = []
            start_frames = page.evaluate("pystippleView.frames")
            t0 = time.perf_counter()
            while True:
                done = page.evaluate("pystippleView.frames") - start_frames
                samples.append({"frames": done, "rss_mb": round(rss_mb(proc.pid), 1),
                                "seconds": round(time.perf_counter() - t0, 1)})
                print(f"memory: {samples[-1]}", file=sys.stderr)
                if done >= frames:
                    break
                drag(page, 5.0)
            first = samples[min(1, len(samples) - 1)]["rss_mb"]
            result.update({"memory_frames": samples[-1]["frames"], "memory_samples": samples,
                           "rss_mb_growth_after_first_sample": round(
                               samples[-1]["rss_mb"] - first, 1)})
            browser.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        result["exit_status"] = proc.wait(timeout=60)
    result["load_average_at_end"] = os.getloadavg()
    result["goals"] = {"fps >= 15": result["frames_per_s_median"] >= 15,
                       "latency median <= 100 ms": result["latency_ms_median"] <= 100,
                       "still <= 300 ms": result["still_after_stop_ms_median"] <= 300}
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=str(REPO / "scenes" / "liver.toml"))
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--drag-seconds", type=float, default=4.0)
    parser.add_argument("--drags", type=int, default=5)
    parser.add_argument("--frames", type=int, default=10_000,
                        help="frames drawn in the memory run (default 10000)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--variants", nargs="+", default=["default", "no-fast-drag"],
                        choices=("default", "no-fast-drag"),
                        help="server options to measure: as given (moving frames without lines), "
                             "and --no-fast-drag (lines in every frame); the memory run is done "
                             "for the first")
    args = parser.parse_args(argv)
    results = []
    for k, variant in enumerate(args.variants):
        extra = () if variant == "default" else ("--" + variant,)
        results.append(measure(args.scene, args.size, args.drag_seconds, args.drags,
                               args.frames if k == 0 else 0, args.out, extra))
        print(json.dumps({k: v for k, v in results[-1].items() if k != "memory_samples"},
                         indent=2))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "view.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
