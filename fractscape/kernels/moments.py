"""Moments of large arrays without temporaries, with NumPy's bits."""

from __future__ import annotations

import numpy as np

from .._jit import kernel

__all__ = ["standard_deviation"]

#: NumPy's pairwise summation: runs of at most this many values are summed by 8 accumulators
_PAIRWISE_BLOCK = 128


@kernel()
def _squared_deviation_sum(values, lo, n, mean):
    """Σ (values[lo + k] − mean)², k < n, summed in the order of NumPy's pairwise summation of a
    contiguous float64 run (``add.reduce``): runs under 8 values one by one, runs of up to 128 by
    8 interleaved accumulators, longer runs split in two at half their length rounded down to a
    multiple of 8."""
    if n < 8:
        total = -0.0
        for k in range(lo, lo + n):
            d = values[k] - mean
            total += d * d
        return total
    if n <= _PAIRWISE_BLOCK:
        r = np.empty(8)
        for k in range(8):
            d = values[lo + k] - mean
            r[k] = d * d
        k = 8
        while k < n - n % 8:
            for m in range(8):
                d = values[lo + k + m] - mean
                r[m] += d * d
            k += 8
        total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        while k < n:
            d = values[lo + k] - mean
            total += d * d
            k += 1
        return total
    half = n // 2
    half -= half % 8
    return _squared_deviation_sum(values, lo, half, mean) + _squared_deviation_sum(values, lo + half, n - half, mean)


def standard_deviation(values: np.ndarray) -> float:
    """The population standard deviation of a float64 array, equal bit for bit to ``np.std(values)``
    but without its temporary copy of the deviations (as large as the array).

    Parameters
    ----------
    values : float64 array, any shape
        The values (flattened; converted to contiguous float64 if they are not).

    Returns
    -------
    float
        √(Σ (x − x̄)² / n); for an empty array, what ``np.std`` gives.

    Notes
    -----
    NumPy computes √(Σ (x − x̄)² / n) with x̄ = Σx / n, both sums pairwise over the flattened array;
    the deviations are summed here in the same order (tested against ``np.std``).
    """
    flat = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
    if flat.size == 0:
        return float(np.std(flat))
    mean = float(np.add.reduce(flat) / flat.size)
    return float(np.sqrt(_squared_deviation_sum(flat, 0, flat.size, mean) / flat.size))
