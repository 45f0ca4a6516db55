"""Mandelbrot escape time on the site grid (paper II.B, eq. (1)–(4)).

The public entry point is :func:`escape_time`; ``_escape_time_kernel`` is the
private parallel kernel behind it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel
from ._tile import resolve_tile

__all__ = ["pixel_to_complex", "in_cardioid_or_bulb", "escape_count", "BLOCK", "TAIL", "STEPS", "ROWS_PER_TASK",
           "interleaved_row_order", "conjugate_rows", "escape_time", "elevation_from_counts"]


@helper()
def pixel_to_complex(row, col, rows, cols, centre_re, centre_im, width):
    """Complex coordinate of the centre of grid cell (row, col).

    Parameters
    ----------
    row, col : int
        The cell in the whole grid; row 0 is the north edge.
    rows, cols : int
        Size of the whole grid.
    centre_re, centre_im : float
        Centre ``centre_re + i·centre_im`` of the window of the complex plane.
    width : float
        Span of the window along the real axis.

    Returns
    -------
    re, im : float
        Real and imaginary parts of the cell centre.

    Notes
    -----
    Pixels are square, so the window's height is ``width · rows / cols``. The real axis
    grows east (with ``col``) and the imaginary axis grows north (against ``row``)::

        step = width / cols
        re   = centre_re + (col + 0.5 − cols / 2) · step
        im   = centre_im + (rows / 2 − row − 0.5) · step

    This one function is used by the kernel, the naive test twin and every
    baseline, so their counts can be compared exactly.
    """
    step = width / cols
    re = centre_re + (col + 0.5 - cols * 0.5) * step
    im = centre_im + (rows * 0.5 - row - 0.5) * step
    return re, im


@helper()
def in_cardioid_or_bulb(x, y):
    """True when c = x + iy lies in the main cardioid or the period-2 bulb.

    Parameters
    ----------
    x, y : float
        Real and imaginary parts of c.

    Returns
    -------
    bool
        Whether c is in the main cardioid or the period-2 bulb (and so inside the set).

    Notes
    -----
    Such points are inside the Mandelbrot set, so iterating them would cost
    N_max steps for a known answer. Cardioid: with q = (x − 1/4)² + y²,
    q·(q + x − 1/4) ≤ y²/4. Bulb: (x + 1)² + y² ≤ 1/16. Both tests are evaluated
    without a branch.
    """
    xq = x - 0.25
    q = xq * xq + y * y
    xb = x + 1.0
    # both tests without a branch, so the block loop's setup vectorises
    return (q * (q + xq) <= 0.25 * y * y) | (xb * xb + y * y <= 0.0625)


@helper()
def escape_count(x, y, n_max, bailout_sq, smooth):
    """Escape count of c = x + iy, eq. (1)–(4), z_0 = 0.

    Parameters
    ----------
    x, y : float
        Real and imaginary parts of c.
    n_max : int
        N_max, the most iterations.
    bailout_sq : float
        Squared escape radius (eq. (4): 4).
    smooth : bool
        Return the normalised (continuous) count ν instead of the integer n.

    Returns
    -------
    float
        n, or ν with ``smooth``, in [0, N_max]; N_max for points that never escape,
        including those of :func:`in_cardioid_or_bulb` (not iterated).

    Notes
    -----
    Iterates z_{n+1} = z_n² + c (eq. (2), (3)) and stops at the first n ≥ 1
    with |z_n|² > ``bailout_sq`` (eq. (4)), or at n = N_max. With ``smooth`` the count is
    ν = n + 1 − log₂(log₂|z_n|), clipped to [0, N_max].
    """
    if in_cardioid_or_bulb(x, y):
        return float(n_max)
    zr = 0.0
    zi = 0.0
    n = 0
    while n < n_max:
        zr_new = zr * zr - zi * zi + x      # eq. (2)
        zi = 2.0 * zr * zi + y              # eq. (3)
        zr = zr_new
        n += 1
        mag_sq = zr * zr + zi * zi          # eq. (4)
        if mag_sq > bailout_sq:
            if smooth:
                nu = n + 1.0 - math.log2(0.5 * math.log2(mag_sq))
                return min(max(nu, 0.0), float(n_max))
            return float(n)
    return float(n_max)


#: pixels iterated together (16, 24, 32, 64 with 8 or 16 steps between checks measured by
#: bench/block_size.py, docs/performance-history.md)
BLOCK = 32
#: when at most this many pixels of a block are still iterating, finish them one by one
TAIL = 4.0
#: iteration steps between two counts of the block's live pixels
STEPS = 8


@helper()
def _escape_block_row(out, r, row0, col0, rows_total, cols_total, centre_re, centre_im, width,
                      n_max, bailout_sq, smooth, zr, zi, cx, count):
    """One output row, BLOCK pixels at a time with a branch-free freeze-on-escape update.

    Every pixel of a block takes the same iteration steps. A step first tests z_n (eq. (4)),
    live = |z_n|² ≤ bailout, then z ← (z² + c if live else z) with a select and count += live:
    an escaped point keeps its z_n, so it stays escaped and stops counting, and the squares of
    the test are the ones the step needs. The loop body has no branch and no state but z and the
    count, which lets LLVM vectorise it; the counts are exactly those of :func:`escape_count`
    (tested). Points the cardioid/bulb shortcut decides are frozen at z = ∞ (no other z is infinite:
    the bailout's square is finite), which is how the output tells them apart.
    """
    cols = out.shape[1]
    _, y = pixel_to_complex(row0 + r, col0, rows_total, cols_total, centre_re, centre_im, width)
    for c0 in range(0, cols, BLOCK):
        m = min(BLOCK, cols - c0)
        left = 0.0
        for k in range(BLOCK):      # branch-free, so it vectorises like the steps
            x, _ = pixel_to_complex(row0 + r, col0 + c0 + min(k, m - 1), rows_total, cols_total,
                                    centre_re, centre_im, width)
            shortcut = in_cardioid_or_bulb(x, y)
            cx[k] = x
            count[k] = 0.0
            zr[k] = math.inf if shortcut else 0.0        # frozen: |z|² > bailout, never stepped
            zi[k] = 0.0
            left += 0.0 if shortcut else 1.0
        n = 0
        while n < n_max and left > TAIL:
            steps = min(STEPS, n_max - n)
            for _ in range(steps):
                for k in range(BLOCK):
                    a = zr[k]
                    b = zi[k]
                    aa = a * a
                    bb = b * b
                    live = aa + bb <= bailout_sq          # eq. (4) on z_n: escaped points stay frozen
                    t = aa - bb + cx[k]                   # eq. (2)
                    u = 2.0 * a * b + y                   # eq. (3)
                    count[k] += 1.0 if live else 0.0
                    zr[k] = t if live else a
                    zi[k] = u if live else b
            n += steps
            left = 0.0
            for k in range(BLOCK):
                left += 1.0 if zr[k] * zr[k] + zi[k] * zi[k] <= bailout_sq else 0.0
        if left > 0.0:
            # a few slow pixels left: finish them one by one instead of dragging the block along
            for k in range(BLOCK):
                a = zr[k]
                b = zi[k]
                if a * a + b * b <= bailout_sq:
                    steps = n
                    while steps < n_max:
                        t = a * a - b * b + cx[k]
                        b = 2.0 * a * b + y
                        a = t
                        steps += 1
                        count[k] += 1.0
                        if a * a + b * b > bailout_sq:
                            break
                    zr[k] = a
                    zi[k] = b
        if smooth:
            for k in range(m):
                mag_sq = zr[k] * zr[k] + zi[k] * zi[k]
                if zr[k] == math.inf or mag_sq <= bailout_sq:
                    out[r, c0 + k] = float(n_max)
                else:
                    out[r, c0 + k] = min(max(count[k] + 1.0 - math.log2(0.5 * math.log2(mag_sq)), 0.0),
                                         float(n_max))
        else:
            for k in range(m):
                mag_sq = zr[k] * zr[k] + zi[k] * zi[k]
                out[r, c0 + k] = float(n_max) if (zr[k] == math.inf) | (mag_sq <= bailout_sq) else count[k]


ROWS_PER_TASK = 4   # scratch is allocated once per task: per-row allocation serialises threads


@kernel(parallel=True)
def _escape_time_kernel(out, row_order, copy_to, row0, col0, rows_total, cols_total,
                        centre_re, centre_im, width, n_max, bailout_sq, smooth):
    """Rows ``row_order`` of the tile, each also written to row ``copy_to[r]`` where that is ≥ 0
    (its conjugate twin, :func:`conjugate_rows`), while the row is in cache."""
    n = row_order.size
    for task in prange((n + ROWS_PER_TASK - 1) // ROWS_PER_TASK):
        zr = np.empty(BLOCK)
        zi = np.empty(BLOCK)
        cx = np.empty(BLOCK)
        count = np.empty(BLOCK)
        for k in range(task * ROWS_PER_TASK, min(n, (task + 1) * ROWS_PER_TASK)):
            r = row_order[k]
            _escape_block_row(out, r, row0, col0, rows_total, cols_total, centre_re, centre_im,
                              width, n_max, bailout_sq, smooth, zr, zi, cx, count)
            if copy_to[r] >= 0:
                out[copy_to[r]] = out[r]


@kernel(parallel=True)
def _escape_time_scalar_kernel(out, row_order, copy_to, row0, col0, rows_total, cols_total,
                               centre_re, centre_im, width, n_max, bailout_sq, smooth):
    """The plain per-pixel loop (one :func:`escape_count` per pixel): the benchmark's reference."""
    cols = out.shape[1]
    for k in prange(row_order.size):
        r = row_order[k]
        for c in range(cols):
            x, y = pixel_to_complex(row0 + r, col0 + c, rows_total, cols_total,
                                    centre_re, centre_im, width)
            out[r, c] = escape_count(x, y, n_max, bailout_sq, smooth)
        if copy_to[r] >= 0:
            out[copy_to[r]] = out[r]


def interleaved_row_order(rows: int) -> np.ndarray:
    """A permutation of ``range(rows)`` that spreads any contiguous block evenly.

    Parameters
    ----------
    rows : int
        Number of rows.

    Returns
    -------
    (rows,) int64 array
        The row order k ↦ (k · g) mod rows; ``arange(rows)`` for rows ≤ 2.

    Notes
    -----
    Numba's default threading layers hand each thread one contiguous block of
    ``prange`` iterations. Mandelbrot rows differ in cost by orders of
    magnitude (rows through the set's boundary cost up to N_max per pixel,
    rows far outside a few), so contiguous row blocks leave threads idle. The
    kernel therefore walks rows in the order k ↦ (k · g) mod rows with g the
    integer nearest rows/φ (φ the golden ratio) that is coprime with rows: a
    Weyl sequence, so every block of k samples the whole image. The result does
    not depend on the order; see bench/row_balance.py for the measurement.
    """
    if rows <= 2:
        return np.arange(rows, dtype=np.int64)
    g = max(1, int(round(rows / 1.618033988749895)))
    while math.gcd(g, rows) != 1:
        g += 1
    return (np.arange(rows, dtype=np.int64) * g) % rows


def conjugate_rows(row0: int, rows: int, rows_total: int, cols_total: int, centre_im: float,
                   width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows to iterate, rows to copy, their sources), local to a tile of ``rows`` from ``row0``.

    Parameters
    ----------
    row0 : int
        First row of the tile in the whole grid.
    rows : int
        Rows of the tile.
    rows_total, cols_total : int
        Size of the whole grid.
    centre_im : float
        Imaginary part of the window's centre; only 0 gives conjugate pairs.
    width : float
        Span of the window along the real axis (:func:`pixel_to_complex`).

    Returns
    -------
    iterated : int64 array
        Tile rows (0 … rows − 1) to iterate.
    copies : int64 array
        Tile rows to copy instead of iterating (empty unless ``centre_im`` = 0).
    sources : int64 array
        For each of ``copies``, the tile row whose values it takes (its conjugate twin).

    Notes
    -----
    On a window symmetric about the real axis (``centre_im`` = 0), grid rows g and
    rows_total − 1 − g see conjugate points c and c̄ (:func:`pixel_to_complex`: their
    imaginary parts are exact negatives, since (rows/2 − g − ½) is exact). The orbit of c̄
    is the conjugate of c's step for step in float64, because IEEE rounding is symmetric in
    sign: z² + c̄ = conj(z² + c) exactly, so |z|² and every count (integer or smooth) are
    equal bit for bit. Of each such pair inside the tile only the northern row is iterated
    and the other is copied; on any other window every row is iterated. A tile computes the
    same values as the whole grid either way (the pairs it cannot see are iterated).
    """
    local = np.arange(rows, dtype=np.int64)
    if centre_im != 0.0:
        return local, local[:0], local[:0]
    mirror = rows_total - 1 - (row0 + local) - row0
    copy = (mirror >= 0) & (mirror < local)
    targets, sources = local[copy], mirror[copy]
    if targets.size:                                      # the arithmetic's premise, checked once
        _, y = pixel_to_complex(row0 + targets[0], 0, rows_total, cols_total, 0.0, centre_im, width)
        _, y_twin = pixel_to_complex(row0 + sources[0], 0, rows_total, cols_total, 0.0, centre_im, width)
        if y != -y_twin:
            return local, local[:0], local[:0]
    return local[~copy], targets, sources


def escape_time(shape: tuple[int, int], *, centre: tuple[float, float], width: float,
                n_max: int, smooth: bool = True, bailout_radius: float = 1024.0,
                tile: tuple[int, int, int, int] | None = None,
                row_order: str = "interleaved", vectorised: bool = True,
                mirror: bool = True) -> np.ndarray:
    """Escape counts N of every cell of a grid, eq. (1)–(4) of the paper.

    Parameters
    ----------
    shape : (rows, cols)
        Size of the whole site grid; row 0 is the north edge.
    centre, width
        Window of the complex plane (see :func:`pixel_to_complex`).
    n_max : int
        N_max ≥ 1.
    smooth : bool
        Continuous count ν with escape radius ``bailout_radius`` (no terraces)
        instead of the integer count with |z|² > 4.
    bailout_radius : float
        Escape radius for smooth counts (≥ 2; hundreds or more for continuity).
    tile : (row0, col0, rows, cols), optional
        Compute only this block of the grid; the result equals the same block
        of the whole grid bit for bit, so a large site can be split.
    row_order : {"interleaved", "contiguous"}
        Row schedule across threads (``contiguous`` only for benchmarks).
    vectorised : bool
        Iterate BLOCK pixels together (default); False runs the plain per-pixel loop,
        which gives the same counts and serves as the benchmark's reference.
    mirror : bool
        On a window centred on the real axis, iterate one row of each conjugate pair and
        copy it to the other (:func:`conjugate_rows`: the same bits, half the work). False
        iterates every row (the benchmark reports both).

    Returns
    -------
    counts : ndarray of float64, shape (rows, cols) or the tile's shape
        N in [0, N_max]; points inside the set (or not escaped by N_max) get N_max.

    Examples
    --------
    >>> counts = escape_time((3, 4), centre=(-0.75, 0.0), width=3.0, n_max=50, smooth=False)
    >>> counts.shape, float(counts.max()) <= 50
    ((3, 4), True)
    """
    rows_total, cols_total = (int(v) for v in shape)
    if rows_total < 1 or cols_total < 1:
        raise ValueError(f"shape must be positive, got {shape}")
    if not (isinstance(n_max, (int, np.integer)) and n_max >= 1):
        raise ValueError(f"n_max must be an integer ≥ 1, got {n_max!r}")
    if not (width > 0 and math.isfinite(width)):
        raise ValueError(f"width must be a positive finite number, got {width!r}")
    radius = float(bailout_radius) if smooth else 2.0
    if not (2.0 <= radius and math.isfinite(radius * radius)):
        raise ValueError(f"bailout_radius must be ≥ 2 and its square finite, got {bailout_radius!r}")
    row0, col0, rows, cols = resolve_tile(shape, tile)
    if row_order not in ("interleaved", "contiguous"):
        raise ValueError(f"row_order must be 'interleaved' or 'contiguous', got {row_order!r}")
    if mirror:
        iterated, copies, sources = conjugate_rows(row0, rows, rows_total, cols_total, float(centre[1]), float(width))
    else:
        iterated = np.arange(rows, dtype=np.int64)
        copies = sources = iterated[:0]
    order = iterated[interleaved_row_order(len(iterated))] if row_order == "interleaved" else iterated
    copy_to = np.full(rows, -1, dtype=np.int64)
    copy_to[sources] = copies
    out = np.empty((rows, cols), dtype=np.float64)
    run = _escape_time_kernel if vectorised else _escape_time_scalar_kernel
    run(out, np.ascontiguousarray(order), copy_to, int(row0), int(col0), rows_total, cols_total,
        float(centre[0]), float(centre[1]), float(width), int(n_max), radius * radius, bool(smooth))
    return out


def elevation_from_counts(counts: np.ndarray, *, n_max: int, h_min: float, h_max: float,
                          coefficient: float = 1.0, invert: bool = False) -> np.ndarray:
    """Elevation in metres from escape counts, eq. (5) of the paper.

    Parameters
    ----------
    counts : (rows, cols) array of float
        Escape counts N (:func:`escape_time`); any shape works.
    n_max : int
        N_max of the counts.
    h_min, h_max : float
        Lowest and highest elevation, metres; ``h_max`` > ``h_min``.
    coefficient : float, optional
        Relief multiplier k_e in (0, 1].
    invert : bool, optional
        Replace N by N_max − N.

    Returns
    -------
    (rows, cols) float64 array
        Elevation H in metres, of the shape of ``counts``.

    Raises
    ------
    ValueError
        If ``coefficient`` is not in (0, 1] or ``h_max`` ≤ ``h_min``.

    Notes
    -----
    H = H_min + k_e · (N / N_max) · (H_max − H_min), with the relief multiplier
    k_e ∈ (0, 1] (1 is eq. (5) as written). With ``invert`` N is replaced by
    N_max − N, so the set's interior becomes the lowest ground. Since
    0 ≤ N ≤ N_max (as :func:`escape_time` guarantees), H_min ≤ H ≤ H_max.
    """
    if not 0.0 < coefficient <= 1.0:
        raise ValueError(f"coefficient must be in (0, 1], got {coefficient!r}")
    if not h_max > h_min:
        raise ValueError(f"h_max must exceed h_min, got {h_min!r}, {h_max!r}")
    fraction = np.asarray(counts, dtype=np.float64) / float(n_max)
    if invert:
        fraction = 1.0 - fraction
    return h_min + coefficient * fraction * (h_max - h_min)
