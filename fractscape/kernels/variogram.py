"""Variograms of height grids: the second-order structure function.

γ(r) = ½ · mean[(H(p + r) − H(p))²] over all pairs of cells r apart along rows
and along columns (both directions pooled). For fractional Brownian surfaces
γ(r) ∝ r^(2H) (Mandelbrot & Van Ness 1968), which is what the dimension
estimators fit.
"""

from __future__ import annotations

import numpy as np

from .._jit import kernel

__all__ = ["variogram", "local_variograms"]


@kernel()
def _variogram_kernel(height, lags, out):
    rows, cols = height.shape
    for k in range(lags.size):
        lag = lags[k]
        total = 0.0
        count = 0
        for i in range(rows):
            for j in range(cols - lag):
                d = height[i, j + lag] - height[i, j]
                total += d * d
                count += 1
        for i in range(rows - lag):
            for j in range(cols):
                d = height[i + lag, j] - height[i, j]
                total += d * d
                count += 1
        out[k] = 0.5 * total / count if count > 0 else np.nan


@kernel()
def _local_variogram_kernel(height, r0s, c0s, window, lags, out):
    """γ for every window (r0, c0, window × window): out[w, k]."""
    for w in range(r0s.size):
        r0 = r0s[w]
        c0 = c0s[w]
        for k in range(lags.size):
            lag = lags[k]
            total = 0.0
            count = 0
            for i in range(r0, r0 + window):
                for j in range(c0, c0 + window - lag):
                    d = height[i, j + lag] - height[i, j]
                    total += d * d
                    count += 1
            for i in range(r0, r0 + window - lag):
                for j in range(c0, c0 + window):
                    d = height[i + lag, j] - height[i, j]
                    total += d * d
                    count += 1
            out[w, k] = 0.5 * total / count


def variogram(height: np.ndarray, lags) -> np.ndarray:
    """γ(r) in height units² for each lag r (cells) in ``lags``; each sum is serial, so thread-independent.

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights (e.g. metres), row 0 north.
    lags : sequence of int
        Lags r in cells, each in 1 … max(rows, cols) − 1.

    Returns
    -------
    (len(lags),) float64 array
        γ(r) in height units² (m² for heights in metres).

    Raises
    ------
    ValueError
        If a lag is outside 1 … max(shape) − 1.

    Notes
    -----
    γ(r) = ½ · mean[(H(p + r) − H(p))²] over all pairs of cells r apart along rows and along
    columns, both directions pooled; for fractional Brownian surfaces γ(r) ∝ r^(2H)
    (Mandelbrot & Van Ness 1968).
    """
    height = np.ascontiguousarray(height, dtype=np.float64)
    lags = np.asarray(lags, dtype=np.int64)
    if lags.min() < 1 or lags.max() >= max(height.shape):
        raise ValueError("lags must lie in 1 … max(shape) − 1")
    out = np.empty(lags.size, dtype=np.float64)
    _variogram_kernel(height, lags, out)
    return out


def local_variograms(height: np.ndarray, window: int, stride: int, lags) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """γ on windows of ``window`` cells placed every ``stride`` cells.

    Parameters
    ----------
    height : (rows, cols) float64 array
        Heights (e.g. metres), row 0 north.
    window : int
        Window edge in cells (square windows); at most min(rows, cols) is used.
    stride : int
        Cells between the starts of neighbouring windows.
    lags : sequence of int
        Lags r in cells, each shorter than the window.

    Returns
    -------
    row_centres : (n_row_windows,) float64 array
        Row of each window row's centre, in cells (start + (window − 1)/2).
    col_centres : (n_col_windows,) float64 array
        Column of each window column's centre, in cells.
    gamma : (n_row_windows, n_col_windows, len(lags)) float64 array
        γ(r) of each window, in height units², as :func:`variogram` computes it on the window.

    Raises
    ------
    ValueError
        If a lag is not shorter than the window.

    Notes
    -----
    Windows cover the grid; the last row/column of windows is flush with the far edge.
    """
    height = np.ascontiguousarray(height, dtype=np.float64)
    rows, cols = height.shape
    window = min(window, rows, cols)
    lags = np.asarray(lags, dtype=np.int64)
    if lags.max() >= window:
        raise ValueError("lags must be shorter than the window")

    def starts(n):
        s = list(range(0, n - window + 1, stride))
        if s[-1] != n - window:
            s.append(n - window)
        return np.array(s, dtype=np.int64)

    r_starts, c_starts = starts(rows), starts(cols)
    rr, cc = np.meshgrid(r_starts, c_starts, indexing="ij")
    out = np.empty((rr.size, lags.size), dtype=np.float64)
    _local_variogram_kernel(height, rr.ravel(), cc.ravel(), window, lags, out)
    half = (window - 1) / 2.0
    return r_starts + half, c_starts + half, out.reshape(r_starts.size, c_starts.size, lags.size)
