"""Diamond-square midpoint displacement (thesis 3.1.2 and its appendix code).

The lattice is a grid of coarse squares of edge λ (the layer's wavelength)
covering the site, each refined L times until the lattice spacing λ/2^L is at
most the cell size; so the lattice has (K·2^L + 1) points per side, the 2^n + 1
of the classic method when K = 1. Every random offset is keyed by the lattice
point's own (row, col) (``_rng.uniform_offset``; the successive random additions of
``midpoint_fbm`` key theirs by (row + level·2²¹, col)), so the order in which points are
visited, the thread count and the tile cannot change the result.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel
from .._rng import gaussian, uniform_offset
from ._tile import resolve_tile

__all__ = ["SQRT_HALF", "lattice_levels", "diamond_square_lattice", "midpoint_fbm", "diamond_square"]


@helper()
def _deviate(seed, stream, i, j, normal):
    """The offset of lattice point (i, j): N(0, 1) if ``normal``, else uniform of variance 1."""
    if normal:
        return gaussian(seed, stream, i, j)
    return uniform_offset(seed, stream, i, j)


@kernel()
def _corners(lattice, step, seed, stream, normal):
    for a in range((lattice.shape[0] - 1) // step + 1):
        i = a * step
        for j in range(0, lattice.shape[1], step):
            lattice[i, j] = _deviate(seed, stream, i, j, normal)


@kernel(parallel=True)
def _diamond_step(lattice, step, amplitude, seed, stream, normal, pairs):
    half = step // 2
    n_rows = (lattice.shape[0] - 1) // step
    for a in prange(n_rows):
        i = a * step + half
        for j in range(half, lattice.shape[1] - 1, step):
            if pairs:      # the paper's eq. (12): (1/√2)·(one diagonal pair)
                mean = SQRT_HALF * (lattice[i - half, j - half] + lattice[i + half, j + half])
            else:
                mean = 0.25 * (lattice[i - half, j - half] + lattice[i - half, j + half]
                               + lattice[i + half, j - half] + lattice[i + half, j + half])
            lattice[i, j] = mean + amplitude * _deviate(seed, stream, i, j, normal)


@kernel(parallel=True)
def _square_step(lattice, step, amplitude, seed, stream, normal, pairs):
    half = step // 2
    rows, cols = lattice.shape
    n_rows = (rows - 1) // half + 1
    for a in prange(n_rows):
        i = a * half
        start = half if (i // half) % 2 == 0 else 0
        for j in range(start, cols, step):
            if pairs:      # the paper's eq. (12): (1/√2)·(the two ends of the edge halved)
                if (i // half) % 2 == 0:
                    ends = lattice[i, j - half] + lattice[i, j + half]
                else:
                    ends = lattice[i - half, j] + lattice[i + half, j]
                lattice[i, j] = SQRT_HALF * ends + amplitude * _deviate(seed, stream, i, j, normal)
                continue
            total = 0.0
            count = 0
            if i >= half:
                total += lattice[i - half, j]
                count += 1
            if i + half < rows:
                total += lattice[i + half, j]
                count += 1
            if j >= half:
                total += lattice[i, j - half]
                count += 1
            if j + half < cols:
                total += lattice[i, j + half]
                count += 1
            lattice[i, j] = total / count + amplitude * _deviate(seed, stream, i, j, normal)


@kernel()
def _add_to_old_points(lattice, step, amplitude, seed, stream, level):
    """Successive random additions: every point already on the lattice (spacing ``step``) gets a
    level-``level`` deviate too, keyed by (i + level·2²¹, j) so it is not the point's own."""
    shift = level << 21
    for a in range((lattice.shape[0] - 1) // step + 1):
        i = a * step
        for j in range(0, lattice.shape[1], step):
            lattice[i, j] += amplitude * gaussian(seed, stream, i + shift, j)


@kernel()
def _bilinear_sample(lattice, out, row0, col0, rows_total, cell, spacing, lo, inv_range):
    """Sample the lattice (point (i, j) at x = j·s, y = depth − i·s) at cell centres, map to [0, 1]."""
    depth = rows_total * cell
    last_r = lattice.shape[0] - 1
    last_c = lattice.shape[1] - 1
    for r in range(out.shape[0]):
        y = depth - (row0 + r + 0.5) * cell
        u = (depth - y) / spacing
        i = min(int(math.floor(u)), last_r - 1)
        fu = u - i
        for c in range(out.shape[1]):
            v = (col0 + c + 0.5) * cell / spacing
            j = min(int(math.floor(v)), last_c - 1)
            fv = v - j
            top = lattice[i, j] + fv * (lattice[i, j + 1] - lattice[i, j])
            bottom = lattice[i + 1, j] + fv * (lattice[i + 1, j + 1] - lattice[i + 1, j])
            out[r, c] = (top + fu * (bottom - top) - lo) * inv_range


@kernel()
def _scale(values, lo, inv_range):
    """values ← (values − lo) · inv_range, in place."""
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            values[i, j] = (values[i, j] - lo) * inv_range


SQRT_HALF = 0.7071067811865476


def lattice_levels(extent_m: float, wavelength_m: float, cell_size_m: float) -> tuple[int, int]:
    """(coarse squares K, refinement levels L) covering ``extent_m`` with spacing λ/2^L ≤ cell.

    Parameters
    ----------
    extent_m : float
        Length to cover along one axis, metres.
    wavelength_m : float
        Edge λ of a coarse square, metres.
    cell_size_m : float
        Cell edge, metres: the lattice spacing λ/2^L may not exceed it.

    Returns
    -------
    (int, int)
        K ≥ 1, the coarse squares needed to cover ``extent_m``, and L ≥ 0, the fewest refinement
        levels with λ/2^L ≤ ``cell_size_m``.

    Notes
    -----
    K = max(1, ⌈extent/λ − 10⁻⁹⌉) and L = max(0, ⌈log₂(λ/cell) − 10⁻⁹⌉).
    """
    squares = max(1, math.ceil(extent_m / wavelength_m - 1e-9))
    levels = max(0, math.ceil(math.log2(wavelength_m / cell_size_m) - 1e-9))
    return squares, levels


def diamond_square_lattice(squares_rc: tuple[int, int], levels: int, *, roughness: float,
                           seed: int, stream: int = 0) -> np.ndarray:
    """The raw diamond-square lattice, shape (K_r·2^L + 1, K_c·2^L + 1).

    Parameters
    ----------
    squares_rc : (int, int)
        Coarse squares (K_r, K_c) down and across, each ≥ 1 (:func:`lattice_levels`).
    levels : int
        Refinement levels L ≥ 0.
    roughness : float
        Displacement multiplier per refinement level, in (0, 1).
    seed, stream : int
        Each lattice point's deviate is keyed by (seed, stream, row, col) of the point.

    Returns
    -------
    (K_r·2^L + 1, K_c·2^L + 1) float64 array
        The lattice values (not scaled to [0, 1]).

    Raises
    ------
    ValueError
        If ``roughness`` is not in (0, 1), ``levels`` < 0 or a square count < 1.

    Notes
    -----
    Corners of the coarse squares are uniform deviates of variance 1; at refinement
    level k = 1 … L the new points are the mean of their 2–4 neighbours plus such a
    deviate · roughnessᵏ (thesis 3.1.2). Uniform, as the thesis's ``(np.random.rand() − 0.5)``,
    scaled to unit variance, and one hash per point (a normal deviate would cost a log, a
    square root and a cosine more). The thesis multiplies the displacement by
    ``roughness`` at every level; roughness = 2^(−H) gives Hurst exponent H.
    """
    if not 0.0 < roughness < 1.0:
        raise ValueError(f"roughness must be in (0, 1), got {roughness!r}")
    if levels < 0 or min(squares_rc) < 1:
        raise ValueError("need levels ≥ 0 and at least one square")
    return _refine(squares_rc, levels, roughness, seed, stream, normal=False, pairs=False)


def _refine(squares_rc, levels: int, roughness: float, seed: int, stream: int, *, normal: bool, pairs: bool,
            additions: bool = False):
    step = 1 << levels
    lattice = np.zeros((squares_rc[0] * step + 1, squares_rc[1] * step + 1), dtype=np.float64)
    _corners(lattice, step, seed, stream, normal)
    amplitude = 1.0
    level = 0
    while step > 1:
        amplitude *= roughness
        level += 1
        _diamond_step(lattice, step, amplitude, seed, stream, normal, pairs)
        _square_step(lattice, step, amplitude, seed, stream, normal, pairs)
        if additions:
            _add_to_old_points(lattice, step, amplitude, seed, stream, level)
        step //= 2
    return lattice


def midpoint_fbm(levels: int, *, hurst: float, seed: int, stream: int = 0, form: str = "standard",
                 squares_rc: tuple[int, int] = (1, 1), additions: bool = False) -> np.ndarray:
    """A 2-D fractional Brownian field B_H by midpoint displacement (paper eq. (12)), raw lattice.

    Parameters
    ----------
    levels : int
        Refinement levels L.
    hurst : float in [−3, 1)
        H > 0 gives fBm (larger is smoother); H ≤ 0 is no longer fBm: the displacement grows
        at finer levels and, with ``additions``, the field tends to white noise (the shorelines
        above D ≈ 1.5 use it, docs/water.md).
    seed, stream : int
        Each point's deviate is keyed by (seed, stream, row, col); the successive additions' by
        (seed, stream, row + level·2²¹, col).
    form : {"standard", "paper"}
        ``standard``: the mean of the 4 (diamond) or 2–4 (square) neighbours, the usual
        midpoint displacement, whose field has Hurst exponent H. ``paper``: eq. (12) as
        printed, (1/√2)·(B(x₁, y₁) + B(x₂, y₂)) of one pair of neighbours (a diagonal for
        the square centres, the edge's two ends for the edge midpoints). Its 1/√2 is not a
        mean: the pair's sum keeps √2 of their common part, so coarse structure grows by
        √2 at every level (docs/water.md).
    squares_rc : (int, int), optional
        Coarse squares (K_r, K_c) down and across; (1, 1) gives the classic 2^L + 1 square.
    additions : bool
        Successive random additions (Voss; Saupe's ``MidPointFM2D(…, addition)`` in *The Science
        of Fractal Images*, 1988, ch. 2): at every level the points already on the lattice get a
        deviate of the level's amplitude too, not only the new ones. The field is then more nearly
        stationary, and as H falls below 0 every point's variance comes from the finest levels alike,
        so it tends to white noise; without additions the older points keep their smaller coarse
        deviates.

    Returns
    -------
    (K_r·2^L + 1, K_c·2^L + 1) float64 array
        The raw lattice of B_H (not scaled).

    Raises
    ------
    ValueError
        If ``hurst`` is not in [−3, 1) or ``form`` is neither "standard" nor "paper".

    Notes
    -----
    Corners are N(0, 1); at level k = 1 … L every new point is its neighbours' value plus
    ε·2^(−H·k), ε ~ N(0, 1) keyed by the point (paper eq. (12)).
    """
    if not -3.0 <= hurst < 1.0:
        raise ValueError(f"hurst must be in [−3, 1), got {hurst!r}")
    if form not in ("standard", "paper"):
        raise ValueError(f"form must be 'standard' or 'paper', got {form!r}")
    return _refine(squares_rc, int(levels), 2.0 ** -hurst, seed, stream, normal=True, pairs=form == "paper",
                   additions=bool(additions))


def diamond_square(shape: tuple[int, int], *, cell_size_m: float, wavelength_m: float, roughness: float,
                   seed: int, layer: int = 0, tile: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """Diamond-square terrain on the site grid, in [0, 1].

    Parameters
    ----------
    shape : (rows, cols) of the whole site grid
    cell_size_m : float
    wavelength_m : float
        Edge λ of the coarse squares: the size of the largest features.
    roughness : float in (0, 1)
        Displacement multiplier per refinement level (thesis default 0.6).
    seed, layer
        The lattice's random offsets are keyed by (seed, layer, row, col).
    tile : optional (row0, col0, rows, cols)
        Only this block (the lattice is built for the whole site, which is cheap,
        so the block equals the same block of the whole grid bit for bit).

    Returns
    -------
    ndarray float64 in [0, 1]: the lattice bilinearly sampled at the cell centres,
    scaled by the minimum and maximum over the whole site (so it spans [0, 1]
    even when λ exceeds the site).
    """
    rows_total, cols_total = (int(v) for v in shape)
    if not (wavelength_m > 0 and cell_size_m > 0):
        raise ValueError("wavelength_m and cell_size_m must be positive")
    row0, col0, rows, cols = resolve_tile(shape, tile)
    k_r, levels = lattice_levels(rows_total * cell_size_m, wavelength_m, cell_size_m)
    k_c, _ = lattice_levels(cols_total * cell_size_m, wavelength_m, cell_size_m)
    lattice = diamond_square_lattice((k_r, k_c), levels, roughness=roughness, seed=seed, stream=layer)
    spacing = wavelength_m / (1 << levels)
    site = np.empty((rows_total, cols_total), dtype=np.float64)   # the whole site, so a tile
    _bilinear_sample(lattice, site, 0, 0, rows_total, float(cell_size_m), spacing, 0.0, 1.0)
    lo, hi = float(site.min()), float(site.max())                 # is scaled like the whole
    block = site if (rows, cols) == site.shape else np.ascontiguousarray(site[row0:row0 + rows, col0:col0 + cols])
    _scale(block, lo, 1.0 / (hi - lo) if hi > lo else 0.0)
    return block
