"""Hurst exponent by rescaled-range (R/S) analysis, calibrated for its small-sample bias.

R/S analysis (thesis 1.3.1–1.3.2; Hurst 1951; Mandelbrot & Wallis 1969) fits
E[R/S](w) ∝ w^H over window lengths w. The plain fit is biased, so by default
the estimate is mapped back through a Monte Carlo calibration on exact
fractional Gaussian noise (Davies & Harte 1987) of the same shape and windows.

The series analysed are increments: fractional Gaussian noise (fGn) with Hurst
exponent H is the increment process of fractional Brownian motion with the same
H. For a heightmap, pass the row increments ``np.diff(height, axis=1)`` (shape
(rows, cols − 1)), not the heights.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._rng import derive_seed
from ..kernels.rescaled_range import merge_partials, rescaled_range, rescaled_range_partials

__all__ = ["HurstRS", "RSCalibration", "default_windows", "fgn_davies_harte", "rescaled_range_hurst",
           "rs_calibration"]

#: true H of the calibration grid
CALIBRATION_GRID = np.round(np.arange(0.05, 0.951, 0.05), 2)
CALIBRATION_GRID.flags.writeable = False
#: samples (replicates × m × n) of fGn per calibration grid point, before the bounds below
CALIBRATION_SAMPLES = 4_000_000
#: fewest and most Monte Carlo replicates per grid point
CALIBRATION_REPLICATES = (8, 400)
#: at most this many samples of fGn are held at once while calibrating
_CHUNK_SAMPLES = 2_000_000
_CALIBRATION_SEED = 0x4857_5253          # "HWRS": fixed, so the calibration is reproducible


@dataclass(frozen=True)
class HurstRS:
    """Result of :func:`rescaled_range_hurst`."""

    hurst: float              # calibrated H if ``calibrated``, else the raw slope
    raw_hurst: float          # slope of ln(mean R/S) on ln w
    r2: float                 # R² of that fit
    windows: np.ndarray       # window lengths w, samples (int64)
    rs: np.ndarray            # mean R/S per window length
    n: int                    # samples per series
    series: int               # number of series m
    calibrated: bool
    calibration_se: float = math.nan   # Monte Carlo standard error of ``hurst`` from the calibration


@dataclass(frozen=True)
class RSCalibration:
    """Mean raw R/S estimate of exact fGn for each true H, for one (m, n, windows)."""

    hurst: np.ndarray         # true H of the grid
    raw_mean: np.ndarray      # mean raw estimate over the replicates (made non-decreasing)
    raw_sd: np.ndarray        # standard deviation of one raw estimate
    replicates: int
    series: int
    n: int
    windows: np.ndarray

    @property
    def raw_se(self) -> np.ndarray:
        """Monte Carlo standard error of ``raw_mean``."""
        return self.raw_sd / math.sqrt(self.replicates)

    def invert(self, raw: float) -> tuple[float, float]:
        """Calibrated H for a raw estimate, and its standard error from the calibration's own noise.

        Inside the table: linear interpolation of true H on mean raw estimate. Outside it:
        linear extrapolation along the end segment, clipped to [0, 1].
        """
        x, y = self.raw_mean, self.hurst
        if raw < x[0]:
            h = y[0] + (raw - x[0]) * (y[1] - y[0]) / max(x[1] - x[0], 1e-12)
        elif raw > x[-1]:
            h = y[-1] + (raw - x[-1]) * (y[-1] - y[-2]) / max(x[-1] - x[-2], 1e-12)
        else:
            h = float(np.interp(raw, x, y))
        # an error δ in the table's raw mean moves the inverse by δ / (d raw / d H)
        gain = np.gradient(self.raw_mean, self.hurst)
        se = float(np.interp(h, y, self.raw_se / np.maximum(gain, 1e-12)))
        return float(np.clip(h, 0.0, 1.0)), se


def _autocovariance(hurst: float, lags: np.ndarray) -> np.ndarray:
    """γ(k) = ½(|k+1|^{2H} − 2|k|^{2H} + |k−1|^{2H}) of unit-variance fGn."""
    k = np.abs(lags.astype(np.float64))
    two_h = 2.0 * hurst
    return 0.5 * (np.abs(k + 1.0) ** two_h - 2.0 * k ** two_h + np.abs(k - 1.0) ** two_h)


def _circulant_sqrt_eigenvalues(n: int, hurst: float) -> np.ndarray:
    """√(λ / 2n) of the circulant embedding of size 2n, checked non-negative."""
    size = 2 * n
    row = _autocovariance(hurst, np.arange(n + 1))
    row = np.concatenate([row, row[-2:0:-1]])            # γ(0) … γ(n), γ(n−1) … γ(1)
    eigenvalues = np.fft.fft(row).real
    if eigenvalues.min() < -1e-10 * max(eigenvalues.max(), 1.0):
        raise ValueError(f"the circulant embedding of fGn (n={n}, H={hurst}) has a negative eigenvalue "
                         f"({eigenvalues.min():.3g}); Davies–Harte cannot give exact samples")
    return np.sqrt(np.clip(eigenvalues, 0.0, None) / size)


def fgn_davies_harte(n: int, hurst: float, *, seed: int, count: int = 1) -> np.ndarray:
    """Exact fractional Gaussian noise of unit variance by circulant embedding (Davies & Harte 1987).

    Parameters
    ----------
    n : int ≥ 1
        Samples per series.
    hurst : float in (0, 1)
        Hurst exponent H; 0.5 is white noise.
    seed : int
        Seed of ``numpy.random.Generator(PCG64(seed))``; equal arguments give equal output.
    count : int ≥ 1
        Number of independent series.

    Returns
    -------
    ndarray of float64, shape (count, n)

    Raises
    ------
    ValueError
        If an argument is out of range, or the embedding has a negative eigenvalue
        (not expected for 0 < H < 1, but checked).

    Notes
    -----
    The autocovariance of unit-variance fGn is

        γ(k) = ½ (|k+1|^{2H} − 2|k|^{2H} + |k−1|^{2H}),

    so the lag-1 autocorrelation is 2^{2H−1} − 1. The symmetric Toeplitz covariance of
    n samples is embedded in the circulant matrix of size M = 2n with first row
    γ(0), …, γ(n), γ(n−1), …, γ(1), whose eigenvalues λ are the FFT of that row. With
    Z₁, Z₂ independent standard normal vectors of length M, the real and imaginary
    parts of FFT(√(λ/M) · (Z₁ + iZ₂)) are two independent Gaussian vectors with exactly
    the circulant covariance; their first n entries are two exact fGn series (Davies &
    Harte 1987; Wood & Chan 1994, §2). Each FFT therefore yields two of the ``count``
    series.

    References
    ----------
    .. [1] R. B. Davies and D. S. Harte, "Tests for Hurst effect", Biometrika 74(1),
           95–101, 1987.
    .. [2] A. T. A. Wood and G. Chan, "Simulation of stationary Gaussian processes in
           [0, 1]^d", J. Comput. Graph. Stat. 3(4), 409–432, 1994.

    Examples
    --------
    >>> fgn_davies_harte(1000, 0.7, seed=1, count=3).shape
    (3, 1000)
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer ≥ 1, got {n!r}")
    if not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be an integer ≥ 1, got {count!r}")
    if not 0.0 < hurst < 1.0:
        raise ValueError(f"hurst must lie in (0, 1), got {hurst!r}")
    root = _circulant_sqrt_eigenvalues(int(n), float(hurst))
    return _fgn_from_normals(root, _complex_normals(seed, (count + 1) // 2, 2 * n), n, count)


def _complex_normals(seed: int, pairs: int, size: int) -> np.ndarray:
    """Z₁ + iZ₂ for ``pairs`` FFTs of ``size`` points, from ``Generator(PCG64(seed))``."""
    z = np.random.Generator(np.random.PCG64(seed)).standard_normal((pairs, 2, size))
    return z[:, 0] + 1j * z[:, 1]


def _fgn_from_normals(root: np.ndarray, normals: np.ndarray, n: int, count: int) -> np.ndarray:
    """``count`` fGn series of n samples from the embedding's √(λ/M) and complex normals."""
    sample = np.fft.fft(root * normals, axis=-1)[:, :n]
    out = np.empty((2 * normals.shape[0], n), dtype=np.float64)
    out[0::2] = sample.real
    out[1::2] = sample.imag
    return out[:count]


def default_windows(n: int) -> np.ndarray:
    """Window lengths for series of n samples: 16 log-spaced sizes from 10 to n // 4, unique integers.

    Parameters
    ----------
    n : int
        Samples per series, ≥ 36.

    Returns
    -------
    1-D int64 array
        Window lengths in samples, ascending and distinct (up to 16, rounded to the nearest
        integer).

    Raises
    ------
    ValueError
        If n < 36: too short for two distinct sizes.

    Notes
    -----
    Below n = 320 the smallest window drops towards 8 samples (n // 32, at least 8), so short
    series keep a usable range; the largest is a quarter of the series, so every size
    has at least 4 windows per series.

    Examples
    --------
    >>> default_windows(255).tolist()[:4], int(default_windows(255)[-1])
    ([8, 9, 11, 12], 63)
    """
    largest = n // 4
    smallest = max(8, min(10, n // 32))
    if largest <= smallest:
        raise ValueError(f"series of {n} samples are too short for R/S analysis (need at least 36)")
    sizes = np.logspace(math.log10(smallest), math.log10(largest), 16)
    return np.unique(np.round(sizes).astype(np.int64))


def _fit_rows(logw: np.ndarray, logrs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares slope and R² of each row of ``logrs`` on ``logw``."""
    x = logw - logw.mean()
    y = logrs - logrs.mean(axis=-1, keepdims=True)
    slope = (y * x).sum(axis=-1) / (x * x).sum()
    residual = y - slope[..., None] * x
    total = (y * y).sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        r2 = np.where(total > 0, 1.0 - (residual * residual).sum(axis=-1) / total, 1.0)
    return slope, r2


def _checked_windows(windows, n: int) -> np.ndarray:
    windows = default_windows(n) if windows is None else np.unique(np.asarray(windows, dtype=np.int64))
    if windows.ndim != 1 or windows.size < 2:
        raise ValueError("windows must hold at least two distinct window sizes")
    if windows.min() < 2 or windows.max() > n:
        raise ValueError(f"window sizes must lie in 2 … {n} (the series length), "
                         f"got {windows.min()} … {windows.max()}")
    return windows


def rs_calibration(series: int, n: int, windows=None) -> RSCalibration:
    """The calibration table for ``series`` (m) series of n samples and these windows (cached).

    Parameters
    ----------
    series : int
        Number of series m, ≥ 1.
    n : int
        Samples per series.
    windows : sequence of int, optional
        Window lengths w in samples, at least two distinct ones, each in 2 … n; default
        :func:`default_windows`.

    Returns
    -------
    RSCalibration
        For each true H of :data:`CALIBRATION_GRID`: ``raw_mean`` (made non-decreasing) and
        ``raw_sd`` of the raw estimates, with ``replicates``, ``series``, ``n`` and
        ``windows``; its arrays are read-only.

    Raises
    ------
    ValueError
        If ``series`` is not an integer ≥ 1, or the windows are fewer than two distinct sizes
        or leave 2 … n (n < 36 without ``windows``).

    Notes
    -----
    For each true H on :data:`CALIBRATION_GRID` (0.05 … 0.95), ``replicates`` stacks of
    shape (m, n) of exact fGn (:func:`fgn_davies_harte`) are analysed exactly as
    :func:`rescaled_range_hurst` analyses data; the table holds the mean and spread of
    the raw estimates. Replicates: ``CALIBRATION_SAMPLES / (m·n)``, bounded to
    ``CALIBRATION_REPLICATES``. The same random numbers serve every grid point (common
    random numbers), which makes the map smooth in H, so its errors are mostly a shared
    offset of about ``raw_se`` rather than wiggles that could break monotonicity.
    Deterministic: the seed is fixed. Tables are cached in memory and, where the Numba cache
    folder is set, on disk.
    """
    if not isinstance(series, (int, np.integer)) or series < 1:
        raise ValueError(f"series must be an integer ≥ 1, got {series!r}")
    windows = _checked_windows(windows, int(n))
    return _calibration_table(int(series), int(n), tuple(int(w) for w in windows))


@functools.lru_cache(maxsize=32)
def _calibration_table(m: int, n: int, windows: tuple[int, ...]) -> RSCalibration:
    """The table, from the on-disk cache when a run already made it (it is deterministic): the
    kernel cache folder, under a hash of this module's source and the windows
    (:func:`fractscape.calibration.cached_tables`)."""
    from ..calibration import cached_tables

    def compute() -> dict:
        table = _compute_calibration_table(m, n, windows)
        return {"raw_mean": table.raw_mean, "raw_sd": table.raw_sd, "replicates": np.int64(table.replicates)}

    data = cached_tables(f"rs-calibration-{m}x{n}", Path(__file__).read_bytes() + repr((m, n, windows)).encode(),
                         compute, ("raw_mean", "raw_sd", "replicates"))
    windows_array = np.array(windows, dtype=np.int64)
    windows_array.flags.writeable = False
    return RSCalibration(hurst=CALIBRATION_GRID, raw_mean=data["raw_mean"], raw_sd=data["raw_sd"],
                         replicates=int(data["replicates"]), series=m, n=n, windows=windows_array)


def _compute_calibration_table(m: int, n: int, windows: tuple[int, ...]) -> RSCalibration:
    sizes = np.array(windows, dtype=np.int64)
    logw = np.log(sizes.astype(np.float64))
    low, high = CALIBRATION_REPLICATES
    replicates = int(min(high, max(low, math.ceil(CALIBRATION_SAMPLES / (m * n)))))
    per_chunk = max(1, min(replicates, _CHUNK_SAMPLES // (m * n)))
    raw = np.empty((CALIBRATION_GRID.size, replicates))
    roots = [_circulant_sqrt_eigenvalues(n, float(h)) for h in CALIBRATION_GRID]
    for c, first in enumerate(range(0, replicates, per_chunk)):
        count = min(per_chunk, replicates - first)
        # the same normals for every H (common random numbers): exactly what
        # fgn_davies_harte(n, h, seed=seed, count=count * m) draws, generated once
        seed = derive_seed(_CALIBRATION_SEED, m, n, c)
        normals = _complex_normals(seed, (count * m + 1) // 2, 2 * n)
        for g, root in enumerate(roots):
            sample = _fgn_from_normals(root, normals, n, count * m)
            rs = merge_partials(*rescaled_range_partials(sample, sizes), groups=count)
            raw[g, first:first + count] = _fit_rows(logw, np.log(rs.reshape(count, -1)))[0]
    raw_mean = np.maximum.accumulate(raw.mean(axis=1))
    raw_sd = raw.std(axis=1, ddof=1)
    for array in (raw_mean, raw_sd, sizes):
        array.flags.writeable = False
    return RSCalibration(hurst=CALIBRATION_GRID, raw_mean=raw_mean, raw_sd=raw_sd, replicates=replicates,
                         series=m, n=n, windows=sizes)


def rescaled_range_hurst(series, *, windows=None, calibrate: bool = True) -> HurstRS:
    """Hurst exponent H of increments by rescaled-range analysis (thesis 1.3.2, item 3).

    Parameters
    ----------
    series : array_like, shape (n,) or (m, n)
        One series, or m independent series of equal length pooled into one estimate
        (e.g. ``np.diff(height, axis=1)``: the row increments of a heightmap indexed
        (row, col)). Increments, not a cumulative walk: white noise has H = 0.5.
    windows : sequence of int, optional
        Window lengths w in samples, each in 2 … n; default :func:`default_windows`.
    calibrate : bool
        Map the raw slope through :func:`rs_calibration` for this shape and these
        windows (default). The first call for a new (m, n, windows) runs the Monte
        Carlo calibration (seconds: about 4 million fGn samples per grid point); later
        calls reuse it.

    Returns
    -------
    HurstRS
        ``hurst`` (calibrated when ``calibrate``), ``raw_hurst``, ``r2``, ``windows``,
        ``rs``, ``n``, ``series``, ``calibrated`` and ``calibration_se``.

    Raises
    ------
    ValueError
        If the series are too short for the windows, not finite, or flat in every window
        of some size.

    Notes
    -----
    For each window length w every series is cut into ⌊n/w⌋ non-overlapping windows;
    in each, with x̄ the window mean (thesis 1.3.2),

        Y(t) = Σ_{i≤t} (xᵢ − x̄),   R = max Y − min Y,   S = √((1/w) Σ (xᵢ − x̄)²),

    and R/S is averaged over all windows of all series
    (:func:`fractscape.kernels.rescaled_range.rescaled_range`). Since
    E[R/S](w) ∝ w^H (Hurst 1951; Mandelbrot & Wallis 1969), the raw estimate is the
    least-squares slope of ln(mean R/S) on ln w.

    That power law holds only asymptotically, so the plain slope is biased. At small w
    the expected R/S of independent samples lies above c·√w: Anis & Lloyd (1976) give
    it exactly, E[R/S](w) = Γ((w−1)/2) / (√π Γ(w/2)) · Σ_{i=1}^{w−1} √((w−i)/i), whose
    log-log slope is above ½ and falls towards ½ only as w grows (Peters 1994, ch. 4,
    uses this as the null curve). White noise therefore reads high. For persistent
    series a window of w samples sees only correlations shorter than w and is
    mean-adjusted by its own mean, so R/S grows more slowly than w^H and the slope reads
    low. Measured with :func:`default_windows`: mean raw 0.528 for H = 0.5 and 0.785
    for H = 0.8 at one series of n = 100 000; 0.589 and 0.774 for a (256, 255) stack.
    The bias depends on n, on the windows and, through the averaging, on m — hence the
    calibration is done for the very shape and windows of the data: exact fGn (Davies
    & Harte 1987) for true H on a grid gives the monotone map true H → mean raw
    estimate, and the calibrated H is its inverse at the observed raw slope (linear
    interpolation). This removes the bias of the mean estimate; it cannot remove the
    estimator's scatter (``raw_sd`` of :func:`rs_calibration` divided by the map's
    slope: about 0.015 for one series of 100 000 samples, 0.005 for a (256, 255)
    stack). ``calibration_se`` is the Monte Carlo error of the map itself.

    References
    ----------
    .. [1] H. E. Hurst, "Long-term storage capacity of reservoirs", Trans. Am. Soc.
           Civ. Eng. 116, 770–799, 1951.
    .. [2] B. B. Mandelbrot and J. R. Wallis, "Robustness of the rescaled range R/S in
           the measurement of noncyclic long run statistical dependence", Water Resour.
           Res. 5(5), 967–988, 1969.
    .. [3] A. A. Anis and E. H. Lloyd, "The expected value of the adjusted rescaled Hurst
           range of independent normal summands", Biometrika 63(1), 111–116, 1976.
    .. [4] E. E. Peters, *Fractal Market Analysis*, Wiley, 1994 (ch. 4: the expected R/S
           of independent samples).
    .. [5] R. B. Davies and D. S. Harte, "Tests for Hurst effect", Biometrika 74(1),
           95–101, 1987.

    Examples
    --------
    >>> x = fgn_davies_harte(20_000, 0.5, seed=3)
    >>> round(rescaled_range_hurst(x, calibrate=False).raw_hurst, 2)   # white noise reads high
    0.56
    >>> round(rescaled_range_hurst(x).hurst, 2)   # seconds: calibrates  # doctest: +SKIP
    0.53
    """
    data = np.asarray(series, dtype=np.float64)
    if data.ndim == 1:
        data = data[None, :]
    if data.ndim != 2 or data.size == 0:
        raise ValueError("series must be a non-empty 1-D series or a 2-D (series, sample) stack")
    m, n = data.shape
    sizes = _checked_windows(windows, n)
    rs = rescaled_range(data, sizes)
    if not np.all(np.isfinite(rs)):
        flat = sizes[~np.isfinite(rs)].tolist()
        raise ValueError(f"every window is flat (S = 0) at window sizes {flat}: R/S is undefined")
    rs.flags.writeable = False
    raw, r2 = _fit_rows(np.log(sizes.astype(np.float64)), np.log(rs))
    raw, r2 = float(raw), float(r2)
    hurst, se = raw, math.nan
    if calibrate:
        hurst, se = _calibration_table(m, n, tuple(int(w) for w in sizes)).invert(raw)
    sizes.flags.writeable = False
    return HurstRS(hurst=hurst, raw_hurst=raw, r2=r2, windows=sizes, rs=rs, n=n, series=m,
                   calibrated=calibrate, calibration_se=se)
