"""Rescaled range R/S of many series over windows of several lengths (thesis 1.3.2, item 3).

For one window x₁ … x_w of a series (Hurst 1951; Mandelbrot & Wallis 1969):

    x̄ = (1/w) Σ xᵢ,   Y(t) = Σ_{i≤t} (xᵢ − x̄),  t = 0 … w   (Y(0) = 0)
    R = max Y − min Y,  S = √((1/w) Σ (xᵢ − x̄)²)   (population standard deviation)

Each series of length n is cut from its start into ⌊n/w⌋ non-overlapping
windows of w samples (the last n mod w samples are not used). The result for a
window size is the mean of R/S over the windows of every series. Windows with
S = 0 are skipped: a window is taken as flat when its values are all equal,
tested on the values themselves, so that round-off in x̄ cannot turn a flat
window into a ratio of two round-off errors. Including Y(0) = 0 changes nothing
in exact arithmetic (Y(w) = 0 already) but pins the range's baseline.

Series are indexed (series, sample); a heightmap's row increments are
``np.diff(height, axis=1)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import kernel

__all__ = ["rescaled_range_partials", "merge_partials", "rescaled_range"]


@kernel(parallel=True)
def _rs_partials_kernel(series, windows, sums, counts):
    """sums[i, k], counts[i, k]: Σ R/S and the number of windows with S > 0, series i, size windows[k].

    Each thread writes only its own rows of ``sums`` and ``counts``, so there is no race
    and no dependence on the thread count.
    """
    m, n = series.shape
    for i in prange(m):
        for k in range(windows.size):
            w = windows[k]
            total = 0.0
            found = 0
            for b in range(n // w):
                start = b * w
                stop = start + w
                first = series[i, start]
                flat = True
                mean = 0.0
                for t in range(start, stop):
                    x = series[i, t]
                    mean += x
                    if x != first:
                        flat = False
                if flat:
                    continue
                mean /= w
                y = 0.0
                y_max = 0.0
                y_min = 0.0
                squares = 0.0
                for t in range(start, stop):
                    d = series[i, t] - mean
                    y += d
                    squares += d * d
                    if y > y_max:
                        y_max = y
                    if y < y_min:
                        y_min = y
                if squares > 0.0:
                    total += (y_max - y_min) / math.sqrt(squares / w)
                    found += 1
            sums[i, k] = total
            counts[i, k] = found


@kernel()
def _merge_kernel(sums, counts, first, stop, out):
    """out[k] = Σ sums[first:stop, k] / Σ counts[first:stop, k], summed serially in series order."""
    for k in range(sums.shape[1]):
        total = 0.0
        found = 0
        for i in range(first, stop):
            total += sums[i, k]
            found += counts[i, k]
        out[k] = total / found if found > 0 else np.nan


def _checked(series, windows):
    series = np.ascontiguousarray(series, dtype=np.float64)
    windows = np.asarray(windows, dtype=np.int64)
    if series.ndim != 2 or series.size == 0:
        raise ValueError("series must be a non-empty 2-D array (series, sample)")
    if not np.all(np.isfinite(series)):
        raise ValueError("series must be finite (no NaN or inf)")
    if windows.ndim != 1 or windows.size == 0:
        raise ValueError("windows must be a non-empty 1-D list of window sizes")
    if windows.min() < 2 or windows.max() > series.shape[1]:
        raise ValueError(f"window sizes must lie in 2 … {series.shape[1]} (the series length), "
                         f"got {windows.min()} … {windows.max()}")
    return series, windows


def rescaled_range_partials(series: np.ndarray, windows) -> tuple[np.ndarray, np.ndarray]:
    """Per-series sums of R/S and window counts, for callers that group series themselves.

    Parameters
    ----------
    series : ndarray, shape (m, n)
        m independent series of n samples.
    windows : sequence of int, each in 2 … n

    Returns
    -------
    sums : ndarray of float64, shape (m, len(windows))
        Σ R/S over the windows of series i with S > 0.
    counts : ndarray of int64, shape (m, len(windows))
        How many windows entered each sum.
    """
    series, windows = _checked(series, windows)
    sums = np.empty((series.shape[0], windows.size), dtype=np.float64)
    counts = np.empty((series.shape[0], windows.size), dtype=np.int64)
    _rs_partials_kernel(series, windows, sums, counts)
    return sums, counts


def merge_partials(sums: np.ndarray, counts: np.ndarray, groups: int = 1) -> np.ndarray:
    """Mean R/S per window size from :func:`rescaled_range_partials`, for ``groups`` equal runs of series.

    Parameters
    ----------
    sums : (m, len(windows)) float64 array
        Σ R/S per series and window size (:func:`rescaled_range_partials`).
    counts : (m, len(windows)) int64 array
        Windows that entered each sum.
    groups : int, optional
        Number of equal runs of consecutive series, each averaged on its own; ≥ 1 and dividing m.

    Returns
    -------
    (len(windows),) or (groups, len(windows)) float64 array
        Mean R/S, shape (len(windows),) for one group, else (groups, len(windows)); NaN where a
        group has no window with S > 0 at that size.

    Raises
    ------
    ValueError
        If ``groups`` < 1 or the m series cannot be split into ``groups`` equal runs.

    Notes
    -----
    Each mean is Σ sums / Σ counts over the group's series, summed serially in series order.
    """
    m = sums.shape[0]
    if groups < 1 or m % groups:
        raise ValueError(f"{m} series cannot be split into {groups} equal groups")
    size = m // groups
    out = np.empty((groups, sums.shape[1]), dtype=np.float64)
    for g in range(groups):
        _merge_kernel(sums, counts, g * size, (g + 1) * size, out[g])
    return out[0] if groups == 1 else out


def rescaled_range(series: np.ndarray, windows) -> np.ndarray:
    """Mean rescaled range R/S for each window size, over all windows of all series.

    Parameters
    ----------
    series : ndarray, shape (m, n)
        m independent series of n samples (e.g. the row increments of a field).
    windows : sequence of int, each in 2 … n
        Window lengths w in samples.

    Returns
    -------
    ndarray of float64, shape (len(windows),)
        Mean R/S over the ⌊n/w⌋·m non-overlapping windows of each size whose S > 0;
        NaN for a size at which every window is flat.

    Notes
    -----
    Parallel over series; each thread fills its own row of partial sums, merged
    serially in series order, so the result is bit-identical for any thread count.

    Examples
    --------
    >>> float(rescaled_range(np.array([[0.0, 1.0, 0.0, 1.0]]), [2])[0])
    1.0
    """
    return merge_partials(*rescaled_range_partials(series, windows))
