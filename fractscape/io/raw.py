"""Raw 16-bit heightmaps and the engine presets around them.

Values are uint16, 0 = the lowest and 65535 = the highest point written, little-endian
("Windows" byte order in Unity's importer), rows one after the other without header.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..blocks import BLOCK_CELLS, cell_slices, row_slices

__all__ = ["FLAT_TOLERANCE_M", "quantise_u16", "dequantise_u16", "write_r16", "read_r16", "resampled_blocks",
           "resample_to_samples", "quantised_samples", "smallest_covering", "unreal_scales"]

FLAT_TOLERANCE_M = 1e-9


def quantise_u16(height: np.ndarray, lo: float | None = None, hi: float | None = None, *,
                 out: np.ndarray | None = None, block_cells: int = BLOCK_CELLS) -> tuple[np.ndarray, float, float]:
    """(uint16 values, lowest m, highest m): 0 ↦ lo, 65535 ↦ hi, rounded to nearest.

    Parameters
    ----------
    height : (rows, cols) float array
        Heights in metres (any shape works; each value is quantised on its own).
    lo, hi : float, optional
        Heights in metres mapped to 0 and 65535; default to the grid's own extremes. Pass
        the source grid's when quantising a resampled copy, so interpolation round-off is
        clipped instead of stretched.
    out : uint16 array, optional
        A C-contiguous uint16 array of ``height``'s shape to fill (a block of a larger grid).
    block_cells : int, optional
        Values computed at a time: the float64 temporaries are a block's, not the grid's
        (each value depends on itself, lo and hi alone).

    Returns
    -------
    values : uint16 array of ``height``'s shape
        The quantised heights (``out`` itself when given).
    lo, hi : float
        The heights in metres that 0 and 65535 stand for. A relief below 1 nm
        (``FLAT_TOLERANCE_M``) is flat: every value is 0 and hi = lo.

    Raises
    ------
    ValueError
        If ``out`` is not C-contiguous uint16 of ``height``'s shape.

    Notes
    -----
    .. math:: v = \\operatorname{round}\\bigl(\\operatorname{clip}(65535 \\, (h - lo) / (hi - lo), 0, 65535)\\bigr)

    computed in float64, rounded half to even (``np.round``).
    """
    values = np.asarray(height)
    lo = float(values.min()) if lo is None else float(lo)
    hi = float(values.max()) if hi is None else float(hi)
    if out is None:
        out = np.empty(values.shape, dtype=np.uint16)
    elif out.shape != values.shape or out.dtype != np.uint16 or not out.flags.c_contiguous:
        raise ValueError(f"out must be C-contiguous uint16 of shape {values.shape}, got {out.dtype} {out.shape}")
    if hi - lo <= FLAT_TOLERANCE_M:
        out[...] = 0
        return out, lo, lo
    scale = 65535.0 / (hi - lo)
    flat, flat_out = values.reshape(-1), out.reshape(-1)
    for cells in cell_slices(flat.size, block_cells):
        scaled = np.subtract(np.asarray(flat[cells], dtype=np.float64), lo)
        np.multiply(scaled, scale, out=scaled)
        np.clip(scaled, 0.0, 65535.0, out=scaled)
        flat_out[cells] = np.round(scaled, out=scaled)
    return out, lo, hi


def dequantise_u16(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Heights in metres of 16-bit ``values``: the inverse of :func:`quantise_u16`.

    Parameters
    ----------
    values : uint16 array
        Quantised heights, any shape.
    lo, hi : float
        Heights in metres that 0 and 65535 stand for (as :func:`quantise_u16` returns them).

    Returns
    -------
    float64 array of ``values``' shape
        Heights in metres, :math:`h = lo + v \\, (hi - lo) / 65535`.
    """
    return lo + np.asarray(values, dtype=np.float64) * ((hi - lo) / 65535.0)


