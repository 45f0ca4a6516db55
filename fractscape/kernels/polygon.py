"""Polygons on the grid: inside test and distance to the outline, per cell centre."""

from __future__ import annotations

import math

import numpy as np

from .._jit import helper, kernel

__all__ = ["polygon_inside_and_distance", "edge_code_dtype", "polygon_nearest_edges", "polygon_signed_distance"]


@helper()
def _edge_distance2(px, py, ax, ay, bx, by):
    """Squared distance from (px, py) to the segment (ax, ay)–(bx, by)."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / length2))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


@helper()
def _crosses(px, py, ax, ay, bx, by):
    """Whether the ray from (px, py) towards +x crosses the edge (ax, ay)–(bx, by) (even-odd rule)."""
    if (ay > py) != (by > py):
        x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
        return px < x_cross
    return False


@helper()
def _inside_and_nearest(xs, ys, px, py):
    """(inside by the even-odd rule, squared distance to the nearest edge, that edge's index k,
    the first of equally near ones) of point (px, py) and the closed polyline (xs, ys)."""
    n = xs.size
    crossing = False
    best = math.inf
    nearest = 0
    for k in range(n):
        ax, ay = xs[k], ys[k]
        bx, by = xs[(k + 1) % n], ys[(k + 1) % n]
        if _crosses(px, py, ax, ay, bx, by):
            crossing = not crossing
        d2 = _edge_distance2(px, py, ax, ay, bx, by)
        if d2 < best:
            best = d2
            nearest = k
    return crossing, best, nearest


@kernel()
def _polygon_kernel(xs, ys, depth, cell, inside, distance):
    """Even-odd inside test and exact distance to the closed polyline (xs, ys), per cell centre."""
    rows, cols = inside.shape
    for r in range(rows):
        py = depth - (r + 0.5) * cell
        for c in range(cols):
            crossing, best, _ = _inside_and_nearest(xs, ys, (c + 0.5) * cell, py)
            inside[r, c] = crossing
            distance[r, c] = math.sqrt(best)


@kernel()
def _nearest_edge_kernel(xs, ys, depth, cell, row0, col0, codes):
    """codes[r, c] = 2·k + inside for the cell centre (row0 + r, col0 + c), k its nearest edge."""
    rows, cols = codes.shape
    for r in range(rows):
        py = depth - (row0 + r + 0.5) * cell
        for c in range(cols):
            crossing, _, nearest = _inside_and_nearest(xs, ys, (col0 + c + 0.5) * cell, py)
            codes[r, c] = 2 * nearest + (1 if crossing else 0)


@kernel()
def _signed_distance_kernel(codes, xs, ys, depth, cell, row0, col0, out):
    """out[r, c] = ±(the distance from cell centre (row0 + r, col0 + c) to its nearest edge), minus inside.

    Serial: one evaluation a cell, called on blocks of a few rows at a time, where starting a
    parallel region would cost more than the block (milliseconds on a busy machine)."""
    rows, cols = out.shape
    n = xs.size
    for r in range(rows):
        py = depth - (row0 + r + 0.5) * cell
        for c in range(cols):
            px = (col0 + c + 0.5) * cell
            code = np.int64(codes[r, c])
            k = code >> 1
            j = (k + 1) % n
            d = math.sqrt(_edge_distance2(px, py, xs[k], ys[k], xs[j], ys[j]))
            out[r, c] = -d if code & 1 else d


def _vertices(polygon) -> tuple[np.ndarray, np.ndarray]:
    points = np.asarray(polygon, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 3:
        raise ValueError("a polygon needs at least 3 (x, y) vertices")
    return np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])


def polygon_inside_and_distance(shape, cell_size_m: float, polygon) -> tuple[np.ndarray, np.ndarray]:
    """(inside: bool grid, distance to the outline in metres) for a polygon in site metres.

    Parameters
    ----------
    shape : (int, int)
        (rows, cols) of the site grid; cell centres as in docs/site-frame.md.
    cell_size_m : float
        Cell edge, metres.
    polygon : (n, 2) array of float
        Vertices (x, y) in site metres, n ≥ 3; edge k runs from vertex k to vertex k + 1 (mod n).

    Returns
    -------
    inside : (rows, cols) bool array
        Whether each cell centre lies inside, by the even-odd rule.
    distance : (rows, cols) float64 array
        Exact distance from each cell centre to the outline, metres.

    Raises
    ------
    ValueError
        If ``polygon`` is not an array of at least 3 (x, y) vertices.

    Notes
    -----
    Cost: rows × cols × vertices.
    """
    xs, ys = _vertices(polygon)
    rows, cols = shape
    inside = np.empty(shape, dtype=np.bool_)
    distance = np.empty(shape, dtype=np.float64)
    _polygon_kernel(xs, ys, rows * cell_size_m, float(cell_size_m), inside, distance)
    return inside, distance


def edge_code_dtype(vertices: int) -> np.dtype:
    """The smallest unsigned integer type that holds the codes 2·k + 1 of ``vertices`` edges.

    Parameters
    ----------
    vertices : int
        Vertices (and edges) of the polygon.

    Returns
    -------
    numpy.dtype
        uint8 for 2·vertices ≤ 2⁸, uint16 for 2·vertices ≤ 2¹⁶, else uint32.
    """
    return np.dtype(np.uint8 if 2 * vertices <= 1 << 8 else np.uint16 if 2 * vertices <= 1 << 16 else np.uint32)


def polygon_nearest_edges(shape, cell_size_m: float, polygon, *, tile=None) -> np.ndarray:
    """The polygon's nearest edge and the inside test per cell centre, packed in one small integer.

    Parameters
    ----------
    shape : (rows, cols) of the whole grid (cell centres as in docs/site-frame.md)
    polygon : (n, 2) float64, site metres; edge k runs from vertex k to vertex k + 1 (mod n)
    tile : (row0, col0, rows, cols), optional
        Only this block; equal to the same block of the whole grid.

    Returns
    -------
    ndarray of :func:`edge_code_dtype` (uint8 up to 128 vertices), the tile's shape:
    2·k + inside, k the edge nearest the centre (the first of equals).

    Notes
    -----
    The codes hold ``polygon_inside_and_distance`` in 1–4 bytes a cell instead of 9: the distance is
    the nearest edge's, and :func:`polygon_signed_distance` recomputes it from that edge alone with
    the same arithmetic, so it gets the same bits (tested) at 1/n of the cost.
    """
    from ._tile import resolve_tile

    xs, ys = _vertices(polygon)
    row0, col0, rows, cols = resolve_tile(shape, tile)
    codes = np.empty((rows, cols), dtype=edge_code_dtype(xs.size))
    _nearest_edge_kernel(xs, ys, int(shape[0]) * cell_size_m, float(cell_size_m), row0, col0, codes)
    return codes


def polygon_signed_distance(codes: np.ndarray, cell_size_m: float, polygon, *, rows_total: int,
                            origin: tuple[int, int] = (0, 0), out: np.ndarray | None = None) -> np.ndarray:
    """The signed distance to the polygon (negative inside), metres, from :func:`polygon_nearest_edges`.

    Parameters
    ----------
    codes : (rows, cols) array of :func:`edge_code_dtype`
        A block of :func:`polygon_nearest_edges`'s codes.
    cell_size_m : float
        Cell edge, metres.
    polygon : (n, 2) array of float
        The polygon the codes were made for, site metres.
    rows_total : int
        Rows of the whole grid.
    origin : (int, int), optional
        (row0, col0) of the block's first cell in the whole grid.
    out : (rows, cols) float64 array, optional
        Where to write the result.

    Returns
    -------
    (rows, cols) float64 array
        ``out`` if given: −distance inside and distance outside of
        ``polygon_inside_and_distance`` there, bit for bit.

    Raises
    ------
    ValueError
        If ``polygon`` has fewer than 3 (x, y) vertices, or ``out`` is not float64 of the shape
        of ``codes``.
    """
    xs, ys = _vertices(polygon)
    if out is None:
        out = np.empty(codes.shape, dtype=np.float64)
    elif out.shape != codes.shape or out.dtype != np.float64:
        raise ValueError(f"out: expected float64 of shape {codes.shape}, got {out.dtype} {out.shape}")
    _signed_distance_kernel(codes, xs, ys, int(rows_total) * cell_size_m, float(cell_size_m), int(origin[0]),
                            int(origin[1]), out)
    return out
