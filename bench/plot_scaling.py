"""Draw the scaling curves of a `fractscape bench --scaling --json FILE` run into docs/.

    fractscape bench --scaling --json bench.json && python bench/plot_scaling.py bench.json

Writes docs/scaling.png: terrain time against pixel count on log–log axes with the
fitted exponent, and time per pixel (flat = linear scaling).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("json_file")
    parser.add_argument("--out", default=str(ROOT / "docs" / "scaling.png"))
    args = parser.parse_args()
    figures = json.loads(Path(args.json_file).read_text())
    points = figures["scaling"]["points"]
    pixels = np.array([p["pixels"] for p in points], dtype=float)
    seconds = np.array([p["median_s"] for p in points])
    m = figures["machine"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained", dpi=120)
    ax1.loglog(pixels, seconds * 1e3, "o-", label=f"measured (k = {figures['scaling']['exponent']:.2f})")
    ax1.loglog(pixels, seconds[1] * 1e3 * pixels / pixels[1], "--", color="0.6", label="linear (k = 1)")
    ax1.set_xlabel("pixels")
    ax1.set_ylabel("median time (ms)")
    ax1.legend()
    ax2.semilogx(pixels, [p["ns_per_pixel"] for p in points], "o-")
    ax2.set_ylim(bottom=0)
    ax2.set_xlabel("pixels")
    ax2.set_ylabel("ns per pixel")
    fig.suptitle(f"Smooth escape time, N_max {figures['settings']['n_max']}, {figures['settings']['threads']} threads — "
                 f"{m['cpu']}, {m['threading_layer']} layer", fontsize=9)
    fig.savefig(args.out, metadata={"Software": None})
    print(f"wrote {args.out}")
    site = figures.get("site_scaling")
    if site:                    # the whole pipeline against site area, with its stages
        out = Path(args.out).with_name(Path(args.out).stem + "_site.png")
        area = np.array([p["area_m2"] for p in site["points"]], dtype=float)
        fig, ax = plt.subplots(figsize=(6, 4), layout="constrained", dpi=120)
        ax.loglog(area, [p["median_s"] for p in site["points"]], "o-", color="black",
                  label=f"whole generate (k = {site['exponent']:.2f})")
        for stage in ("zones", "paths", "vegetation", "design checks", "terrain", "water"):
            ax.loglog(area, [max(1e-3, p["stages_s"].get(stage, 0.0)) for p in site["points"]], ".--", label=stage)
        ax.set_xlabel("site area (m², 0.5 m cells)")
        ax.set_ylabel("seconds")
        ax.legend(fontsize=7)
        fig.savefig(out, metadata={"Software": None})
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
