"""Reproduce the water figures quoted in docs/water.md.

    python bench/water_checks.py            # everything below
    python bench/water_checks.py --quick    # one seed, two targets
    python bench/water_checks.py --timings  # only the cost of the R/S calibration and the nominal-H table

Prints: shoreline targets × seeds at two roughnesses; the ceiling at a finer lattice (detail
cell/8); the Koch-type prototype docs/water.md mentions; B_H's Hurst by R/S and variogram at its
nominal H; what the calibration tables cost.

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


def finer_lattice() -> None:
    """The ceiling for D = 1.7 at detail cell/8 (lattice twice as fine, wider box range)."""
    for detail in (0.125, 0.0625):
        runs = [fractal_shoreline(OUTLINE, dimension=1.7, roughness_m=4.5, seed=s, stream=0, site_size_m=(80, 60),
                                  detail_m=detail, edge_margin_m=0.75) for s in (1, 2, 3)]
        d = [r.dimension for r in runs]
        print(f"target 1.7, roughness 4.5 m, detail {detail} m ({runs[0].pixels} px, boxes {runs[0].box_px}): "
              f"D {min(d):.3f}–{max(d):.3f}")


def koch_prototype(levels: int = 4) -> None:
    """A Koch-type replacement (spike angle θ from D = ln 4 / ln(2 + 2cos θ)) on a 24-gon, measured alike;
    with 30 % of the spikes pointing inward it is no longer simple."""
    import math

    import shapely

    from fractscape._rng import uniform_py
    from fractscape.shoreline import shoreline_dimension

    t = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    circle = np.stack([30 + 12 * np.cos(t), 30 + 12 * np.sin(t)], 1)
    for target in (1.5, 1.6, 1.7):
        c = 4 ** (1 / target) / 2 - 1
        theta = math.acos(c)
        for inward in (0.0, 0.3):
            pts = circle
            for level in range(levels):
                a, b = pts, np.roll(pts, -1, axis=0)
                d = b - a
                length = np.hypot(d[:, 0], d[:, 1])[:, None]
                tangent = d / length
                normal = np.stack([tangent[:, 1], -tangent[:, 0]], 1)
                sign = np.array([-1.0 if uniform_py(1, level, i, 0) < inward else 1.0 for i in range(len(a))])[:, None]
                s = 1 / (2 + 2 * c)
                p1 = a + d * s
                apex = p1 + (tangent * math.cos(theta) + normal * sign * math.sin(theta)) * (length * s)
                pts = np.stack([a, p1, apex, b - d * s], 1).reshape(-1, 2)
            dim, _ = shoreline_dimension(pts, pixels=1024, box_px=(4, 128))
            print(f"Koch prototype D {target}, {int(100 * inward)} % inward: measured {dim:.3f}, "
                  f"simple {shapely.LinearRing(pts).is_simple}")


def timings() -> None:
    import time

    from fractscape.analysis.hurst import _compute_calibration_table, default_windows
    from fractscape.stages.water import _effective_hurst_table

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
    shorelines((1.2, 1.5) if quick else (1.2, 1.3, 1.5, 1.7), (1,) if quick else (1, 2, 3))
    if not quick:
        shorelines((1.5, 1.7), (1, 2, 3), roughness_m=4.5)
        finer_lattice()
        koch_prototype()
        ripple_hurst()
        timings()
