"""Blocks of cells for the raster writers' encoders (docs/performance-history.md, "Raster writers").

An encoder that turns a float64 grid into 8- or 16-bit values works on one block at a time, so it
holds its result and a block's temporaries instead of whole-grid float64 ones. Each value depends
on its own cell (or, for row-wise work, its own row), so the bytes do not depend on the block size.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BLOCK_CELLS", "cell_slices", "row_slices", "by_cell"]

#: cells per block: a (16384, 4) float64 temporary is 512 KiB, small enough to stay in cache
BLOCK_CELLS = 1 << 14


def cell_slices(n_cells: int, block_cells: int = BLOCK_CELLS):
    """Slices of ``block_cells`` consecutive cells (the last one shorter) covering 0 … ``n_cells``.

    Parameters
    ----------
    n_cells : int
        Cells to cover.
    block_cells : int, optional
        Cells per slice, ≥ 1.

    Yields
    ------
    slice
        ``slice(start, min(start + block_cells, n_cells))`` for start = 0, block_cells, …

    Raises
    ------
    ValueError
        If ``block_cells`` < 1 (when iteration starts: this is a generator).
    """
    if block_cells < 1:
        raise ValueError(f"block_cells must be ≥ 1, got {block_cells}")
    for start in range(0, n_cells, block_cells):
        yield slice(start, min(start + block_cells, n_cells))


def row_slices(rows: int, cells_per_row: int, block_cells: int = BLOCK_CELLS):
    """Slices of whole rows, about ``block_cells`` cells each (at least one row), covering 0 … ``rows``.

    Parameters
    ----------
    rows : int
        Rows to cover.
    cells_per_row : int
        Cells in each row (e.g. the grid's columns).
    block_cells : int, optional
        About how many cells a slice's rows hold.

    Returns
    -------
    generator of slice
        :func:`cell_slices` over rows, ``max(1, block_cells // cells_per_row)`` rows each.
    """
    return cell_slices(rows, max(1, block_cells // max(cells_per_row, 1)))


def by_cell(values: np.ndarray) -> np.ndarray:
    """``values`` as (cells, channels), the last axis being the channels: a view, copied only if it
    must be.

    Parameters
    ----------
    values : ndarray
        Any shape (..., channels).

    Returns
    -------
    (cells, channels) ndarray
        ``values`` reshaped, cells the product of all axes but the last (a 1-D array is one
        cell, a 0-d one a (1, 1) array).
    """
    channels = values.shape[-1] if values.ndim else 1
    return values.reshape(int(np.prod(values.shape[:-1], dtype=np.int64)), channels)
