"""Slope statistics at the paper's design thresholds."""

from __future__ import annotations

import numpy as np

__all__ = ["UNDER_THRESHOLDS_DEG", "OVER_THRESHOLDS_DEG", "SLOPE_CLASSES", "slope_statistics",
           "slope_class_index", "height_statistics"]

#: Slope limits the paper designs with (degrees): elderly < 5°, leisure < 8°,
#: children 5–10° and lawns/arbors < 10°, drought-tolerant shrubs > 25° (IV.A, III.B.2).
UNDER_THRESHOLDS_DEG = (5.0, 8.0, 10.0)
OVER_THRESHOLDS_DEG = (25.0,)

#: Slope classes of the preview map: (upper bound in degrees, label).
SLOPE_CLASSES = (
    (5.0, "< 5° (elderly rest)"),
    (8.0, "5–8° (leisure)"),
    (10.0, "8–10° (children, lawns)"),
    (25.0, "10–25°"),
    (90.0, "> 25° (shrubs only)"),
)


def slope_statistics(slope_deg: np.ndarray) -> dict:
    """Summary of a slope map in degrees.

    Parameters
    ----------
    slope_deg : (rows, cols) float array
        Slope of each cell in degrees (any shape; cast to float64 and flattened).

    Returns
    -------
    dict of str → float
        ``mean``, median ``p50``, 95th percentile ``p95`` and maximum ``max`` in degrees, and
        the share of cells (0–1) under 5°, 8° and 10° and over 25° (``share_under_5``,
        ``share_under_8``, ``share_under_10``, ``share_over_25``: the thresholds of
        :data:`UNDER_THRESHOLDS_DEG` and :data:`OVER_THRESHOLDS_DEG`, strict inequalities).

    Notes
    -----
    Computed serially in float64, so the numbers do not depend on the thread count. The
    thresholds are the paper's design slope limits (IV.A, III.B.2).
    """
    values = np.asarray(slope_deg, dtype=np.float64).ravel()
    p50, p95 = np.percentile(values, [50.0, 95.0])
    stats = {
        "mean": float(values.mean()),
        "p50": float(p50),
        "p95": float(p95),
        "max": float(values.max()),
    }
    for t in UNDER_THRESHOLDS_DEG:
        stats[f"share_under_{t:g}"] = float(np.count_nonzero(values < t) / values.size)
    for t in OVER_THRESHOLDS_DEG:
        stats[f"share_over_{t:g}"] = float(np.count_nonzero(values > t) / values.size)
    return stats


def slope_class_index(slope_deg: np.ndarray) -> np.ndarray:
    """Index into :data:`SLOPE_CLASSES` of every cell (uint8).

    Parameters
    ----------
    slope_deg : (rows, cols) float array
        Slope of each cell in degrees.

    Returns
    -------
    (rows, cols) uint8 array
        Class index of each cell: class i holds slopes from the previous class's upper bound
        (inclusive) to its own (exclusive); slopes of 25° and more are the last class.
    """
    bounds = np.array([b for b, _ in SLOPE_CLASSES[:-1]])
    return np.searchsorted(bounds, slope_deg, side="right").astype(np.uint8)


def height_statistics(height: np.ndarray) -> dict:
    """min, max, mean and range of a heightmap in metres.

    Parameters
    ----------
    height : (rows, cols) float array
        Heights in metres (a NumPy array).

    Returns
    -------
    dict of str → float
        ``min``, ``max``, ``mean`` and ``range`` (max − min), in metres.
    """
    lo, hi = float(height.min()), float(height.max())
    return {"min": lo, "max": hi, "mean": float(height.mean()), "range": hi - lo}