def write_r16(path: str | Path, values: np.ndarray, *, block_cells: int = BLOCK_CELLS) -> None:
    """Write uint16 ``values`` row by row, little-endian, no header (a flipped or big-endian array
    goes out a block of rows at a time, not as a whole-grid copy).

    Parameters
    ----------
    path : str or pathlib.Path
        Raw file to write (``.r16``/``.raw``), replaced if present.
    values : (rows, cols) uint16 array
        Heightmap values, row 0 first; other dtypes are cast to little-endian uint16.
    block_cells : int, optional
        About how many values each block of whole rows holds when ``values`` is not already
        C-contiguous little-endian uint16 (such an array, or a 1-D one, is written in one go).
    """
    values = np.asarray(values)
    if values.ndim < 2 or (values.dtype == np.dtype("<u2") and values.flags.c_contiguous):
        np.ascontiguousarray(values, dtype="<u2").tofile(str(path))
        return
    with open(path, "wb") as fh:
        for rows in row_slices(len(values), int(np.prod(values.shape[1:], dtype=np.int64)), block_cells):
            np.ascontiguousarray(values[rows], dtype="<u2").tofile(fh)


def read_r16(path: str | Path, rows: int, cols: int) -> np.ndarray:
    """Read a headerless little-endian 16-bit heightmap, as :func:`write_r16` writes it.

    Parameters
    ----------
    path : str or pathlib.Path
        The raw file.
    rows, cols : int
        Grid shape; the file must hold exactly ``rows * cols`` values.

    Returns
    -------
    (rows, cols) uint16 array
        The values (little-endian dtype ``<u2``), row 0 first.

    Raises
    ------
    ValueError
        If the file does not hold ``rows * cols`` values (from the reshape).
    """
    return np.fromfile(str(path), dtype="<u2").reshape(rows, cols)


