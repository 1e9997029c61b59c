"""Peak memory and time of tiled, streamed PNG renders against the image size.

Each size runs in a fresh process under /usr/bin/time -v (peak resident set
size), e.g.: python -m bench.tiled_png scenes/liver.toml 1024 4096 16384
"""

import csv
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RESULTS = Path(__file__).parent / "results"


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        return re.search(r"Model name:\s*(.+)", out).group(1).strip()
    except (OSError, AttributeError):
        return platform.processor() or "unknown"


def measure(scene, size, tile=2048, extra=()):
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "big.png"
        cmd = ["/usr/bin/time", "-v", sys.executable, "-m", "pystipple", "render", str(scene),
               "-o", str(out), "--size", str(size), "--tile", str(tile), "--no-progress", *extra]
        start = time.perf_counter()
        run = subprocess.run(cmd, capture_output=True, text=True)
        seconds = time.perf_counter() - start
        if run.returncode != 0:
            raise SystemExit(run.stderr[-2000:])
        peak_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", run.stderr).group(1))
        from PIL import Image

        Image.MAX_IMAGE_PIXELS = None
        with Image.open(out) as png:  # the file opens as a user's viewer would
            assert png.size == (size, size), png.size
            png.verify()
        return {"size": size, "tile": tile, "pixels": size * size, "seconds": round(seconds, 2),
                "peak_rss_mb": round(peak_kb / 1024, 1), "file_mb": round(out.stat().st_size / 2**20, 2)}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    scene, sizes = argv[0], [int(s) for s in argv[1:]]
    rows = []
    for size in sizes:
        row = measure(scene, size)
        row["cpu"] = cpu_model()
        print(row, flush=True)
        rows.append(row)
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "tiled_png.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main()
