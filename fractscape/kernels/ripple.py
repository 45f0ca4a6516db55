"""Ripple height frames, paper eq. (11): W(x, y, t) = A · sin(2π f t + φ(x, y)) · B_H(x, y)."""

from __future__ import annotations

import math

from numba import prange

from .._jit import kernel


@kernel(parallel=True)
def ripple_frame(b_h, phase, amplitude, frequency, t, out):
    """One frame at time ``t`` (s): per cell A·sin(2π f t + φ)·B_H; A and f are grids (0 off water).

    ``b_h`` in [−1, 1] and ``phase`` in [0, 2π) are (rows, cols) grids, so |W| ≤ A everywhere.
    """
    rows, cols = out.shape
    for r in prange(rows):
        for c in range(cols):
            a = amplitude[r, c]
            if a == 0.0:
                out[r, c] = 0.0
            else:
                out[r, c] = a * math.sin(2.0 * math.pi * frequency[r, c] * t + phase[r, c]) * b_h[r, c]