def _sample_positions(height_shape: tuple[int, int], samples_rc: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Each sample row's and column's position in cell-centre index units (clamped to the grid)."""
    rows, cols = height_shape
    n_r, n_c = samples_rc
    # sample k sits at k/(n−1) of the extent; cell centre j at (j + ½)/cols: j = k·cols/(n−1) − ½
    rr = np.clip(np.arange(n_r) * rows / (n_r - 1) - 0.5, 0.0, rows - 1)
    cc = np.clip(np.arange(n_c) * cols / (n_c - 1) - 0.5, 0.0, cols - 1)
    return rr, cc


def resampled_blocks(height: np.ndarray, samples_rc: tuple[int, int], *, block_cells: int = BLOCK_CELLS):
    """Yield (row slice, float64 block) of :func:`resample_to_samples`'s result, a block of about
    ``block_cells`` samples (whole sample rows) at a time; the block's buffer is reused.

    Parameters
    ----------
    height : (rows, cols) float array
        Cell-centred heights in metres, row 0 north; cast to float64.
    samples_rc : (int, int)
        Sample rows and sample columns of the result (north–south, east–west), each ≥ 2.
    block_cells : int, optional
        About how many samples a block holds (at least one whole sample row).

    Yields
    ------
    rows : slice
        The result's sample rows this block holds.
    block : (len(rows), samples_rc[1]) float64 array
        Their samples, in metres. The buffer is reused by the next block: copy it to keep it.

    Notes
    -----
    Sample :math:`k` of :math:`n` along an axis of :math:`N` cells sits at :math:`k/(n-1)` of
    the extent, i.e. at cell-index position :math:`k N / (n - 1) - 1/2`, clamped to
    :math:`[0, N - 1]`; its value is bilinear (``scipy.ndimage.map_coordinates``, order 1,
    ``mode="nearest"``) from its own four cells, so each block's values are the whole grid's.
    """
    from scipy.ndimage import map_coordinates    # SciPy is imported when first used: start-up

    height = np.asarray(height, dtype=np.float64)
    rr, cc = _sample_positions(height.shape, samples_rc)
    n_r, n_c = len(rr), len(cc)
    step = max(1, min(n_r, block_cells // max(n_c, 1)))
    coords = np.empty((2, step, n_c))
    buffer = np.empty((step, n_c))
    for r0 in range(0, n_r, step):
        r1 = min(r0 + step, n_r)
        # the sample grid's coordinates for these rows, as np.meshgrid(rr, cc, indexing="ij") has them
        block = coords[:, :r1 - r0]
        block[0] = rr[r0:r1, None]
        block[1] = cc[None, :]
        # bilinear (order 1): each sample from its own four cells, so the block's values are the
        # whole grid's
        yield slice(r0, r1), map_coordinates(height, block, output=buffer[:r1 - r0], order=1, mode="nearest")


def resample_to_samples(height: np.ndarray, samples_rc: tuple[int, int]) -> np.ndarray:
    """Resample a cell-centred grid (row 0 north) to ``samples_rc`` evenly spaced samples per axis
    that include the site's edges, as engine terrains place them.

    Parameters
    ----------
    height : (rows, cols) float array
        Cell-centred heights in metres, row 0 north.
    samples_rc : (int, int)
        Sample rows and sample columns of the result (north–south, east–west), each ≥ 2.

    Returns
    -------
    (samples_rc[0], samples_rc[1]) float64 array
        Heights in metres at the samples: sample 0 on the west/north edge, the last on the
        east/south edge.

    Notes
    -----
    Bilinear; edge samples take the nearest cell centre's gradient-free value (clamped).
    Computed by :func:`resampled_blocks`, whose notes give the sample positions.
    """
    out = np.empty(tuple(samples_rc))
    for rows, block in resampled_blocks(height, samples_rc):
        out[rows] = block
    return out


def quantised_samples(height: np.ndarray, samples_rc: tuple[int, int], lo: float | None = None,
                      hi: float | None = None, *, block_cells: int = BLOCK_CELLS) -> tuple[np.ndarray, float, float]:
    """``quantise_u16(resample_to_samples(height, samples_rc), lo, hi)``, a block of sample rows at a time.

    Parameters
    ----------
    height : (rows, cols) float array
        Cell-centred heights in metres, row 0 north; cast to float64.
    samples_rc : (int, int)
        Sample rows and sample columns of the result (north–south, east–west), each ≥ 2.
    lo, hi : float, optional
        Heights in metres mapped to 0 and 65535; default to the source grid's extremes.
    block_cells : int, optional
        About how many samples are resampled and quantised at a time.

    Returns
    -------
    values : (samples_rc[0], samples_rc[1]) uint16 array
        The quantised samples.
    lo, hi : float
        The heights in metres that 0 and 65535 stand for (hi = lo for a flat grid), as
        :func:`quantise_u16` returns them.

    Notes
    -----
    Memory: the uint16 result and a block of float64 samples, not the float64 resampled grid,
    its coordinates and quantisation temporaries.
    """
    height = np.asarray(height, dtype=np.float64)
    lo = float(height.min()) if lo is None else float(lo)
    hi = float(height.max()) if hi is None else float(hi)
    out = np.empty(tuple(samples_rc), dtype=np.uint16)
    q_lo, q_hi = lo, hi
    for rows, block in resampled_blocks(height, samples_rc, block_cells=block_cells):
        _, q_lo, q_hi = quantise_u16(block, lo, hi, out=out[rows], block_cells=block_cells)
    return out, q_lo, q_hi


def smallest_covering(sizes, needed: int) -> int:
    """The smallest size ≥ ``needed`` (the largest size if none is).

    Parameters
    ----------
    sizes : iterable of int
        Candidate sizes (e.g. an engine's supported heightmap sizes); must not be empty.
    needed : int
        The size to cover.

    Returns
    -------
    int
        The smallest of ``sizes`` that is ≥ ``needed``, else the largest of ``sizes``.
    """
    for size in sorted(sizes):
        if size >= needed:
            return size
    return max(sizes)


def unreal_scales(width_m: float, depth_m: float, size: int, lo: float, hi: float) -> dict:
    """The values to enter in Unreal's landscape import for a ``size`` × ``size`` 16-bit heightmap.

    Parameters
    ----------
    width_m, depth_m : float
        Site extent in metres, east–west (site x) and north–south (site y).
    size : int
        Samples per side of the heightmap, ≥ 2.
    lo, hi : float
        Heights in metres that the values 0 and 65535 stand for.

    Returns
    -------
    dict of str → float
        ``scale_x_cm``, ``scale_y_cm`` (sample spacing in cm), ``scale_z`` (the landscape's Z
        scale; 0 when hi ≤ lo), ``location_x_cm``, ``location_y_cm`` (both 0) and
        ``location_z_cm``.

    Notes
    -----
    Unreal maps the 16-bit value v to z = (v − 32768) · Z/128 cm (Z the landscape's Z scale,
    so Z = 100 spans −256 … +256 m). Our 0 … 65535 spans lo … hi metres, so
    Z = 12800 · (hi − lo) / 65535 puts v = 65535 exactly (hi − lo) above v = 0, and the
    landscape's location Z = 100 · lo + 256 · Z cm puts v = 0 at ``lo``. X and Y scales are
    the sample spacing in cm, 100 · width_m / (size − 1) and 100 · depth_m / (size − 1);
    location X = Y = 0 puts the site's north-west corner at the origin, with site x east
    along Unreal's +X and site y north along Unreal's −Y.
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
