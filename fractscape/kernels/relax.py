"""Slope limits on a height grid: the exact slope-limited envelope, and thermal erosion.

**Envelope** (:func:`slope_envelope`, used by zone shaping). The lower envelope of h is the highest
surface under h whose every step between 8-neighbours u, v stays within a talus step w_uv:

.. math:: L(x) = \\min_y \\big(h(y) + d_w(x, y)\\big)

with d_w the least sum of steps over a path of 8-neighbour moves from y to x; the upper envelope
is U(h) = −L(−h), the lowest surface over h within the same steps. Both are computed exactly by
one Dijkstra search from every cell at once (the lowest settled first), O(n log n) for n cells;
nothing iterates until it "converges". L only cuts, U only fills, and their mean (L + U)/2 (the
default, ``balanced``) obeys the same steps and moves ground both ways, as thermal erosion does.
Where h already obeys them, all three return h exactly.

**Thermal erosion** (:func:`thermal_relax`, the terrain's ``post: thermal`` operation). Each sweep lets every pair of 4-neighbours whose height difference exceeds the
talus step T exchange a quarter of the excess, the higher cell giving it to the
lower one: Δh = ¼ · (|h_a − h_b| − T), computed from the previous sweep's
heights (Jacobi order), so each cell's update depends only on old values and any
thread order gives the same bits. Pairwise exchange conserves volume exactly
and never creates a new maximum or minimum.
"""

from __future__ import annotations

import math

import numpy as np
from .._jit import helper, kernel
from .heap import sift_down, sift_up

__all__ = ["ENVELOPE_MODES", "slope_envelope", "envelope_steps", "thermal_relax", "terrace"]

#: what :func:`slope_envelope` may return: the lower envelope (cut only), the upper (fill only),
#: or their mean
ENVELOPE_MODES = ("balanced", "cut", "fill")
#: the step of an interior cell as a share of tan(talus) · Δ (see :func:`envelope_steps`)
INTERIOR_SHARE = math.cos(math.pi / 8.0)
#: on the grid's edge rows and columns (one-sided differences across, central along)
EDGE_SHARE = math.sqrt(2.0 / 3.0)
#: on its four corners (one-sided differences both ways)
CORNER_SHARE = 1.0 / math.sqrt(2.0)


@kernel()
def _lower_envelope(dist, step, cols):
    """Overwrite ``dist`` (n,) with its lower envelope under the 8-neighbour steps.

    ``step`` (rows, cols) is the step per cell for a unit move; a move between 4-neighbours u, v may
    climb min(step_u, step_v), a diagonal one √2 · the least step of the 2 × 2 block it crosses.
    Dijkstra from every node at once (each starts at its own height, the lowest settles first):
    when a node settles its value is final, and each neighbour is lowered to it plus the step
    between them where that is lower."""
    n = dist.shape[0]
    rows = n // cols
    heap = np.arange(n).astype(np.int32)
    where = np.arange(n).astype(np.int32)
    for i in range((n >> 1) - 1, -1, -1):
        sift_down(heap, where, dist, i, n)
    size = n
    root2 = math.sqrt(2.0)
    while size > 0:
        u = heap[0]
        size -= 1
        where[u] = -2
        if size > 0:
            heap[0] = heap[size]
            where[heap[0]] = 0
            sift_down(heap, where, dist, 0, size)
        r, c = divmod(u, cols)
        du = dist[u]
        su = step[r, c]
        for dr in range(-1, 2):
            rv = r + dr
            if rv < 0 or rv >= rows:
                continue
            for dc in range(-1, 2):
                cv = c + dc
                if (dr == 0 and dc == 0) or cv < 0 or cv >= cols:
                    continue
                v = rv * cols + cv
                if where[v] == -2:
                    continue
                if dr == 0 or dc == 0:
                    w = min(su, step[rv, cv])
                else:
                    w = root2 * min(min(su, step[rv, cv]), min(step[r, cv], step[rv, c]))
                nd = du + w
                if nd < dist[v]:
                    dist[v] = nd
                    sift_up(heap, where, dist, where[v])


