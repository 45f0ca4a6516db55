"""Slope-limited relaxation ("thermal erosion") of a height grid.

Each sweep lets every pair of 4-neighbours whose height difference exceeds the
talus step T exchange a quarter of the excess, the higher cell giving it to the
lower one: Δh = ¼ · (|h_a − h_b| − T), computed from the previous sweep's
heights (Jacobi order), so each cell's update depends only on old values and any
thread order gives the same bits. Pairwise exchange conserves volume exactly
and never creates a new maximum or minimum.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel

__all__ = ["thermal_relax", "terrace"]


@helper()
def _exchange(d, step):
    """A quarter of the excess of the difference d over the talus step (0 within it)."""
    if abs(d) > step:
        return 0.25 * (d - math.copysign(step, d))
    return 0.0


@kernel(parallel=True)
def _relax_sweeps(a, b, step, iterations, tolerance):
    """Up to ``iterations`` + 1 Jacobi sweeps, alternating a → b → a …, until the largest excess of a
    neighbour difference over its talus step is at most ``tolerance``. Returns (sweeps done,
    converged, 0 if the result is in a else 1).

    ``step`` holds the talus step T per cell; a pair of neighbours uses the smaller of their two
    (the same for both, so the exchange stays pairwise and volume-conserving). Each sweep reads
    only the previous one's heights, so any thread order gives the same bits."""
    rows, cols = a.shape
    excess = np.zeros(rows)
    done = 0
    which = 0
    while True:
        src = a if which == 0 else b
        dst = b if which == 0 else a
        for i in prange(rows):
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
