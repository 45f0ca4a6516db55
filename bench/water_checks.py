"""Reproduce the water figures quoted in docs/water.md.

    python bench/water_checks.py            # everything below
    python bench/water_checks.py --quick    # one seed, two targets
    python bench/water_checks.py --timings  # only the cost of the R/S calibration and the nominal-H table

Prints: shorelines for targets × seeds as the water stage makes them (``fit_shoreline``, default
roughness, 0.5 m cells) around two outlines; D against the field's H at a fixed band (the two
regimes of the construction); B_H's Hurst by R/S and variogram at its nominal H; what the
calibration tables cost.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fractscape.analysis.dimension import hurst_from_variogram  # noqa: E402
from fractscape.analysis.hurst import rescaled_range_hurst  # noqa: E402
from fractscape.kernels.diamond_square import midpoint_fbm  # noqa: E402
from fractscape.water.shoreline import (DIMENSION_TOLERANCE, fit_shoreline, fractal_shoreline,  # noqa: E402
                                  polygon_area, shoreline_detail)

#: a 700 m² pentagon on an 80 × 60 m site, and community C's 24 m pond on its 160 × 140 m site
OUTLINES = {
    "pentagon 700 m²": (np.array([[15, 15], [40, 12], [45, 30], [30, 42], [12, 35]], dtype=float), (80, 60)),
    "community C pond": (np.array([[102, 70], [98.5, 78.5], [90, 82], [81.5, 78.5], [78, 70], [81.5, 61.5],
                                   [90, 58], [98.5, 61.5]], dtype=float), (160, 140)),
    "U, 6 m arms": (np.array([[5, 5], [35, 5], [35, 25], [29, 25], [29, 10], [11, 10], [11, 25], [5, 25]],
                             dtype=float), (40, 30)),
}
CELL_M = 0.5


def shorelines(targets, seeds) -> None:
    print("| outline | target D | measured D (min–max) | met | band w m | field H | realisation | outline cover "
          "| water / outline area | vertices | s each |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, (outline, site) in OUTLINES.items():
        for target in targets:
            t0 = time.perf_counter()
            runs = [fit_shoreline(outline, dimension=target, roughness_m=None, seed=s, stream=0, site_size_m=site,
                                  cell_size_m=CELL_M, edge_margin_m=1.5 * CELL_M) for s in seeds]
            each = (time.perf_counter() - t0) / len(runs)
            d = [r.dimension for r in runs]
            met = sum(abs(x - target) <= DIMENSION_TOLERANCE for x in d)
            w = [r.half_width_m for r in runs]
            h = [r.hurst for r in runs]
            cover = [r.outline_cover for r in runs]
            grow = [r.area_m2 / abs(polygon_area(outline)) for r in runs]
            print(f"| {name} | {target} | {min(d):.3f}–{max(d):.3f} | {met}/{len(runs)} | {min(w):.1f}–{max(w):.1f} "
                  f"| {min(h):.2f} … {max(h):.2f} | {max(r.realisation for r in runs)} "
                  f"| {min(cover):.2f}–{max(cover):.2f} | {min(grow):.2f}–{max(grow):.2f} "
                  f"| {int(np.median([len(r.polygon) for r in runs]))} | {each:.2f} |", flush=True)
    r = runs[0]
    print(f"(box range {r.box_px[0]}–{r.box_px[1]} px of {r.pixels}: "
          f"{r.box_px[0] * r.pixel_m:.2f}–{r.box_px[1] * r.pixel_m:.1f} m for the last row)")


def dimension_against_hurst(seeds=(1, 2, 3)) -> None:
    """One attempt per H (a target of (3 − H)/2 starts there), band w = half the equivalent radius,
    lattice an eighth of a cell: D(H) for the critical loop."""
    outline, site = OUTLINES["pentagon 700 m²"]
    radius = math.sqrt(abs(polygon_area(outline)) / math.pi)
    print(f"D against the field's H (band w = {0.5 * radius:.1f} m, lattice {shoreline_detail(1.7, CELL_M)} m):")
    for h in (0.8, 0.6, 0.4, 0.2, 0.0, -0.5, -1.0, -2.0, -3.0):
        d = [fractal_shoreline(outline, dimension=(3.0 - h) / 2.0, roughness_m=0.5 * radius, seed=s, stream=0,
                               site_size_m=site, detail_m=shoreline_detail(1.7, CELL_M), edge_margin_m=0.75,
                               max_iterations=1).dimension for s in seeds]
        print(f"  H {h:5.2f}: D {np.mean(d):.3f} (seeds {min(d):.3f}–{max(d):.3f}); Kondev–Henley (3 − H)/2 = "
              f"{min(1.75, (3.0 - h) / 2.0):.3f}" + ("" if h >= 0 else " (H < 0: percolation hull 7/4)"), flush=True)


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


def timings() -> None:
    import time

    from fractscape.analysis.hurst import _compute_calibration_table, default_windows
    from fractscape.water.stage import _effective_hurst_table

    t0 = time.perf_counter()
    _compute_calibration_table(128, 512, tuple(int(w) for w in default_windows(512)))
    t1 = time.perf_counter()
    _effective_hurst_table(9, "standard")
    t2 = time.perf_counter()
    print(f"R/S calibration table (128 × 512, as the stage on a 257–513² field): {t1 - t0:.1f} s; "
          f"effective-H table of the midpoint generator (513², 18 × 4 fields): {t2 - t1:.1f} s")


if __name__ == "__main__":
    if "--timings" in sys.argv[1:]:
        timings()
        sys.exit(0)
    quick = "--quick" in sys.argv[1:]
    shorelines((1.2, 1.5) if quick else (1.2, 1.3, 1.5, 1.6, 1.7), (1,) if quick else (1, 2, 3, 4, 5, 6))
    if not quick:
        dimension_against_hurst()
        ripple_hurst()
        timings()
