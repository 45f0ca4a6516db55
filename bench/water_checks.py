"""Reproduce the water figures quoted in docs/water.md.

    python bench/water_checks.py            # shoreline targets × seeds, B_H's Hurst by R/S and variogram
    python bench/water_checks.py --quick    # one seed, two targets

Shorelines around a 700 m² pond outline (roughness 1.8 m) on a 0.5 m grid (detail 0.125 m).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fractscape.analysis.dimension import hurst_from_variogram  # noqa: E402
from fractscape.analysis.hurst import rescaled_range_hurst  # noqa: E402
from fractscape.kernels.diamond_square import midpoint_fbm  # noqa: E402
from fractscape.shoreline import fractal_shoreline  # noqa: E402

OUTLINE = np.array([[15, 15], [40, 12], [45, 30], [30, 42], [12, 35]], dtype=float)


def shorelines(targets, seeds) -> None:
    print("| target D | measured D (min–max) | field H | box range m |")
    print("|---|---|---|---|")
    for target in targets:
        runs = [fractal_shoreline(OUTLINE, dimension=target, roughness_m=1.8, seed=s, stream=0,
                                  site_size_m=(80, 60), detail_m=0.125) for s in seeds]
        d = [r.dimension for r in runs]
        h = [r.hurst for r in runs]
        box = runs[0].box_px[0] * runs[0].pixel_m, runs[0].box_px[1] * runs[0].pixel_m
        print(f"| {target} | {min(d):.3f}–{max(d):.3f} | {min(h):.2f} … {max(h):.2f} | {box[0]:.2f}–{box[1]:.1f} |")


def ripple_hurst(levels: int = 8) -> None:
    size = (1 << levels) + 1
    pick = np.linspace(0, size - 1, 64).astype(np.int64)
    for h in (0.5, 0.65, 0.8):
        f = midpoint_fbm(levels, hurst=h, seed=3)
        inc = np.concatenate([np.diff(f[pick, :], axis=1), np.diff(f[:, pick], axis=0).T])
        e = rescaled_range_hurst(inc)
        print(f"B_H target H {h}: R/S calibrated {e.hurst:.3f} (raw {e.raw_hurst:.3f}), "
              f"variogram {hurst_from_variogram(f).hurst:.3f}  ({size}² field)")


if __name__ == "__main__":
    quick = "--quick" in sys.argv[1:]
    shorelines((1.2, 1.5) if quick else (1.2, 1.3, 1.5, 1.7), (1,) if quick else (1, 2, 3))
    if not quick:
        ripple_hurst()
