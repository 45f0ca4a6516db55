"""One closed line of a field's zero level set, traced on its own (the shoreline's loop).

Marching squares on a lattice of values z (point (i, j) at x = xs[j], y = ys[i]), the level line
at 0 between points with z > 0 ("above") and z ≤ 0, written as contourpy's serial generator
writes it (``contour_generator(xs, ys, z).lines(0.0)``, LineType.ChunkCombinedOffset), point for
point, so one line can be had without contouring the whole lattice (contourpy holds x and y
lattices, a cache and every line's points: 36 bytes a point and more):

* a line's points lie on the edges between an above point a and a below point b, at
  x = x_a·u + x_b·(1 − u), y = y_a·u + y_b·(1 − u), u = z_b / (z_b − z_a);
* it runs with the above side on its left (in index coordinates, x = column, y = row), from the
  first quad it passes in row-major order, whose right and lower edges it crosses (it cannot cross
  the upper or left one), and ends with its first point again;
* in a saddle quad (diagonal corners alike) the middle value 0.25·(z_ij + z_i,j+1 + z_i+1,j +
  z_i+1,j+1) decides: above 0, the above corners are joined through the middle.

``tests/test_water.py`` checks these bits against contourpy on random and shoreline fields.
"""

from __future__ import annotations

import numpy as np

from .._jit import helper, kernel

__all__ = ["level_lines_through_row"]


@helper()
def _edge_point(z, xs, ys, kind, i, j):
    """(x, y) where the level line crosses edge (kind, i, j): kind 0 joins (i, j) and (i, j + 1),
    kind 1 joins (i, j) and (i + 1, j)."""
    i1, j1 = (i, j + 1) if kind == 0 else (i + 1, j)
    if z[i, j] > 0.0:
        ia, ja, ib, jb = i, j, i1, j1
    else:
        ia, ja, ib, jb = i1, j1, i, j
    za, zb = z[ia, ja], z[ib, jb]
    u = (zb - 0.0) / (zb - za)
    return xs[ja] * u + xs[jb] * (1.0 - u), ys[ia] * u + ys[ib] * (1.0 - u)


@helper()
def _exit_edge(z, qi, qj, kind, ei, ej):
    """The edge by which the level line that enters quad (qi, qj) through edge (kind, ei, ej)
    leaves it, as (kind, i, j)."""
    a = z[qi, qj] > 0.0
    b = z[qi, qj + 1] > 0.0
    c = z[qi + 1, qj] > 0.0
    d = z[qi + 1, qj + 1] > 0.0
    # the quad's edges: 0 top (0, qi, qj), 1 bottom (0, qi + 1, qj), 2 left (1, qi, qj), 3 right (1, qi, qj + 1)
    entry = (0 if ei == qi else 1) if kind == 0 else (2 if ej == qj else 3)
    top, bottom, left, right = a != b, c != d, a != c, b != d
    if not (top and bottom and left and right):
        side = -1
        for k, crossed in enumerate((top, bottom, left, right)):
            if crossed and k != entry:
                side = k
    else:
        # a saddle: the line cuts off one corner of the entry edge, the below one if the middle is
        # above (the above corners are joined), else the above one
        middle = 0.25 * (((z[qi, qj] + z[qi, qj + 1]) + z[qi + 1, qj]) + z[qi + 1, qj + 1])
        cut_above = not (middle > 0.0)
        # the entry edge's two corners (0 TL, 1 TR, 2 BL, 3 BR) and whether each is above
        if entry == 0:
            first, second, first_above = 0, 1, a
        elif entry == 1:
            first, second, first_above = 2, 3, c
        elif entry == 2:
            first, second, first_above = 0, 2, a
        else:
            first, second, first_above = 1, 3, b
        corner = first if first_above == cut_above else second
        # the corner's other edge
        if corner == 0:
            side = 2 if entry == 0 else 0
        elif corner == 1:
            side = 3 if entry == 0 else 0
        elif corner == 2:
            side = 2 if entry == 1 else 1
        else:
            side = 3 if entry == 1 else 1
    if side == 0:
        return 0, qi, qj
    if side == 1:
        return 0, qi + 1, qj
    if side == 2:
        return 1, qi, qj
    return 1, qi, qj + 1


@helper()
def _across(kind, i, j, qi, qj):
    """The quad on the other side of edge (kind, i, j) from quad (qi, qj)."""
    if kind == 0:
        return (i - 1, j) if qi == i else (i, j)
    return (i, j - 1) if qj == j else (i, j)


