"""Drawing line segments into binary images (plant silhouettes for box counting)."""

from __future__ import annotations

import math

from .._jit import kernel

__all__ = ["draw_lines"]


@kernel()
def draw_lines(mask, x0, y0, x1, y1):
    """Set every pixel that the segments (x0, y0)–(x1, y1) pass through (pixel units, x = column).

    Parameters
    ----------
    mask : (rows, cols) bool array
        The image; set pixels are made True in place, the others left as they are.
    x0, y0, x1, y1 : (n,) float64 arrays
        Segment ends in pixel units: x the column, y the row (pixel (r, c) spans
        r ≤ y < r + 1, c ≤ x < c + 1).

    Returns
    -------
    None
        The pixels are set in ``mask``.

    Notes
    -----
    Samples each segment at half-pixel steps, so a line is 8-connected and never has gaps;
    points outside the image are skipped.
    """
    rows, cols = mask.shape
    for k in range(x0.size):
        dx = x1[k] - x0[k]
        dy = y1[k] - y0[k]
        steps = int(math.ceil(2.0 * max(abs(dx), abs(dy)))) + 1
        for s in range(steps + 1):
            t = s / steps
            c = int(math.floor(x0[k] + t * dx))
            r = int(math.floor(y0[k] + t * dy))
            if 0 <= r < rows and 0 <= c < cols:
                mask[r, c] = True
