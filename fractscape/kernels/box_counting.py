"""Box counting on binary grids (paper eq. (13), steps (1)–(2)).

Boxes of edge d cells tile the grid from its (0, 0) corner; boxes on the far
edges may be partial, as in porespy's ``metrics.boxcount``. Two modes:

* ``occupied`` (mode 0): boxes holding at least one set cell. A filled square
  gives 2, a rasterised curve its own dimension.
* ``boundary`` (mode 1): boxes holding both set and unset cells, porespy's count;
  it measures the boundary of a region rather than the region. On a pixel grid an
  edge that runs along a box border lies in no box, so boxes of a few cells
  undercount (a digital circle reads 0.90 at 4–64 cells, 0.93 at 8–128); porespy
  starts its sizes at 10 cells.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._jit import kernel

__all__ = ["MODES", "box_counts"]

MODES = ("occupied", "boundary")


@kernel(parallel=True)
def _box_counts_kernel(mask, sizes, mode, counts):
    rows, cols = mask.shape
    for s in range(sizes.size):
        d = sizes[s]
        n_box_rows = (rows + d - 1) // d
        n_box_cols = (cols + d - 1) // d
        per_row = np.zeros(n_box_rows, dtype=np.int64)
        for bi in prange(n_box_rows):
            found = 0
            for bj in range(n_box_cols):
                any_set = False
                all_set = True
                for i in range(bi * d, min(rows, bi * d + d)):
                    for j in range(bj * d, min(cols, bj * d + d)):
                        if mask[i, j]:
                            any_set = True
                        else:
                            all_set = False
                    if any_set and not all_set:
                        break
                if mode == 0:
                    found += 1 if any_set else 0
                else:
                    found += 1 if (any_set and not all_set) else 0
            per_row[bi] = found
        counts[s] = per_row.sum()


def box_counts(mask: np.ndarray, sizes, *, mode: str = "occupied") -> np.ndarray:
    """N(δ): the number of boxes of each edge in ``sizes`` (cells) that count in ``mode``.

    Parameters
    ----------
    mask : ndarray of bool, shape (rows, cols)
    sizes : sequence of int ≥ 1, box edges in cells
    mode : {"occupied", "boundary"}

    Returns
    -------
    ndarray of int64, one count per size
    """
    mask = np.ascontiguousarray(mask, dtype=np.bool_)
    sizes = np.asarray(sizes, dtype=np.int64)
    if mask.ndim != 2 or mask.size == 0:
        raise ValueError("mask must be a non-empty 2-D array")
    if sizes.ndim != 1 or sizes.size == 0 or sizes.min() < 1:
        raise ValueError("sizes must be a non-empty list of integers ≥ 1")
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    counts = np.zeros(sizes.size, dtype=np.int64)
    _box_counts_kernel(mask, sizes, MODES.index(mode), counts)
    return counts
