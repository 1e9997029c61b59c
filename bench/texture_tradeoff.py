"""rho against persistence for the tone-texture methods tried (16x16, 8 tones).

Writes bench/results/texture_tradeoff.json and .png.  Run from the
repository root: ``python bench/texture_tradeoff.py [--seeds 3]``.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from pystipple.texture import metrics as tm
from pystipple.texture import synthesis as ts
from pystipple.texture.tone_texture import ToneTexture, levels_from_ranks, linear_ramp

VARIANTS = {
    # name: (method, options)
    "bayer": ("bayer", {}),
    "void-and-cluster": ("void-and-cluster", {}),
    "self-similar": ("self-similar", {}),
    "self-similar, no persistence rule": ("self-similar", {"lam0": 1e-9, "lam1": 1e-9,
                                                           "restarts": 0}),
    "self-similar, no hard core": ("self-similar", {"core0": 1e-9, "core_weight": 1e-9,
                                                    "restarts": 0}),
    "self-similar, no peak term": ("self-similar", {"peak_weight": 0.0, "restarts": 0}),
    "self-similar, one run": ("self-similar", {"restarts": 0}),
}


def white_noise(seed):
    ranks = np.random.default_rng(seed).permutation(256).reshape(16, 16)
    return ToneTexture.from_levels(levels_from_ranks(ranks, linear_ramp(8)), 8, "white-noise")


def summarise(tex):
    m = tm.measure(tex)
    tones = m["per_tone"]
    return {
        "persistence": m["persistence"],
        "min_tone_persistence": min(t["persistence"] for t in tones),
        "min_rho": min(t["rho"] for t in tones if t["rho"] is not None),
        "max_peak": max(t["peak"] for t in tones if t["dots"] >= tm.GOAL_PEAK_MIN_DOTS),
        "goals_missed": sum(not g["met"] for g in tm.goals(m)),
        "rho": [t["rho"] for t in tones],
        "peak": [t["peak"] for t in tones],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--out", default="bench/results/texture_tradeoff")
    args = parser.parse_args()
    rows = []
    for seed in range(args.seeds):
        row = {"method": "white noise", "seed": seed, "seconds": 0.0}
        row.update(summarise(white_noise(seed)))
        rows.append(row)
        for name, (method, options) in VARIANTS.items():
            if method == "bayer" and seed:
                continue
            started = time.perf_counter()
            tex = ts.generate(method, 16, 8, seed=seed, progress=False, **options)
            row = {"method": name, "seed": seed,
                   "seconds": round(time.perf_counter() - started, 2),
                   "restarts": tex.restarts}
            row.update(summarise(tex))
            rows.append(row)
            print(f"{name:36s} seed {seed}: persistence {row['persistence']:.3f} "
                  f"min rho {row['min_rho']:.3f} max peak {row['max_peak']:.1f} "
                  f"missed {row['goals_missed']} ({row['seconds']} s)", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(rows, indent=2) + "\n")
    plot(rows, out.with_suffix(".png"))


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    names = list(dict.fromkeys(r["method"] for r in rows))
    for k, name in enumerate(names):
        sel = [r for r in rows if r["method"] == name]
        ax.scatter([r["persistence"] for r in sel], [r["min_rho"] for r in sel],
                   s=[20 + 6 * r["max_peak"] for r in sel], label=name, alpha=0.7,
                   marker="os^vDP*"[k % 7])
    ax.axhline(tm.GOAL_RHO, color="grey", lw=0.8, ls="--")
    ax.axvline(tm.GOAL_PERSISTENCE, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("persistence across a split (fraction of dots)")
    ax.set_ylabel("smallest rho over the tones")
    ax.set_title("16x16, 8 tones (marker area grows with the largest periodogram peak)")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
