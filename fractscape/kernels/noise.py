"""Gradient noise and fractal sums of it (thesis 2.3 and 3.1.1).

Perlin and simplex noise in 2-D with hashed gradients, summed over octaves as
fBm, ridged or billow fractals. Noise is evaluated at the cell centres' site
coordinates in metres divided by the layer's wavelength, so features keep their
size in metres whatever the cell size, and any tile of the grid gives the same
values as the whole grid.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._jit import helper, kernel
from .._rng import derive_seed, hash_cell, stream_key
from ._tile import resolve_tile

__all__ = ["BASES", "FRACTALS", "perlin", "simplex", "fractal_value", "ROWS_PER_CHUNK", "octave_seeds",
           "fractal_noise", "cell_distance"]

BASES = ("perlin", "simplex")
FRACTALS = ("fbm", "ridged", "billow", "none")

_SQRT_HALF = math.sqrt(0.5)
# Scales that map each basis onto [-1, 1] with unit-length gradients. Perlin's
# extreme is √½ (the cell centre, all four gradients pointing at it). For simplex
# with the (½ − r²)⁴ kernel the extreme was found numerically (dense scan and
# Nelder–Mead over five seeds: 1/99.2043 to 15 digits); tests/test_noise.py
# checks the range.
_PERLIN_SCALE = math.sqrt(2.0)
_SIMPLEX_SCALE = 99.204334582718712
_F2 = 0.5 * (math.sqrt(3.0) - 1.0)
_G2 = (3.0 - math.sqrt(3.0)) / 6.0


#: the 8 unit gradients: the axes and the diagonals
_GRAD_X = np.array([1.0, -1.0, 0.0, 0.0, _SQRT_HALF, _SQRT_HALF, -_SQRT_HALF, -_SQRT_HALF])
_GRAD_Y = np.array([0.0, 0.0, 1.0, -1.0, _SQRT_HALF, -_SQRT_HALF, _SQRT_HALF, -_SQRT_HALF])


@helper()
def _gradient(h):
    """One of the 8 unit gradients (gx, gy), picked by hash ``h``."""
    k = np.int64(h & np.uint64(7))
    return _GRAD_X[k], _GRAD_Y[k]


@helper()
def _gradient_dot(h, dx, dy):
    """Dot product of (dx, dy) with the gradient of hash ``h``."""
    gx, gy = _gradient(h)
    return gx * dx + gy * dy


@helper()
def _fade(t):
    """Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³ (C² continuous noise)."""
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0)


@helper()
def perlin(x, y, seed):
    """Perlin gradient noise at (x, y), in [-1, 1]; zero at every integer lattice point.

    Parameters
    ----------
    x, y : float
        Position in lattice units (lattice points at the integers).
    seed : int
        Keys the gradients: lattice point (i, j) takes one of 8 unit gradients by a hash of
        (seed, stream 1, i, j).

    Returns
    -------
    float
        The noise value in [-1, 1].

    Notes
    -----
    The four corner dot products are blended with Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³ and
    scaled by √2 onto [-1, 1] (the extreme of unit gradients is √½).
    """
    return _perlin_keyed(x, y, stream_key(seed, 1))


@helper()
def _perlin_keyed(x, y, key):
    fx0 = math.floor(x)
    fy0 = math.floor(y)
    ix = np.int64(fx0)
    iy = np.int64(fy0)
    dx = x - fx0
    dy = y - fy0
    v = _fade(dy)
    a0, b0 = _column_coefficients(hash_cell(key, ix, iy), hash_cell(key, ix, iy + 1), dy, v)
    a1, b1 = _column_coefficients(hash_cell(key, ix + 1, iy), hash_cell(key, ix + 1, iy + 1), dy, v)
    return _perlin_from_columns(a0, b0, a1, b1, dx, _fade(dx))


@helper()
def _column_coefficients(h_low, h_high, dy, v):
    """(A, B) of one lattice column at a row: the v-lerp of its two gradients' dot products,
    A·dx + B = g₀·(dx, dy) + v·(g₁·(dx, dy − 1) − g₀·(dx, dy)), as a linear function of dx."""
    g0x, g0y = _gradient(h_low)
    g1x, g1y = _gradient(h_high)
    return _gradient_coefficients(g0x, g0y, g1x, g1y, dy, v)


@helper()
def _gradient_coefficients(g0x, g0y, g1x, g1y, dy, v):
    return g0x + v * (g1x - g0x), g0y * dy + v * (g1y * (dy - 1.0) - g0y * dy)


@helper()
def _perlin_from_columns(a0, b0, a1, b1, dx, u):
    """Perlin noise from its cell's two column coefficients: lerp in u of A₀·dx + B₀ and A₁·(dx − 1) + B₁.

    The bilinear blend of the four corner dot products, taken in v first (per column, shared by
    a row's pixels) and then in u; ``_perlin_keyed`` and the row kernel both use it, so they agree
    bit for bit."""
    left = a0 * dx + b0
    right = a1 * (dx - 1.0) + b1
    return _PERLIN_SCALE * (left + u * (right - left))


@helper()
def _corner(key, i, j, dx, dy):
    t = 0.5 - dx * dx - dy * dy
    if t <= 0.0:
        return 0.0
    t *= t
    return t * t * _gradient_dot(hash_cell(key, i, j), dx, dy)


@helper()
def simplex(x, y, seed):
    """2-D simplex noise at (x, y) (Perlin 2001, after Gustavson's reference), in [-1, 1].

    Parameters
    ----------
    x, y : float
        Position in lattice units (lattice points at the integers).
    seed : int
        Keys the gradients: lattice point (i, j) takes one of 8 unit gradients by a hash of
        (seed, stream 2, i, j).

    Returns
    -------
    float
        The noise value in [-1, 1].

    Notes
    -----
    Sum over the three simplex corners of max(0, ½ − r²)⁴ · g·(dx, dy), scaled onto [-1, 1] by the
    numerically found extreme (``_SIMPLEX_SCALE``).
    """
    return _simplex_keyed(x, y, stream_key(seed, 2))


@helper()
def _simplex_keyed(x, y, key):
    s = (x + y) * _F2
    fi = math.floor(x + s)
    fj = math.floor(y + s)
    t = (fi + fj) * _G2
    x0 = x - (fi - t)
    y0 = y - (fj - t)
    i = np.int64(fi)
    j = np.int64(fj)
    if x0 > y0:
        i1, j1 = 1, 0
    else:
        i1, j1 = 0, 1
    x1 = x0 - i1 + _G2
    y1 = y0 - j1 + _G2
    x2 = x0 - 1.0 + 2.0 * _G2
    y2 = y0 - 1.0 + 2.0 * _G2
    n = _corner(key, i, j, x0, y0) + _corner(key, i + i1, j + j1, x1, y1) + _corner(key, i + 1, j + 1, x2, y2)
    return _SIMPLEX_SCALE * n


@helper()
def fractal_value(x, y, octave_keys, lacunarity, gain, basis, fractal):
    """Octave sum at (x, y), mapped to [0, 1].

    Parameters
    ----------
    x, y : float
        Position in lattice units of the first octave (site metres divided by the wavelength).
    octave_keys : (octaves,) uint64 array
        Hash state of each octave, ``stream_key(octave seed, 1)`` for Perlin, ``(…, 2)`` for simplex.
    lacunarity : float
        Frequency ratio between octaves.
    gain : float
        Amplitude ratio between octaves.
    basis : int
        Index into ``BASES``: 0 Perlin, 1 simplex.
    fractal : int
        Index into ``FRACTALS``: 0 fbm, 1 ridged, 2 billow, 3 none.

    Returns
    -------
    float
        f in [0, 1] (clipped).

    Notes
    -----
    With nᵢ = n(lacⁱx, lacⁱy) the basis noise of octave i::

        fbm:    f = ½ + ½ · Σᵢ gainⁱ · n(lacⁱx, lacⁱy) / Σᵢ gainⁱ   (thesis 3.1.1)
        ridged: f = Σᵢ gainⁱ · (1 − |nᵢ|)² / Σᵢ gainⁱ
        billow: f = Σᵢ gainⁱ · |nᵢ| / Σᵢ gainⁱ
        none:   f = ½ + ½ · n(x, y) (one octave)
    """
    total = 0.0
    norm = 0.0
    amp = 1.0
    freq = 1.0
    octaves = octave_keys.size if fractal != 3 else 1
    for o in range(octaves):
        if basis == 0:
            n = _perlin_keyed(x * freq, y * freq, octave_keys[o])
        else:
            n = _simplex_keyed(x * freq, y * freq, octave_keys[o])
        if fractal == 1:
            r = 1.0 - abs(n)
            total += amp * r * r
        elif fractal == 2:
            total += amp * abs(n)
        else:
            total += amp * n
        norm += amp
        amp *= gain
        freq *= lacunarity
    value = total / norm
    if fractal == 0 or fractal == 3:
        value = 0.5 + 0.5 * value
    return min(max(value, 0.0), 1.0)


@helper()
def _hash_lattice_row(gx, gy, key, ix0, iy, count):
    """Gradients of lattice points (ix0 … ix0 + count − 1, iy) into gx, gy."""
    for j in range(count):
        gx[j], gy[j] = _gradient(hash_cell(key, ix0 + j, iy))


ROWS_PER_CHUNK = 32     # rows a thread takes at once: scratch and cached lattice rows live per chunk


@kernel(parallel=True)
def _perlin_rows_kernel(out, row0, col0, rows_total, cell, inv_wavelength, octave_keys,
                        lacunarity, gain, fractal):
    """Perlin fractal sums, octave loop outside the pixel loop of each row.

    A pixel's x is the same in every row, so its lattice column, dx and fade u are computed once
    per octave. Per row and octave the lattice rows iy, iy + 1 are hashed only when iy changes
    (consecutive rows share them; the chunk keeps them per octave), and each lattice column's
    coefficients (A, B) are computed once; the pixel loop is then two pairs of loads and a few
    multiply-adds (``_perlin_from_columns``), equal bit for bit to :func:`perlin`.
    """
    rows, cols = out.shape
    depth = rows_total * cell
    octaves = octave_keys.size if fractal != 3 else 1
    norm = 0.0
    amp = 1.0
    for o in range(octaves):
        norm += amp
        amp *= gain
    column = np.empty((octaves, cols), dtype=np.int64)
    dxs = np.empty((octaves, cols))
    fades = np.empty((octaves, cols))
    first = np.empty(octaves, dtype=np.int64)
    span = 2
    freq = 1.0
    for o in range(octaves):
        ix0 = np.int64(math.floor((col0 + 0.5) * cell * inv_wavelength * freq))
        first[o] = ix0
        for c in range(cols):
            x = (col0 + c + 0.5) * cell * inv_wavelength * freq
            fx = math.floor(x)
            column[o, c] = np.int64(fx) - ix0
            dxs[o, c] = x - fx
            fades[o, c] = _fade(x - fx)
        span = max(span, column[o, cols - 1] + 2)
        freq *= lacunarity
    for chunk in prange((rows + ROWS_PER_CHUNK - 1) // ROWS_PER_CHUNK):
        acc = np.empty(cols)
        a = np.empty(span)
        b = np.empty(span)
        gx = np.empty((octaves, 2, span))
        gy = np.empty((octaves, 2, span))
        cached = np.empty(octaves, dtype=np.int64)
        valid = np.zeros(octaves, dtype=np.bool_)
        for r in range(chunk * ROWS_PER_CHUNK, min(rows, (chunk + 1) * ROWS_PER_CHUNK)):
            acc[:] = 0.0
            y = (depth - (row0 + r + 0.5) * cell) * inv_wavelength
            amp = 1.0
            freq = 1.0
            for o in range(octaves):
                yf = y * freq
                fy0 = math.floor(yf)
                iy = np.int64(fy0)
                dy = yf - fy0
                v = _fade(dy)
                count = column[o, cols - 1] + 2
                if not valid[o] or iy != cached[o]:
                    if valid[o] and iy == cached[o] - 1:       # a row further south: old iy is the new iy + 1
                        gx[o, 1, :count] = gx[o, 0, :count]
                        gy[o, 1, :count] = gy[o, 0, :count]
                        _hash_lattice_row(gx[o, 0], gy[o, 0], octave_keys[o], first[o], iy, count)
                    else:
                        _hash_lattice_row(gx[o, 0], gy[o, 0], octave_keys[o], first[o], iy, count)
                        _hash_lattice_row(gx[o, 1], gy[o, 1], octave_keys[o], first[o], iy + 1, count)
                    cached[o] = iy
                    valid[o] = True
                for j in range(count):
                    a[j], b[j] = _gradient_coefficients(gx[o, 0, j], gy[o, 0, j], gx[o, 1, j], gy[o, 1, j], dy, v)
                if fractal == 1:
                    for c in range(cols):
                        j = column[o, c]
                        r_ = 1.0 - abs(_perlin_from_columns(a[j], b[j], a[j + 1], b[j + 1], dxs[o, c], fades[o, c]))
                        acc[c] += amp * r_ * r_
                elif fractal == 2:
                    for c in range(cols):
                        j = column[o, c]
                        acc[c] += amp * abs(_perlin_from_columns(a[j], b[j], a[j + 1], b[j + 1], dxs[o, c],
                                                                 fades[o, c]))
                else:
                    for c in range(cols):
                        j = column[o, c]
                        acc[c] += amp * _perlin_from_columns(a[j], b[j], a[j + 1], b[j + 1], dxs[o, c], fades[o, c])
                amp *= gain
                freq *= lacunarity
            for c in range(cols):
                value = acc[c] / norm
                if fractal == 0 or fractal == 3:
                    value = 0.5 + 0.5 * value
                out[r, c] = min(max(value, 0.0), 1.0)


@kernel(parallel=True)
def _fractal_noise_kernel(out, row0, col0, rows_total, cell, inv_wavelength, octave_seeds,
                          lacunarity, gain, basis, fractal):
    stream = 1 if basis == 0 else 2
    octave_keys = np.empty(octave_seeds.size, dtype=np.uint64)
    for o in range(octave_seeds.size):
        octave_keys[o] = stream_key(octave_seeds[o], stream)
    cols = out.shape[1]
    depth = rows_total * cell
    for r in prange(out.shape[0]):
        y = (depth - (row0 + r + 0.5) * cell) * inv_wavelength
        for c in range(cols):
            x = (col0 + c + 0.5) * cell * inv_wavelength
            out[r, c] = fractal_value(x, y, octave_keys, lacunarity, gain, basis, fractal)


def octave_seeds(seed: int, layer: int, octaves: int) -> np.ndarray:
    """One int64 seed per octave, derived by hashing (seed, layer, octave).

    Parameters
    ----------
    seed : int
        The seed to derive from.
    layer : int
        The layer, the first key word.
    octaves : int
        Number of octaves.

    Returns
    -------
    (octaves,) int64 array
        ``derive_seed(seed, layer, o)`` for o = 0 … octaves − 1.
    """
    return np.array([derive_seed(seed, layer, o) for o in range(octaves)], dtype=np.int64)


def fractal_noise(shape: tuple[int, int], *, cell_size_m: float, wavelength_m: float, seed: int,
                  layer: int = 0, basis: str = "perlin", fractal: str = "fbm", octaves: int = 6,
                  lacunarity: float = 2.0, gain: float = 0.5,
                  tile: tuple[int, int, int, int] | None = None) -> np.ndarray:
    """Fractal gradient noise on the site grid, in [0, 1].

    f(x, y) = Σ_{i<octaves} gainⁱ · Noise(lacunarityⁱ · x/λ, lacunarityⁱ · y/λ), normalised by
    the amplitude sum Σ gainⁱ (thesis 3.1.1), with x, y the cell centres in metres
    (docs/site-frame.md) and λ = ``wavelength_m`` the size of the first octave's lattice cell.

    Parameters
    ----------
    shape : (rows, cols) of the whole site grid
    basis : {"perlin", "simplex"}
    fractal : {"fbm", "ridged", "billow", "none"}
    octaves, lacunarity, gain
        Octave count (≥ 1), frequency ratio (> 1) and amplitude ratio (> 0) between octaves.
        With gain = lacunarity^(−H) the sum has Hurst exponent H (docs/science.md).
    seed, layer
        Octave i uses the seed hash(seed, layer, i); the same (seed, layer) gives the same field.
    tile : (row0, col0, rows, cols), optional
        Compute only this block; equal bit for bit to the same block of the whole grid.

    Returns
    -------
    ndarray of float64, shape (rows, cols) or the tile's, values in [0, 1]
    """
    rows_total, cols_total = (int(v) for v in shape)
    if basis not in BASES or fractal not in FRACTALS:
        raise ValueError(f"basis must be one of {BASES} and fractal one of {FRACTALS}")
    if not (octaves >= 1 and lacunarity > 1.0 and gain > 0.0 and wavelength_m > 0 and cell_size_m > 0):
        raise ValueError("need octaves ≥ 1, lacunarity > 1, gain > 0, wavelength_m > 0, cell_size_m > 0")
    row0, col0, rows, cols = resolve_tile(shape, tile)
    out = np.empty((rows, cols), dtype=np.float64)
    seeds = octave_seeds(seed, layer, int(octaves))
    if basis == "perlin":
        keys = np.array([stream_key(s, 1) for s in seeds], dtype=np.uint64)
        _perlin_rows_kernel(out, int(row0), int(col0), rows_total, float(cell_size_m), 1.0 / float(wavelength_m),
                            keys, float(lacunarity), float(gain), FRACTALS.index(fractal))
    else:
        _fractal_noise_kernel(out, int(row0), int(col0), rows_total, float(cell_size_m), 1.0 / float(wavelength_m),
                              seeds, float(lacunarity), float(gain), BASES.index(basis), FRACTALS.index(fractal))
    return out


@kernel()
def _cell_distance_kernel(out, cell, pitch, key, depth):
    rows, cols = out.shape
    for i in range(rows):
        y = depth - (i + 0.5) * cell
        fy = y / pitch
        ly = int(math.floor(fy))
        for j in range(cols):
            x = (j + 0.5) * cell
            fx = x / pitch
            lx = int(math.floor(fx))
            best = 1e300
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    h = hash_cell(key, lx + dx, ly + dy)
                    px = lx + dx + 0.1 + 0.8 * (np.float64(h >> np.uint64(40)) / 16777216.0)
                    py = ly + dy + 0.1 + 0.8 * (np.float64((h >> np.uint64(16)) & np.uint64(0xFFFFFF)) / 16777216.0)
                    d = (fx - px) ** 2 + (fy - py) ** 2
                    if d < best:
                        best = d
            out[i, j] = math.sqrt(best) * pitch


def cell_distance(shape: tuple[int, int], *, cell_size_m: float, pitch_m: float, seed: int) -> np.ndarray:
    """Worley's F1 (cellular noise): the distance in metres from each cell centre to the nearest feature point.

    Parameters
    ----------
    shape : (int, int)
        (rows, cols) of the site grid; cell centres as in docs/site-frame.md.
    cell_size_m : float
        Cell edge, metres.
    pitch_m : float
        Edge of the squares of the feature-point lattice, metres.
    seed : int
        Keys the feature points.

    Returns
    -------
    (rows, cols) float64 array
        F1 in metres.

    Notes
    -----
    The feature points form a jittered lattice, one per square of ``pitch_m`` (hash-keyed by the
    square, so any tile gives the same values); each cell looks at the points of its own square and
    the 8 around it. Its gradient has length 1 almost everywhere, so s · (max − F1) is a field of
    mounds of constant slope s: the gentle undulation of the children's zones (docs/design-layer.md).
    """
    out = np.empty(shape)
    _cell_distance_kernel(out, float(cell_size_m), float(pitch_m), np.uint64(stream_key(seed, 0xC0E)),
                          shape[0] * cell_size_m)
    return out
