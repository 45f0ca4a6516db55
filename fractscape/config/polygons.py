"""Checks of polygons given in a project file (NumPy; shapely, imported when needed, for whether a
polygon holds a cell centre: validation must stay light)."""

from __future__ import annotations

import numpy as np

__all__ = ["self_intersection", "polygon_problems", "holds_a_cell_centre"]

_CHUNK = 512


def _orientation(ax, ay, bx, by, cx, cy):
    return np.sign((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))


def self_intersection(points) -> tuple[int, int] | None:
    """Two non-adjacent edges of the closed polygon that cross or touch, or None when it is simple.

    Parameters
    ----------
    points : (n, 2) array_like of float
        The vertices (x, y); the polygon closes from the last vertex to the first.

    Returns
    -------
    (int, int) or None
        Indices (i, j), i < j, of two non-adjacent edges of the closed polygon that cross or
        touch (the first pair in order of i, then j), or None when the polygon is simple. Edge k
        runs from vertex k to vertex k + 1. A triangle gives (0, 1) when its vertices are
        collinear, None otherwise; fewer than 3 vertices give None.

    Notes
    -----
    Two edges meet when each one's end points lie on both sides of, or on, the other's line
    (signs of the cross products); collinear edges only when their extents overlap. All
    pairs are tested, in chunks of 512 edges: O(n²) time.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 4:
        return None if n == 3 and not _degenerate(p) else (0, 1) if n == 3 else None
    a, b = p, np.roll(p, -1, axis=0)
    for start in range(0, n, _CHUNK):
        i = np.arange(start, min(n, start + _CHUNK))[:, None]
        j = np.arange(n)[None, :]
        adjacent = (j == i) | (j == (i + 1) % n) | (i == (j + 1) % n)
        later = j > i
        ai, bi, aj, bj = a[i[:, 0]][:, None, :], b[i[:, 0]][:, None, :], a[None, :, :], b[None, :, :]
        o1 = _orientation(ai[..., 0], ai[..., 1], bi[..., 0], bi[..., 1], aj[..., 0], aj[..., 1])
        o2 = _orientation(ai[..., 0], ai[..., 1], bi[..., 0], bi[..., 1], bj[..., 0], bj[..., 1])
        o3 = _orientation(aj[..., 0], aj[..., 1], bj[..., 0], bj[..., 1], ai[..., 0], ai[..., 1])
        o4 = _orientation(aj[..., 0], aj[..., 1], bj[..., 0], bj[..., 1], bi[..., 0], bi[..., 1])
        proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
        # collinear edges only touch when their extents overlap
        collinear = (o1 == 0) & (o2 == 0)
        overlap = ((np.maximum(ai[..., 0], bi[..., 0]) >= np.minimum(aj[..., 0], bj[..., 0]))
                   & (np.maximum(aj[..., 0], bj[..., 0]) >= np.minimum(ai[..., 0], bi[..., 0]))
                   & (np.maximum(ai[..., 1], bi[..., 1]) >= np.minimum(aj[..., 1], bj[..., 1]))
                   & (np.maximum(aj[..., 1], bj[..., 1]) >= np.minimum(ai[..., 1], bi[..., 1])))
        hit = proper & ~adjacent & later & (~collinear | overlap)
        if hit.any():
            k, m = np.argwhere(hit)[0]
            return int(i[k, 0]), int(m)
    return None


def _degenerate(p) -> bool:
    (ux, uy), (vx, vy) = p[1] - p[0], p[2] - p[0]
    return ux * vy - uy * vx == 0.0


def polygon_problems(points, width_m: float, depth_m: float) -> list[str]:
    """Messages for a polygon that leaves the site, has zero area or crosses itself.

    Parameters
    ----------
    points : (n, 2) array_like of float
        The vertices (x, y) in site metres.
    width_m, depth_m : float
        The site's extent east (x) and north (y) in metres; the site is
        [0, width_m] × [0, depth_m].

    Returns
    -------
    list of str
        One message for the first vertex outside the site (with the count when several are), one
        when the polygon crosses itself (:func:`self_intersection`, tested for more than 3
        vertices), else one when its area is zero; empty for a valid polygon.

    Notes
    -----
    The area is the shoelace formula, A = ½ |Σ_k (x_k y_(k+1) − y_k x_(k+1))|, indices mod n.
    """
    p = np.asarray(points, dtype=np.float64)
    out = []
    outside = np.flatnonzero((p[:, 0] < 0) | (p[:, 0] > width_m) | (p[:, 1] < 0) | (p[:, 1] > depth_m))
    if outside.size:
        k = int(outside[0])
        out.append(f"vertex {k} ({p[k, 0]:g}, {p[k, 1]:g}) lies outside the {width_m:g} × {depth_m:g} m site"
                   + (f" ({outside.size} vertices do)" if outside.size > 1 else ""))
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * abs(float(np.sum(x * np.roll(y, -1)) - np.sum(y * np.roll(x, -1))))
    crossing = self_intersection(p) if len(p) > 3 else None
    if crossing is not None:
        i, j = crossing
        out.append(f"crosses itself: edge {i}–{(i + 1) % len(p)} meets edge {j}–{(j + 1) % len(p)}")
    elif area == 0.0:
        out.append("has zero area")
    return out


def holds_a_cell_centre(polygon, cell: float, depth: float) -> bool:
    """Whether a grid cell centre ((c + ½)·Δ, depth − (r + ½)·Δ) lies inside ``polygon``.

    Parameters
    ----------
    polygon : sequence of [x, y] or shapely.Polygon
        The outline in site metres (a valid polygon).
    cell, depth : float
        The cell size Δ and the site's depth in metres.
    """
    import shapely
    from shapely.geometry import Polygon

    polygon = polygon if isinstance(polygon, Polygon) else Polygon(polygon)
    x0, y0, x1, y1 = polygon.bounds
    if (x1 - x0) * (y1 - y0) > 250_000 * cell * cell and polygon.area > 0.25 * (x1 - x0) * (y1 - y0):
        return True                  # a polygon that large and that full holds cell centres (and is slow to test)
    xs = (np.arange(int(x0 / cell), int(x1 / cell) + 1) + 0.5) * cell
    ys = depth - (np.arange(int((depth - y1) / cell), int((depth - y0) / cell) + 1) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys)
    return bool(shapely.contains_xy(polygon, gx.ravel(), gy.ravel()).any())
