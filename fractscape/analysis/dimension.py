"""Fractal dimension estimators: box counting (paper eq. (13)) and variograms.

Profile, surface and Hurst: for a fractional Brownian surface with Hurst
exponent H ∈ (0, 1), a vertical profile through it has dimension D = 2 − H, the
surface itself 3 − H, and a level set (a contour, a shoreline) 2 − H
(Mandelbrot 1982; Voss 1988). The paper's "terrain fractal dimension" range
1.2–1.8 (III.B.1, eq. (8-1)) is a profile dimension, so that is what the local
map reports.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels.box_counting import box_counts
from ..kernels.variogram import local_variograms, variogram

__all__ = ["PAPER_DIMENSION_RANGE", "BoxCountingResult", "HurstEstimate", "porespy_sizes", "power_of_two_sizes",
           "box_counting_dimension", "segments_box_dimension", "hurst_from_variogram", "local_dimension_map"]

#: the paper's range of terrain dimensions (III.B.1, eq. (8-1))
PAPER_DIMENSION_RANGE = (1.2, 1.8)


@dataclass(frozen=True)
class BoxCountingResult:
    dimension: float
    r2: float
    sizes: np.ndarray     # box edges in cells
    counts: np.ndarray    # N(δ)
    mode: str


@dataclass(frozen=True)
class HurstEstimate:
    hurst: float
    r2: float
    lags: np.ndarray      # cells
    gamma: np.ndarray     # γ(r), height units²

    @property
    def profile_dimension(self) -> float:
        return 2.0 - self.hurst

    @property
    def surface_dimension(self) -> float:
        return 3.0 - self.hurst


def _fit(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares slope of y on x and its R².

    The closed form b = Σ(x − x̄)(y − ȳ) / Σ(x − x̄)², a = ȳ − b·x̄, in element-wise NumPy and its
    pairwise sum: ``np.polyfit`` solves through LAPACK and BLAS, whose kernels OpenBLAS picks by
    processor, so the same versions gave other last bits (and reports) on another CPU.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    dx = x - x.mean()
    slope = float(np.sum(dx * (y - y.mean())) / np.sum(dx * dx))
    intercept = float(y.mean() - slope * x.mean())
    residual = y - (slope * x + intercept)
    total = np.sum((y - y.mean()) ** 2)
    r2 = 1.0 - float(np.sum(residual ** 2) / total) if total > 0 else 1.0
    return float(slope), r2


def porespy_sizes(shape, bins: int = 10) -> np.ndarray:
    """Box edges porespy's ``metrics.boxcount`` uses: unique ints of logspace(1, log10(min(shape)), bins).

    Parameters
    ----------
    shape : tuple of int
        Shape of the grid to be box-counted.
    bins : int, optional
        Points of the logarithmic sequence, before duplicates are dropped.

    Returns
    -------
    1-D int array
        Box edges in cells, ascending and distinct, from 10 to the shorter side.
    """
    return np.unique(np.logspace(1, np.log10(min(shape)), bins).astype(int))


def power_of_two_sizes(shape, smallest: int = 1, largest_fraction: float = 0.25) -> np.ndarray:
    """1, 2, 4 … up to ``largest_fraction`` of the shorter side.

    Parameters
    ----------
    shape : tuple of int
        Shape of the grid.
    smallest : int, optional
        The first size; each next one doubles it.
    largest_fraction : float, optional
        Largest size as a share of the shorter side (rounded down).

    Returns
    -------
    1-D int array
        ``smallest``, 2 · ``smallest``, 4 · ``smallest`` … up to
        ``max(smallest, int(min(shape) * largest_fraction))``; at least ``smallest`` itself.
    """
    top = max(smallest, int(min(shape) * largest_fraction))
    sizes = [smallest]
    while sizes[-1] * 2 <= top:
        sizes.append(sizes[-1] * 2)
    return np.array(sizes)


def box_counting_dimension(mask: np.ndarray, *, mode: str = "occupied", sizes=None) -> BoxCountingResult:
    """Box-counting dimension of a binary grid, eq. (13) of the paper.

    Steps as the paper gives them: (1) count the boxes N(δ) of edge δ needed to
    cover the set, (2) for several δ₁ > δ₂ > … > δ_m, (3) D is the slope of the
    least-squares line of ln N(δ) on ln(1/δ).

    Parameters
    ----------
    mask : ndarray of bool
    mode : {"occupied", "boundary"}
        See :mod:`fractscape.kernels.box_counting`.
    sizes : box edges in cells; default powers of two up to a quarter of the shorter
        side for ``occupied``, porespy's sizes for ``boundary``.

    Examples
    --------
    >>> box_counting_dimension(np.ones((64, 64), bool)).dimension
    2.0
    """
    if sizes is None:
        sizes = power_of_two_sizes(mask.shape) if mode == "occupied" else porespy_sizes(mask.shape)
    sizes = np.asarray(sizes, dtype=np.int64)
    counts = box_counts(mask, sizes, mode=mode)
    if np.any(counts == 0):
        raise ValueError("some box size counts no box: the set is empty (or has no boundary)")
    slope, r2 = _fit(np.log(1.0 / sizes), np.log(counts))
    return BoxCountingResult(dimension=round(slope, 12), r2=r2, sizes=sizes, counts=counts, mode=mode)


def segments_box_dimension(x0, y0, x1, y1, *, pixels: int, sizes, min_extent: float = 1e-12
                           ) -> BoxCountingResult:
    """Box-counting dimension (eq. (13)) of line segments drawn as 1-pixel lines.

    Parameters
    ----------
    x0, y0, x1, y1 : (n,) float arrays
        Segment ends in any unit, y up (a shoreline's vertices in site metres, a plant's side view).
    pixels : int
        Side of the square image; the segments' larger extent spans it.
    sizes : sequence of int
        Box edges in pixels.
    min_extent : float
        Smallest extent taken, so a degenerate drawing does not divide by zero.

    Returns
    -------
    BoxCountingResult
        As :func:`box_counting_dimension` on the drawn image.

    Notes
    -----
    The image is north-up: row 0 holds the largest y. Shorelines (:mod:`fractscape.water.shoreline`)
    and plant silhouettes (:mod:`fractscape.vegetation.tree`) are both measured here.
    """
    from ..kernels.raster import draw_lines

    x0, y0, x1, y1 = (np.asarray(a, dtype=np.float64) for a in (x0, y0, x1, y1))
    lo_x = min(float(x0.min()), float(x1.min()))
    lo_y = min(float(y0.min()), float(y1.min()))
    extent = max(max(float(x0.max()), float(x1.max())) - lo_x, max(float(y0.max()), float(y1.max())) - lo_y,
                 min_extent)
    scale = (pixels - 1) / extent
    mask = np.zeros((pixels, pixels), dtype=bool)
    draw_lines(mask, (x0 - lo_x) * scale, (pixels - 1) - (y0 - lo_y) * scale,
               (x1 - lo_x) * scale, (pixels - 1) - (y1 - lo_y) * scale)
    return box_counting_dimension(mask, sizes=np.asarray(sizes))


def hurst_from_variogram(height: np.ndarray, lags=None) -> HurstEstimate:
    """Hurst exponent H from γ(r) ∝ r^(2H): half the slope of ln γ on ln r.

    Parameters
    ----------
    height : (rows, cols) float array
        Heights (any unit), row 0 north.
    lags : sequence of int, optional
        Lags r in cells, each in 1 … max(rows, cols) − 1. Default lags: 1, 2, 4 … up to an
        eighth of the shorter side (at least 2 lags).

    Returns
    -------
    HurstEstimate
        ``hurst`` clipped to [0, 1], the fit's ``r2``, the ``lags`` (cells) and ``gamma``
        (γ(r), height units²). A flat grid (γ = 0) has no roughness to measure and gets H = 1
        (the smooth limit), with R² = 1.

    Raises
    ------
    ValueError
        If a lag lies outside 1 … max(rows, cols) − 1.

    Notes
    -----
    γ(r) = ½ · mean[(h(p + r) − h(p))²] over all pairs of cells r apart along rows and along
    columns (:func:`fractscape.kernels.variogram.variogram`); for a fractional Brownian
    surface γ(r) ∝ r^(2H) (Mandelbrot & Van Ness 1968), so H is half the least-squares slope
    of ln γ on ln r.
    """
    if lags is None:
        lags = power_of_two_sizes(height.shape, 1, 0.125)
        if lags.size < 2:
            lags = np.array([1, 2])
    lags = np.asarray(lags, dtype=np.int64)
    gamma = variogram(height, lags)
    if not np.all(gamma > 0):
        return HurstEstimate(hurst=1.0, r2=1.0, lags=lags, gamma=gamma)
    slope, r2 = _fit(np.log(lags.astype(float)), np.log(gamma))
    return HurstEstimate(hurst=float(np.clip(slope / 2.0, 0.0, 1.0)), r2=r2, lags=lags, gamma=gamma)


def local_dimension_map(height: np.ndarray, *, window: int = 32, stride: int = 8,
                        clamp=PAPER_DIMENSION_RANGE) -> np.ndarray:
    """Local profile dimension D = 2 − H per cell, for the vegetation stage's eq. (8-1).

    Parameters
    ----------
    height : (rows, cols) float array
        Heights (any unit), row 0 north.
    window : int, optional
        Side of the square windows in cells, ≥ 32 (box counting on a few metres is noise);
        cut to the grid's shorter side, and a grid shorter than 32 cells may use less.
    stride : int, optional
        Cells between window starts; the last windows are flush with the far edges.
    clamp : (float, float), optional
        Range the dimensions are clamped to; the paper's (1.2–1.8) by default.

    Returns
    -------
    (rows, cols) float64 array
        Local profile dimension of each cell, within ``clamp``.

    Raises
    ------
    ValueError
        If ``window`` < 32 on a grid whose shorter side is at least 32 cells.

    Notes
    -----
    H is fitted to the variogram at lags 1, 2, 4 … window/4 on windows of ``window`` cells
    every ``stride`` cells (half the least-squares slope of ln γ on ln r, clipped to [0, 1]),
    D = 2 − H is bilinearly interpolated between window centres, then clamped to the paper's
    range (1.2–1.8, III.B.1, eq. (8-1)). Flat windows read as the smooth limit H = 1, i.e.
    the lower clamp.
    """
    if window < 32 and min(height.shape) >= 32:
        raise ValueError("window must be at least 32 cells")
    window = min(window, *height.shape)
    lags = power_of_two_sizes((window, window), 1, 0.25)
    if lags.size < 2:
        lags = np.array([1, 2])
    r_centres, c_centres, gamma = local_variograms(height, window, stride, lags)
    logr = np.log(lags.astype(float))
    x = logr - logr.mean()
    positive = np.all(gamma > 0, axis=-1)
    logg = np.log(np.where(gamma > 0, gamma, 1.0))
    slope = (logg * x).sum(axis=-1) / (x * x).sum()
    hurst = np.where(positive, np.clip(slope / 2.0, 0.0, 1.0), 1.0)
    dim = 2.0 - hurst
    rows, cols = height.shape
    rr = np.interp(np.arange(rows), r_centres, np.arange(r_centres.size))
    cc = np.interp(np.arange(cols), c_centres, np.arange(c_centres.size))
    grid_r, grid_c = np.meshgrid(rr, cc, indexing="ij")
    from scipy.ndimage import map_coordinates

    full = map_coordinates(dim, [grid_r, grid_c], order=1, mode="nearest")
    return np.clip(full, clamp[0], clamp[1])