@kernel()
def _walk(z, kind0, i0, j0, qi0, qj0, ray_row, ray_col0, marks):
    """Follow the line through edge (kind0, i0, j0) from quad (qi0, qj0) round to that edge again:
    (segments, first quad's row, col in row-major order), or (−1, 0, 0) if it does not close within
    the lattice's edges. Marks the edges of row ``ray_row`` from ``ray_col0`` east that it crosses."""
    limit = 2 * z.shape[0] * z.shape[1]
    kind, ei, ej, qi, qj = kind0, i0, j0, qi0, qj0
    mi, mj = qi, qj
    segments = 0
    while segments < limit:
        if kind == 0 and ei == ray_row and ej >= ray_col0:
            marks[ej] = True
        kind, ei, ej = _exit_edge(z, qi, qj, kind, ei, ej)
        segments += 1
        if kind == kind0 and ei == i0 and ej == j0:
            return segments, mi, mj
        qi, qj = _across(kind, ei, ej, qi, qj)
        if qi < 0 or qj < 0 or qi > z.shape[0] - 2 or qj > z.shape[1] - 2:
            return -1, 0, 0
        if qi < mi or (qi == mi and qj < mj):
            mi, mj = qi, qj
    return -1, 0, 0


@kernel()
def _write(z, xs, ys, mi, mj, out):
    """The line whose first quad is (mi, mj), from its first point to that point again, into ``out``;
    returns its signed (shoelace) area, positive counter-clockwise in (x, y)."""
    if z[mi + 1, mj + 1] > 0.0:
        kind0, i0, j0 = 0, mi + 1, mj           # the lower edge, then the right one
    else:
        kind0, i0, j0 = 1, mi, mj + 1           # the right edge, then the lower one
    out[0, 0], out[0, 1] = _edge_point(z, xs, ys, kind0, i0, j0)
    kind, ei, ej, qi, qj = kind0, i0, j0, mi, mj
    twice_area = 0.0
    for k in range(1, out.shape[0]):
        kind, ei, ej = _exit_edge(z, qi, qj, kind, ei, ej)
        out[k, 0], out[k, 1] = _edge_point(z, xs, ys, kind, ei, ej)
        twice_area += out[k - 1, 0] * out[k, 1] - out[k, 0] * out[k - 1, 1]
        qi, qj = _across(kind, ei, ej, qi, qj)
    return 0.5 * twice_area


def level_lines_through_row(z: np.ndarray, xs: np.ndarray, ys: np.ndarray, row: int, col: int):
    """The closed lines of {z = 0} that cross row ``row`` east of column ``col``, outermost first.

    Parameters
    ----------
    z : (rows, cols) float64 array
        Values on the lattice, point (i, j) at x = ``xs[j]``, y = ``ys[i]``; the line separates
        z > 0 ("above") from z ≤ 0. Must be above 0 all round its border, so that every line closes.
    xs : (cols,) float64 array
        x of the lattice columns, metres.
    ys : (rows,) float64 array
        y of the lattice rows, metres.
    row : int
        Lattice row the lines must cross, 0 ≤ ``row`` < rows.
    col : int
        First column of the search, 0 ≤ ``col`` < cols: only crossings of ``row`` between columns
        ``col`` … cols − 1 count.

    Yields
    ------
    line : (n + 1, 2) float64 array
        One closed line as contourpy writes it, in (xs, ys) metres, its first point repeated at its
        end. Lines come the outermost (nearest the east edge) first; each is traced when asked for.
    area : float
        Its signed (shoelace) area in (x, y) units², positive counter-clockwise.

    Raises
    ------
    ValueError
        If the lattice is smaller than 2 × 2 points, ``xs`` or ``ys`` does not match it, or
        (``row``, ``col``) is not on it; if the border is not above 0; or if a line fails to close
        (which a lattice with such a border cannot give). Being a generator, it raises when
        iteration starts.

    Notes
    -----
    Marching squares as contourpy's serial generator writes ``contour_generator(xs, ys,
    z).lines(0.0)`` (LineType.ChunkCombinedOffset), point for point; see the module docstring.
    """
    z = np.ascontiguousarray(z, dtype=np.float64)
    xs, ys = np.ascontiguousarray(xs, dtype=np.float64), np.ascontiguousarray(ys, dtype=np.float64)
    n_rows, n_cols = z.shape
    if not (n_rows >= 2 and n_cols >= 2 and xs.shape == (n_cols,) and ys.shape == (n_rows,)
            and 0 <= row < n_rows and 0 <= col < n_cols):
        raise ValueError("need a lattice of at least 2 × 2 points, its xs and ys, and a point on it")
    if not (np.all(z[0] > 0.0) and np.all(z[-1] > 0.0) and np.all(z[:, 0] > 0.0) and np.all(z[:, -1] > 0.0)):
        raise ValueError("the lattice's border must lie above the level, so that every line closes")
    line = z[row]
    crossed = (line[:-1] > 0.0) != (line[1:] > 0.0)
    marks = np.zeros(n_cols, dtype=np.bool_)
    quad_row = min(row, n_rows - 2)
    for j in range(n_cols - 2, col - 1, -1):
        if not crossed[j] or marks[j]:
            continue
        segments, mi, mj = _walk(z, 0, row, j, quad_row, j, row, col, marks)
        if segments < 0:
            raise ValueError("a level line did not close")
        out = np.empty((segments + 1, 2))
        yield out, _write(z, xs, ys, mi, mj, out)
