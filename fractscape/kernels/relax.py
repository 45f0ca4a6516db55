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

from .._jit import kernel


@kernel(parallel=True)
def _relax_sweep(src, dst, talus_step, excess_per_row):
    """One Jacobi sweep src → dst; also records, per row, the largest excess of src over T."""
    rows, cols = src.shape
    for i in prange(rows):
        worst = 0.0
        for j in range(cols):
            h = src[i, j]
            change = 0.0
            if i > 0:
                d = src[i - 1, j] - h
                if abs(d) > talus_step:
                    change += 0.25 * (d - math.copysign(talus_step, d))
            if i < rows - 1:
                d = src[i + 1, j] - h
                worst = max(worst, abs(d) - talus_step)
                if abs(d) > talus_step:
                    change += 0.25 * (d - math.copysign(talus_step, d))
            if j > 0:
                d = src[i, j - 1] - h
                if abs(d) > talus_step:
                    change += 0.25 * (d - math.copysign(talus_step, d))
            if j < cols - 1:
                d = src[i, j + 1] - h
                worst = max(worst, abs(d) - talus_step)
                if abs(d) > talus_step:
                    change += 0.25 * (d - math.copysign(talus_step, d))
            dst[i, j] = h + change
        excess_per_row[i] = worst


def thermal_relax(height: np.ndarray, *, cell_size_m: float, talus_deg: float, iterations: int,
                  tolerance_m: float = 1e-6) -> tuple[np.ndarray, int, bool]:
    """Relax ``height`` until no slope of eq. (6) exceeds ``talus_deg`` (or ``iterations`` sweeps).

    The talus step between 4-neighbours is T = tan(talus) · Δ / √2: with every
    neighbour difference ≤ T, both central differences of eq. (6) are ≤ T/Δ, so
    the slope is at most arctan(√2 · T/Δ) = talus. Stops once the largest excess
    over T is below ``tolerance_m``.

    Returns
    -------
    (relaxed height, sweeps done, converged): ``converged`` is False when the
    sweeps ran out with some neighbour difference still above T + tolerance.

    Notes
    -----
    A tile needs a halo of ``iterations`` cells (each sweep reaches one cell further).
    """
    if not 0.0 < talus_deg < 90.0:
        raise ValueError(f"talus_deg must be in (0, 90), got {talus_deg!r}")
    step = math.tan(math.radians(talus_deg)) * cell_size_m / math.sqrt(2.0)
    a = np.ascontiguousarray(height, dtype=np.float64).copy()
    b = np.empty_like(a)
    excess = np.zeros(a.shape[0])
    done = 0
    while True:
        _relax_sweep(a, b, step, excess)   # b = a relaxed once; excess measured on a
        if excess.max() <= tolerance_m:
            return a, done, True
        if done == iterations:
            return a, done, False
        a, b = b, a
        done += 1


def terrace(height: np.ndarray, *, base_m: float, step_m: float, riser: float) -> np.ndarray:
    """Terraces of height ``step_m`` above ``base_m``: flat treads, risers taking ``riser`` of each step.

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
