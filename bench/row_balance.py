"""Does the Mandelbrot kernel keep every thread busy on uneven rows?

Numba's default threading layers (omp, workqueue) split a ``prange`` into one
contiguous block of iterations per thread. On a window whose northern rows
cross the set's boundary (up to N_max iterations per pixel) and whose southern
rows lie far outside (a few iterations), a contiguous split of rows gives one
thread nearly all the work. fractscape walks rows in an interleaved (Weyl)
order instead; this script measures both on the same grid, in the same run.

    python bench/row_balance.py [--threads 2] [--repeats 7] [--size 1920x1080] [--n-max 300]

It prints, per schedule, the share of the total iteration count that each
thread's block holds (computed from the per-pixel counts, exact) and the median
wall time, with the speed-up over one thread.
"""

from __future__ import annotations

import argparse

import numpy as np

from _timing import median_s

from fractscape import _jit
from fractscape.kernels.escape_time import escape_time, interleaved_row_order, pixel_to_complex

# South half: the period-3 bulb at -0.12 + 0.74i, inside the set but not covered by
# the cardioid/bulb shortcut, so N_max iterations a pixel, and its boundary. North
# half: far outside the set, a few iterations a pixel.
ASYMMETRIC = dict(centre=(-0.2, 0.9), width=1.2)


def work_per_row(shape, window, n_max):
    """Iterations the kernel performs on each row (shortcut points cost none)."""
    counts = escape_time(shape, n_max=n_max, smooth=False, **window)
    rows, cols = shape
    r, c = np.mgrid[0:rows, 0:cols]
    x, y = pixel_to_complex(r.astype(float), c.astype(float), rows, cols, *window["centre"], window["width"])
    xq = x - 0.25
    q = xq * xq + y * y
    shortcut = (q * (q + xq) <= 0.25 * y * y) | ((x + 1.0) ** 2 + y * y <= 0.0625)
    return np.where(shortcut, 0.0, counts).sum(axis=1)


def block_shares(order, row_cost, threads):
    blocks = np.array_split(order, threads)
    work = np.array([row_cost[b].sum() for b in blocks])
    return work / work.sum()




def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=_jit.max_threads())
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--n-max", type=int, default=300)
    args = parser.parse_args()
    if not 1 <= args.threads <= _jit.max_threads():
        parser.error(f"--threads must be between 1 and {_jit.max_threads()} (NUMBA_NUM_THREADS)")
    cols, rows = (int(v) for v in args.size.lower().split("x"))
    shape = (rows, cols)
    row_cost = work_per_row(shape, ASYMMETRIC, args.n_max)
    north = row_cost[: rows // 2].sum() / row_cost.sum()
    print(f"grid {cols}×{rows}, N_max {args.n_max}, window centre {ASYMMETRIC['centre']}, "
          f"width {ASYMMETRIC['width']}: north half holds {100 * north:.1f} % of the iterations")
    orders = {"contiguous": np.arange(rows), "interleaved": interleaved_row_order(rows)}

    _jit.set_threads(1)
    base = median_s(lambda: escape_time(shape, n_max=args.n_max, smooth=True, **ASYMMETRIC), args.repeats)
    print(f"1 thread: {base * 1e3:.1f} ms (median of {args.repeats})")
    _jit.set_threads(args.threads)
    for name, order in orders.items():
        shares = block_shares(order, row_cost, args.threads)
        t = median_s(lambda: escape_time(shape, n_max=args.n_max, smooth=True, row_order=name, **ASYMMETRIC),
                        args.repeats)
        print(f"{name:>11}, {args.threads} threads: work per thread "
              f"{' / '.join(f'{100 * s:.1f} %' for s in shares)}; {t * 1e3:.1f} ms, "
              f"speed-up {base / t:.2f}× over 1 thread (layer {_jit.threading_layer()})")


if __name__ == "__main__":
    main()
