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


def shorelines(targets, seeds, roughness_m: float = 1.8) -> None:
    print(f"roughness {roughness_m} m:")
    print("| target D | measured D (min–max) | field H | box range m |")
    print("|---|---|---|---|")
    for target in targets:
        runs = [fractal_shoreline(OUTLINE, dimension=target, roughness_m=roughness_m, seed=s, stream=0,
                                  site_size_m=(80, 60), detail_m=0.125, edge_margin_m=0.75) for s in seeds]
        d = [r.dimension for r in runs]
        h = [r.hurst for r in runs]
        box = runs[0].box_px[0] * runs[0].pixel_m, runs[0].box_px[1] * runs[0].pixel_m
        print(f"| {target} | {min(d):.3f}–{max(d):.3f} | {min(h):.2f} … {max(h):.2f} | {box[0]:.2f}–{box[1]:.1f} |")


def ripple_hurst(levels: int = 8, seeds=(1, 2, 3)) -> None:
    size = (1 << levels) + 1
    pick = np.linspace(0, size - 1, 64).astype(np.int64)
    for h in (0.5, 0.65, 0.8):
        rs, vg = [], []
        for seed in seeds:
            f = midpoint_fbm(levels, hurst=h, seed=seed)
            inc = np.concatenate([np.diff(f[pick, :], axis=1), np.diff(f[:, pick], axis=0).T])
            rs.append(rescaled_range_hurst(inc).hurst)
            vg.append(hurst_from_variogram(f).hurst)
        print(f"B_H target H {h}: R/S calibrated {min(rs):.3f}–{max(rs):.3f}, variogram {min(vg):.3f}–{max(vg):.3f} "
              f"({size}² field, seeds {seeds[0]}–{seeds[-1]})")


if __name__ == "__main__":
    quick = "--quick" in sys.argv[1:]
    shorelines((1.2, 1.5) if quick else (1.2, 1.3, 1.5, 1.7), (1,) if quick else (1, 2, 3))
    if not quick:
        shorelines((1.5, 1.7), (1, 2, 3), roughness_m=4.5)
        ripple_hurst()