def envelope_steps(talus_deg, shape, cell_size_m: float) -> np.ndarray:
    """The step per cell that keeps eq. (6)'s slope within ``talus_deg`` (:func:`slope_envelope`).

    Parameters
    ----------
    talus_deg : float or (rows, cols) array of float
        Slope limit in degrees, in (0, 90), one or per cell.
    shape : (int, int)
        The grid's shape.
    cell_size_m : float
        Cell edge Δ, metres.

    Returns
    -------
    (rows, cols) float64 array
        The step s·Δ for a move of one cell, metres.

    Notes
    -----
    With t = tan(talus), a move between 4-neighbours may climb s·Δ and a diagonal one s·√2·Δ (the
    least s of the 2 × 2 block it crosses). On an interior cell eq. (6) takes central differences,
    and the largest gradient those constraints allow is a vertex of the octagon
    |g_x|, |g_y| ≤ s, |g_x ± g_y| ≤ √2·s: |g| = s·√(1 + (√2 − 1)²) = s / cos(π/8). So
    s = t·cos(π/8) ≈ 0.924·t (a 4-neighbour stencil needs t/√2 ≈ 0.707·t, and leaves facets along
    the axes). On the edge rows and columns eq. (6) is one-sided across the edge, where the bound is
    √(3/2)·s, so s = t·√(2/3) there; on the four corners it is one-sided both ways (√2·s), so
    s = t/√2.
    """
    talus = np.broadcast_to(np.asarray(talus_deg, dtype=np.float64), shape)
    if not np.all((talus > 0.0) & (talus < 90.0)):
        raise ValueError(f"talus_deg must be in (0, 90), got {talus_deg!r}")
    share = np.full(shape, INTERIOR_SHARE)
    share[0, :] = share[-1, :] = EDGE_SHARE
    share[:, 0] = share[:, -1] = EDGE_SHARE
    share[0, 0] = share[0, -1] = share[-1, 0] = share[-1, -1] = CORNER_SHARE
    return np.ascontiguousarray(np.tan(np.radians(talus)) * cell_size_m * share)


def slope_envelope(height: np.ndarray, *, cell_size_m: float, talus_deg, mode: str = "balanced"
                   ) -> tuple[np.ndarray, int]:
    """The slope-limited envelope of ``height``: eq. (6)'s slope within ``talus_deg`` everywhere, exactly.

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights h in metres; left unchanged.
    cell_size_m : float
        Cell edge Δ, metres.
    talus_deg : float or (rows, cols) array of float
        Slope limit in degrees, in (0, 90): one angle or one per cell.
    mode : {"balanced", "cut", "fill"}
        ``cut``: the lower envelope L (highest surface under h within the limit); ``fill``: the upper
        envelope U (lowest surface over h); ``balanced``: (L + U)/2.

    Returns
    -------
    height : (rows, cols) float64 array
        The envelope, metres; h itself (bit for bit) where h already keeps the steps of
        :func:`envelope_steps`. Those are conservative: ground whose eq. (6) slope is within the
        limit can still be cut where a single step exceeds its share (cos(π/8) ≈ 0.924 of tan(limit)
        along an axis inside the grid, √(2/3) on the edges, 1/√2 at the corners).
    changed : int
        Cells whose height changed.

    Raises
    ------
    ValueError
        If a talus angle is not in (0, 90) or ``mode`` is unknown.

    Notes
    -----
    Exact (module docstring): one Dijkstra search per envelope, O(n log n), serial, and so the same
    bits for any thread count. The steps are :func:`envelope_steps`. A mean of two surfaces that
    keep the steps keeps them too: |g_u − g_v| ≤ (|L_u − L_v| + |U_u − U_v|)/2 ≤ w_uv.
    """
    if mode not in ENVELOPE_MODES:
        raise ValueError(f"mode must be one of {ENVELOPE_MODES}, got {mode!r}")
    h = np.ascontiguousarray(height, dtype=np.float64)
    step = envelope_steps(talus_deg, h.shape, cell_size_m)
    cols = h.shape[1]
    lower = upper = None
    if mode in ("balanced", "cut"):
        lower = h.ravel().copy()
        _lower_envelope(lower, step, cols)
        lower = lower.reshape(h.shape)
    if mode in ("balanced", "fill"):
        upper = -h.ravel()
        _lower_envelope(upper, step, cols)
        upper = -upper.reshape(h.shape)
    if mode == "cut":
        result = lower
    elif mode == "fill":
        result = upper
    else:
        result = 0.5 * (lower + upper)          # h + h = 2h exactly: untouched cells stay h
    return result, int(np.count_nonzero(result != h))


@helper()
def _exchange(d, step):
    """A quarter of the excess of the difference d over the talus step (0 within it)."""
    if abs(d) > step:
        return 0.25 * (d - math.copysign(step, d))
    return 0.0


