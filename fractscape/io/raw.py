"""Raw 16-bit heightmaps and the engine presets around them.

Values are uint16, 0 = the lowest and 65535 = the highest point written, little-endian
("Windows" byte order in Unity's importer), rows one after the other without header.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


FLAT_TOLERANCE_M = 1e-9


def quantise_u16(height: np.ndarray, lo: float | None = None, hi: float | None = None
                 ) -> tuple[np.ndarray, float, float]:
    """(uint16 values, lowest m, highest m): 0 ↦ lo, 65535 ↦ hi, rounded to nearest.

    ``lo``/``hi`` default to the grid's own extremes; pass the source grid's when quantising a
    resampled copy, so interpolation round-off is clipped instead of stretched. A relief below
    1 nm is flat: every value is 0 and hi = lo.
    """
    values = np.asarray(height, dtype=np.float64)
    lo = float(values.min()) if lo is None else float(lo)
    hi = float(values.max()) if hi is None else float(hi)
    if hi - lo <= FLAT_TOLERANCE_M:
        return np.zeros(values.shape, dtype=np.uint16), lo, lo
    scaled = np.clip((values - lo) * (65535.0 / (hi - lo)), 0.0, 65535.0)
    return np.round(scaled).astype(np.uint16), lo, hi


def dequantise_u16(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    return lo + np.asarray(values, dtype=np.float64) * ((hi - lo) / 65535.0)


def write_r16(path: str | Path, values: np.ndarray) -> None:
    """Write uint16 ``values`` row by row, little-endian, no header."""
    np.ascontiguousarray(values, dtype="<u2").tofile(str(path))


def read_r16(path: str | Path, rows: int, cols: int) -> np.ndarray:
    return np.fromfile(str(path), dtype="<u2").reshape(rows, cols)


def resample_to_samples(height: np.ndarray, samples_rc: tuple[int, int]) -> np.ndarray:
    """Resample a cell-centred grid (row 0 north) to ``samples_rc`` evenly spaced samples per axis
    that include the site's edges, as engine terrains place them (sample 0 on the west/north
    edge, the last on the east/south edge). Bilinear; edge samples take the nearest cell centre's
    gradient-free value (clamped)."""
    rows, cols = height.shape
    n_r, n_c = samples_rc
    # sample k sits at k/(n−1) of the extent; cell centre j at (j + ½)/cols: j = k·cols/(n−1) − ½
    rr = np.clip(np.arange(n_r) * rows / (n_r - 1) - 0.5, 0.0, rows - 1)
    cc = np.clip(np.arange(n_c) * cols / (n_c - 1) - 0.5, 0.0, cols - 1)
    grid_r, grid_c = np.meshgrid(rr, cc, indexing="ij")
    from scipy.ndimage import map_coordinates    # SciPy is imported when first used: start-up

    return map_coordinates(np.asarray(height, dtype=np.float64), [grid_r, grid_c], order=1, mode="nearest")


def smallest_covering(sizes, needed: int) -> int:
    """The smallest size ≥ ``needed`` (the largest size if none is)."""
    for size in sorted(sizes):
        if size >= needed:
            return size
    return max(sizes)


def unreal_scales(width_m: float, depth_m: float, size: int, lo: float, hi: float) -> dict:
    """The values to enter in Unreal's landscape import for a ``size`` × ``size`` 16-bit heightmap.

    Unreal maps the 16-bit value v to z = (v − 32768) · Z/128 cm (Z the landscape's Z scale,
    so Z = 100 spans −256 … +256 m). Our 0 … 65535 spans lo … hi metres, so
    Z = 12800 · (hi − lo) / 65535 puts v = 65535 exactly (hi − lo) above v = 0, and the
    landscape's location Z = 100 · lo + 256 · Z cm puts v = 0 at ``lo``. X and Y scales are
    the sample spacing in cm; location X = Y = 0 puts the site's north-west corner at the
    origin, with site x east along Unreal's +X and site y north along Unreal's −Y.
    """
    z_scale = 12800.0 * (hi - lo) / 65535.0 if hi > lo else 0.0
    return {
        "scale_x_cm": 100.0 * width_m / (size - 1),
        "scale_y_cm": 100.0 * depth_m / (size - 1),
        "scale_z": z_scale,
        "location_x_cm": 0.0,
        "location_y_cm": 0.0,
        "location_z_cm": 100.0 * lo + 256.0 * z_scale,
    }
