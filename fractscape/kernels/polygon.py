"""Polygons on the grid: inside test and distance to the outline, per cell centre."""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import kernel


@kernel(parallel=True)
def _polygon_kernel(xs, ys, depth, cell, inside, distance):
    """Even-odd inside test and exact distance to the closed polyline (xs, ys), per cell centre."""
    rows, cols = inside.shape
    n = xs.size
    for r in prange(rows):
        py = depth - (r + 0.5) * cell
        for c in range(cols):
            px = (c + 0.5) * cell
            crossing = False
            best = math.inf
            for k in range(n):
                ax, ay = xs[k], ys[k]
                bx, by = xs[(k + 1) % n], ys[(k + 1) % n]
                if (ay > py) != (by > py):
                    x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
                    if px < x_cross:
                        crossing = not crossing
                dx, dy = bx - ax, by - ay
                length2 = dx * dx + dy * dy
                t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / length2))
                ex, ey = ax + t * dx - px, ay + t * dy - py
                best = min(best, ex * ex + ey * ey)
            inside[r, c] = crossing
            distance[r, c] = math.sqrt(best)


def polygon_inside_and_distance(shape, cell_size_m: float, polygon) -> tuple[np.ndarray, np.ndarray]:
    """(inside: bool grid, distance to the outline in metres) for a polygon in site metres.

    ``shape`` is (rows, cols) of the site grid; cell centres as in docs/site-frame.md.
    Cost: rows × cols × vertices.
    """
    points = np.asarray(polygon, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 3:
        raise ValueError("a polygon needs at least 3 (x, y) vertices")
    rows, cols = shape
    inside = np.empty(shape, dtype=np.bool_)
    distance = np.empty(shape, dtype=np.float64)
    _polygon_kernel(np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1]),
                    rows * cell_size_m, float(cell_size_m), inside, distance)
    return inside, distance