@kernel()
def _relax_sweeps(a, b, step, iterations, tolerance):
    """Up to ``iterations`` + 1 Jacobi sweeps, alternating a → b → a …, until the largest excess of a
    neighbour difference over its talus step is at most ``tolerance``. Returns (sweeps done,
    converged, 0 if the result is in a else 1).

    ``step`` holds the talus step T per cell; a pair of neighbours uses the smaller of their two
    (the same for both, so the exchange stays pairwise and volume-conserving). Each sweep reads
    only the previous one's heights, so the result would not depend on a thread order; the sweeps
    run serially all the same: they are hundreds of passes over a small grid, and a parallel region
    per sweep costs more than the sweep (above all under the tbb layer)."""
    rows, cols = a.shape
    excess = np.zeros(rows)
    done = 0
    which = 0
    while True:
        src = a if which == 0 else b
        dst = b if which == 0 else a
        for i in range(rows):
            worst = 0.0
            for j in range(cols):
                h = src[i, j]
                t = step[i, j]
                change = 0.0
                if i > 0:
                    change += _exchange(src[i - 1, j] - h, min(t, step[i - 1, j]))
                if i < rows - 1:
                    d = src[i + 1, j] - h
                    pair = min(t, step[i + 1, j])
                    worst = max(worst, abs(d) - pair)
                    change += _exchange(d, pair)
                if j > 0:
                    change += _exchange(src[i, j - 1] - h, min(t, step[i, j - 1]))
                if j < cols - 1:
                    d = src[i, j + 1] - h
                    pair = min(t, step[i, j + 1])
                    worst = max(worst, abs(d) - pair)
                    change += _exchange(d, pair)
                dst[i, j] = h + change
            excess[i] = worst
        if excess.max() <= tolerance:       # measured on src: src is the answer
            return done, True, which
        if done == iterations:
            return done, False, which
        which = 1 - which
        done += 1


def thermal_relax(height: np.ndarray, *, cell_size_m: float, talus_deg, iterations: int,
                  tolerance_m: float = 1e-6) -> tuple[np.ndarray, int, bool]:
    """Relax ``height`` until no slope of eq. (6) exceeds ``talus_deg`` (or ``iterations`` sweeps).

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights in metres; left unchanged (the relaxation works on a copy).
    cell_size_m : float
        Cell edge Δ, metres.
    talus_deg : float or (rows, cols) array of float
        Slope limit in degrees, in (0, 90): one angle or a grid of them (a limit per cell: zones
        with their own slope limits; a pair of neighbours obeys the stricter of its two).
    iterations : int
        Most sweeps.
    tolerance_m : float, optional
        Stop once the largest excess of a neighbour difference over T is below this, metres.

    Returns
    -------
    height : (rows, cols) float64 array
        The relaxed height, metres.
    sweeps : int
        Sweeps done.
    converged : bool
        False when the sweeps ran out with some neighbour difference still above T + tolerance.

    Raises
    ------
    ValueError
        If a talus angle is not in (0, 90).

    Notes
    -----
    The talus step between 4-neighbours is T = tan(talus) · Δ / √2: with every neighbour
    difference ≤ T, both central differences of eq. (6) are ≤ T/Δ, so the slope is at most
    arctan(√2 · T/Δ) = talus.

    A tile needs a halo of ``iterations`` cells (each sweep reaches one cell further).
    """
    talus = np.asarray(talus_deg, dtype=np.float64)
    if not np.all((talus > 0.0) & (talus < 90.0)):
        raise ValueError(f"talus_deg must be in (0, 90), got {talus_deg!r}")
    a = np.ascontiguousarray(height, dtype=np.float64).copy()
    step = np.ascontiguousarray(np.broadcast_to(np.tan(np.radians(talus)) * cell_size_m / math.sqrt(2.0), a.shape))
    b = np.empty_like(a)
    done, converged, which = _relax_sweeps(a, b, step, int(iterations), float(tolerance_m))
    return (a if which == 0 else b), int(done), bool(converged)


def terrace(height: np.ndarray, *, base_m: float, step_m: float, riser: float) -> np.ndarray:
    """Terraces of height ``step_m`` above ``base_m``: flat treads, risers taking ``riser`` of each step.

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights h in metres.
    base_m : float
        Height the steps are counted from, metres: the treads lie at base_m + k·step_m.
    step_m : float
        Height of a step, metres, > 0.
    riser : float
        Share of each step the riser takes, in (0, 1].

    Returns
    -------
    (rows, cols) float64 array
        The terraced height, metres.

    Raises
    ------
    ValueError
        If ``step_m`` ≤ 0 or ``riser`` is not in (0, 1].

    Notes
    -----
    With q = (h − base)/step and t = q − ⌊q⌋, the height becomes
    base + step · (⌊q⌋ + clamp((t − (1 − riser)) / riser, 0, 1)), which is never above h, never
    below base, and the identity for riser = 1.
    """
    if not (step_m > 0 and 0 < riser <= 1):
        raise ValueError("need step_m > 0 and 0 < riser ≤ 1")
    q = (np.asarray(height, dtype=np.float64) - base_m) / step_m
    floor = np.floor(q)
    t = np.clip((q - floor - (1.0 - riser)) / riser, 0.0, 1.0)
    return base_m + step_m * (floor + t)
