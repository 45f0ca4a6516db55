"""Ripple height frames, paper eq. (11): W(x, y, t) = A · sin(2π f t + φ(x, y)) · B_H(x, y)."""

from __future__ import annotations

import math


from .._jit import helper, kernel

__all__ = ["ripple_frame", "ripple_body_frame"]


@helper()
def _ripple_height(a, f, t, phase, b):
    """A·sin(2π f t + φ)·B_H at one cell."""
    return a * math.sin(2.0 * math.pi * f * t + phase) * b


@kernel()
def ripple_frame(b_h, phase, amplitude, frequency, t, out):
    """One frame at time ``t`` (s): per cell A·sin(2π f t + φ)·B_H; A and f are grids (0 off water).

    Parameters
    ----------
    b_h : (rows, cols) float64 array
        The fractional Brownian field B_H, in [−1, 1].
    phase : (rows, cols) float64 array
        Phase φ, radians in [0, 2π).
    amplitude : (rows, cols) float64 array
        Amplitude A, metres; 0 off water.
    frequency : (rows, cols) float64 array
        Frequency f, Hz; 0 off water.
    t : float
        Time, seconds.
    out : (rows, cols) float64 array
        Output: the frame's heights W, metres.

    Returns
    -------
    None
        The frame is written into ``out`` (0 where A = 0).

    Notes
    -----
    Paper eq. (11): W(x, y, t) = A · sin(2π f t + φ(x, y)) · B_H(x, y). With ``b_h`` in [−1, 1],
    |W| ≤ A everywhere.
    """
    rows, cols = out.shape
    for r in range(rows):
        for c in range(cols):
            a = amplitude[r, c]
            if a == 0.0:
                out[r, c] = 0.0
            else:
                out[r, c] = _ripple_height(a, frequency[r, c], t, phase[r, c], b_h[r, c])


@kernel()
def ripple_body_frame(b_h, phase, water, amplitude, frequency, t, out):
    """One water body's part of a frame at time ``t`` (s): A·sin(2π f t + φ)·B_H on the cells of ``water``.

    Parameters
    ----------
    b_h : (rows, cols) float64 array
        The fractional Brownian field B_H, in [−1, 1].
    phase : (rows, cols) float64 array
        Phase φ, radians in [0, 2π).
    water : (rows, cols) bool array
        The body's cells.
    amplitude : float
        The body's amplitude A, metres.
    frequency : float
        The body's frequency f, Hz.
    t : float
        Time, seconds.
    out : (rows, cols) float64 array
        Output: the frame's heights W, metres, on the cells of ``water`` (0 there if A = 0); the
        other cells are left as they are. May be a view of the whole frame.

    Returns
    -------
    None
        The body's part is written into ``out``.

    Notes
    -----
    ``b_h``, ``phase``, ``water`` and ``out`` are the same block of the grid (the body's bounding
    box), so a frame costs the bodies' boxes, not a grid of A, f, φ and B_H each; every cell gets
    the bits of :func:`ripple_frame` with A and f filled in (paper eq. (11)).
    """
    rows, cols = out.shape
    for r in range(rows):
        for c in range(cols):
            if water[r, c]:
                out[r, c] = 0.0 if amplitude == 0.0 else _ripple_height(amplitude, frequency, t, phase[r, c],
                                                                        b_h[r, c])
