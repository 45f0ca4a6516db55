"""Slow, obviously right twins of the kernels, for comparison on small grids."""

from __future__ import annotations

import math

import numpy as np

from fractscape.kernels.escape_time import pixel_to_complex


def escape_counts(shape, *, centre, width, n_max, smooth=False, bailout_radius=2.0):
    """Eq. (1)–(4) by the book: complex arithmetic, no cardioid shortcut."""
    rows, cols = shape
    out = np.empty(shape)
    for r in range(rows):
        for c in range(cols):
            x, y = pixel_to_complex(r, c, rows, cols, centre[0], centre[1], width)
            point = complex(x, y)
            z = 0j
            value = float(n_max)
            for n in range(1, n_max + 1):
                z = z * z + point
                if abs(z) ** 2 > bailout_radius ** 2:
                    value = float(n)
                    if smooth:
                        value = min(max(n + 1 - math.log2(math.log2(abs(z))), 0.0), float(n_max))
                    break
            out[r, c] = value
    return out


def slope_deg(height, cell):
    """Eq. (6) with numpy.gradient (central inside, one-sided at the edges)."""
    gy, gx = np.gradient(np.asarray(height, float), cell, cell)
    return np.degrees(np.arctan(np.hypot(gx, gy)))
