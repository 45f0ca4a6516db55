"""Tiles: the block of a site grid a kernel call computes (plain Python, shared by the wrappers)."""

from __future__ import annotations

__all__ = ["resolve_tile"]


def resolve_tile(shape, tile) -> tuple[int, int, int, int]:
    """(row0, col0, rows, cols) of ``tile`` in a grid of ``shape``; the whole grid for None.

    Parameters
    ----------
    shape : (int, int)
        (rows, cols) of the whole grid.
    tile : (int, int, int, int) or None
        (row0, col0, rows, cols) of the block; None for the whole grid.

    Returns
    -------
    (int, int, int, int)
        (row0, col0, rows, cols) of the block as ints; (0, 0, rows, cols) of ``shape`` for None.

    Raises
    ------
    ValueError
        When the tile is empty (rows or cols < 1) or does not fit in the grid (row0 or col0 < 0,
        or it reaches past the grid's last row or column).
    """
    rows_total, cols_total = (int(v) for v in shape)
    row0, col0, rows, cols = (int(v) for v in tile) if tile is not None else (0, 0, rows_total, cols_total)
    if not (0 <= row0 and 0 <= col0 and rows >= 1 and cols >= 1
            and row0 + rows <= rows_total and col0 + cols <= cols_total):
        raise ValueError(f"tile {tile} does not fit in grid {tuple(shape)}")
    return row0, col0, rows, cols
