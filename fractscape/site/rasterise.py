"""Rasterising site-frame geometry onto the grid (docs/site-frame.md)."""

from __future__ import annotations

import numpy as np

from .frame import SiteGrid
from ..kernels.polygon import polygon_inside_and_distance

__all__ = ["polygon_mask", "sample_nearest", "sample_bilinear"]


def polygon_mask(grid: SiteGrid, polygon, *, feather_m: float = 0.0, invert: bool = False) -> np.ndarray:
    """Weights in [0, 1] per cell for a polygon: 1 inside, fading to 0 over ``feather_m`` outside.

    Parameters
    ----------
    grid : SiteGrid
        The site frame.
    polygon : sequence of (float, float)
        The (x, y) vertices in site metres, closed automatically; parts of it outside the site
        count like any other (the distance is to the true outline).
    feather_m : float, optional
        The distance in metres over which the weight falls to 0 outside the polygon; 0 (the
        default): a hard 0/1 mask.
    invert : bool, optional
        Return 1 − w instead.

    Returns
    -------
    (rows, cols) float64 array
        The weights w: 1 for cell centres inside ``polygon`` (even-odd rule), falling linearly to
        0 over ``feather_m`` metres of distance to the outline outside it; 1 − w with ``invert``.

    Notes
    -----
    Outside, :math:`w = \\max(0, 1 - d / f)` with :math:`d` the distance in metres from the
    cell centre to the outline and :math:`f` = ``feather_m``
    (:func:`fractscape.kernels.polygon.polygon_inside_and_distance`).
    """
    inside, distance = polygon_inside_and_distance(grid.shape, grid.cell_size_m, polygon)
    weight = inside.astype(np.float64)
    if feather_m > 0:
        weight = np.where(inside, 1.0, np.clip(1.0 - distance / feather_m, 0.0, 1.0))
    return 1.0 - weight if invert else weight


def sample_nearest(grid: np.ndarray, x, y, cell: float) -> np.ndarray:
    """Value of the cell holding each site point (x east, y north, metres; row 0 north).

    Parameters
    ----------
    grid : (rows, cols) array
        The grid to sample, of any dtype.
    x, y : ndarray of float
        The points in site metres.
    cell : float
        Cell edge in metres.

    Returns
    -------
    ndarray of the grid's dtype, the shape of ``x`` and ``y``
        ``grid[row, col]`` of the cell holding each point; points outside the grid take the
        nearest edge cell's value (row and column are clipped).
    """
    rows, cols = grid.shape
    c = np.clip((x / cell).astype(np.int64), 0, cols - 1)
    r = np.clip(((rows * cell - y) / cell).astype(np.int64), 0, rows - 1)
    return grid[r, c]


def sample_bilinear(height: np.ndarray, x, y, cell: float) -> np.ndarray:
    """A grid's value at (x, y) site metres, bilinear between cell centres (clamped at the edges).

    Parameters
    ----------
    height : (rows, cols) float array
        The grid to sample (e.g. height in metres), values at cell centres.
    x, y : array_like of float
        The points in site metres (x east, y north).
    cell : float
        Cell edge in metres.

    Returns
    -------
    float array, the shape of ``x`` and ``y``
        The interpolated values.

    Notes
    -----
    With fractional column :math:`f_c = x/\\Delta - 0.5` clipped to [0, cols − 1] and row
    :math:`f_r = (rows \\, \\Delta - y)/\\Delta - 0.5` clipped to [0, rows − 1] (:math:`\\Delta`
    = ``cell``), corner cell :math:`(r_0, c_0)` their integer parts (at most rows − 2, cols − 2)
    and :math:`t_c, t_r` the remainders,

    .. math::

        v = (1 - t_r) \\big[(1 - t_c) h_{r_0 c_0} + t_c h_{r_0 c_1}\\big]
            + t_r \\big[(1 - t_c) h_{r_1 c_0} + t_c h_{r_1 c_1}\\big]

    with :math:`c_1 = c_0 + 1`, :math:`r_1 = r_0 + 1` (capped at the last column and row).
    """
    rows, cols = height.shape
    fc = np.clip(x / cell - 0.5, 0, cols - 1)
    fr = np.clip((rows * cell - y) / cell - 0.5, 0, rows - 1)
    c0 = np.minimum(fc.astype(np.int64), cols - 2 if cols > 1 else 0)
    r0 = np.minimum(fr.astype(np.int64), rows - 2 if rows > 1 else 0)
    c1, r1 = np.minimum(c0 + 1, cols - 1), np.minimum(r0 + 1, rows - 1)
    tc, tr = fc - c0, fr - r0
    top = height[r0, c0] * (1 - tc) + height[r0, c1] * tc
    bottom = height[r1, c0] * (1 - tc) + height[r1, c1] * tc
    return top * (1 - tr) + bottom * tr
