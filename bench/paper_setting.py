"""Terrain kernels at the paper's setting: 1920×1080 cells, N_max = 300 (Table 3).

    python bench/paper_setting.py [--repeats 11]
    python bench/paper_setting.py --quick        # a 480×270 grid, one repeat (the test's smoke run)

Times escape time (integer and smooth counts), eq. (5) and eq. (6) slope on
one thread and on all threads, in the same run, and prints medians. The paper
reports 1.2 s single-threaded and 0.72–0.78 s with OpenMP on a 12-core
i7-12700K; it does not give its window of the complex plane, so the whole set
(centre −0.75, width 3) is used here. `fractscape bench` (a later issue)
replaces this script.
"""

from __future__ import annotations

import argparse

from _timing import median_s

from fractscape import _jit
from fractscape.kernels.escape_time import elevation_from_counts, escape_time
from fractscape.analysis.dimension import box_counting_dimension, hurst_from_variogram, local_dimension_map
from fractscape.kernels.diamond_square import diamond_square
from fractscape.kernels.noise import fractal_noise
from fractscape.kernels.relax import thermal_relax
from fractscape.kernels.slope import slope_deg

SHAPE = (1080, 1920)
QUICK_SHAPE = (270, 480)
_shape = [SHAPE]


def shape() -> tuple[int, int]:
    """The grid of this run (the paper's, or the quick run's)."""
    return _shape[0]
WINDOW = dict(centre=(-0.75, 0.0), width=3.0)
N_MAX = 300




def terrain_height():
    counts = escape_time(shape(), n_max=N_MAX, smooth=True, **WINDOW)
    return elevation_from_counts(counts, n_max=N_MAX, h_min=0.3, h_max=3.0)


def terrain(smooth):
    counts = escape_time(shape(), n_max=N_MAX, smooth=smooth, **WINDOW)
    height = elevation_from_counts(counts, n_max=N_MAX, h_min=0.3, h_max=3.0)
    return slope_deg(height, 0.5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--quick", action="store_true", help="a 480×270 grid and one repeat: a smoke run")
    args = parser.parse_args()
    if args.quick:
        _shape[0], args.repeats = QUICK_SHAPE, 1
    grid = shape()
    cases = {
        "escape time, integer N": lambda: escape_time(grid, n_max=N_MAX, smooth=False, **WINDOW),
        "escape time, smooth": lambda: escape_time(grid, n_max=N_MAX, smooth=True, **WINDOW),
        "slope eq. (6)": (lambda h=terrain(True): slope_deg(h, 0.5)),
        "terrain (smooth + eq. (5) + eq. (6))": lambda: terrain(True),
        "perlin fBm, 8 octaves, λ 100 cells": lambda: fractal_noise(grid, cell_size_m=1.0, wavelength_m=100.0,
                                                                   seed=1, octaves=8),
        "simplex ridged, 8 octaves": lambda: fractal_noise(grid, cell_size_m=1.0, wavelength_m=100.0, seed=1,
                                                           octaves=8, basis="simplex", fractal="ridged"),
        "diamond-square, λ 256 cells": lambda: diamond_square(grid, cell_size_m=1.0, wavelength_m=256.0,
                                                              roughness=0.6, seed=1),
        "thermal relaxation, 50 sweeps": (lambda h=terrain_height(): thermal_relax(
            h, cell_size_m=0.5, talus_deg=30.0, iterations=50)),
        "box counting (occupied, 8 sizes)": (lambda m=terrain_height() > 1.0: box_counting_dimension(m)),
        "variogram H (global)": (lambda h=terrain_height(): hurst_from_variogram(h)),
        "local D map (32-cell windows)": (lambda h=terrain_height(): local_dimension_map(h)),
    }
    threads = sorted({1, _jit.max_threads()})
    print(f"{grid[1]}×{grid[0]}, N_max {N_MAX}, window {WINDOW}; median of {args.repeats} (ms)")
    print(f"{'case':<40}" + "".join(f"{f'{n} thr':>10}" for n in threads) + f"{'ratio':>8}")
    for name, fn in cases.items():
        times = []
        for n in threads:
            _jit.set_threads(n)
            times.append(median_s(fn, args.repeats))
        ratio = times[0] / times[-1]
        print(f"{name:<40}" + "".join(f"{t * 1e3:10.1f}" for t in times) + f"{ratio:8.2f}")
    print(f"threading layer: {_jit.threading_layer()}")


if __name__ == "__main__":
    main()
