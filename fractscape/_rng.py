"""Counter-based random numbers: a value is a pure function of its key.

Every random number fractscape draws is ``hash(seed, stream, i, j)`` for an
integer key, never the next value of a shared sequential stream. Any cell,
lattice point or octave can therefore be computed alone, by any thread, in any
tile, on any machine, and give the same bits (DESIGN.md, "Determinism").

The mixer is SplitMix64's finaliser (Steele, Lea & Flood, "Fast splittable
pseudorandom number generators", OOPSLA 2014), applied once per key word.
Keys are int64; negative values are offset into the unsigned range.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import helper

__all__ = ["mix64", "stream_key", "hash_cell", "hash4", "uniform01", "gaussian", "uniform_offset", "derive_seed",
           "uniform_py"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_OFFSET = np.int64(1) << np.int64(62)
_INV_2_53 = 1.0 / 9007199254740992.0


@helper()
def mix64(z):
    """SplitMix64 finaliser: a bijection of uint64 with full avalanche.

    Parameters
    ----------
    z : uint64
        The word to mix.

    Returns
    -------
    uint64
        The mixed word.

    Notes
    -----
    z ← (z ⊕ (z ≫ 30))·0xBF58476D1CE4E5B9, z ← (z ⊕ (z ≫ 27))·0x94D049BB133111EB, z ⊕ (z ≫ 31),
    products modulo 2⁶⁴ (Steele, Lea & Flood, OOPSLA 2014).
    """
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@helper()
def _word(value):
    return np.uint64(np.int64(value) + _OFFSET)


@helper()
def stream_key(seed, stream):
    """The hash state after (seed, stream): compute once, then :func:`hash_cell` per point.

    Parameters
    ----------
    seed : int64
        The seed.
    stream : int64
        The stream (a layer, a kind of draw).

    Returns
    -------
    uint64
        The hash state.

    Notes
    -----
    h = mix64(w(seed) + γ), then mix64(h ⊕ (w(stream) + γ)), with w(v) = v + 2⁶² as uint64 (a
    negative v offset into the unsigned range) and γ = 0x9E3779B97F4A7C15 (the golden ratio's
    constant), sums modulo 2⁶⁴.
    """
    h = mix64(_word(seed) + _GOLDEN)
    return mix64(h ^ (_word(stream) + _GOLDEN))


@helper()
def hash_cell(key, i, j):
    """hash4(seed, stream, i, j) given ``key = stream_key(seed, stream)``.

    Parameters
    ----------
    key : uint64
        ``stream_key(seed, stream)``.
    i, j : int64
        The point's key words (a cell's row and column, a lattice point).

    Returns
    -------
    uint64
        The hash, equal to ``hash4(seed, stream, i, j)``.

    Notes
    -----
    h = mix64(key ⊕ (w(i) + γ)), then mix64(h ⊕ (w(j) + γ)), with w and γ of :func:`stream_key`.
    """
    h = mix64(key ^ (_word(i) + _GOLDEN))
    return mix64(h ^ (_word(j) + _GOLDEN))


@helper()
def hash4(seed, stream, i, j):
    """uint64 hash of four int64 words (seed, stream, i, j).

    Parameters
    ----------
    seed, stream, i, j : int64
        The key words; negative values are offset into the unsigned range.

    Returns
    -------
    uint64
        The hash.
    """
    return hash_cell(stream_key(seed, stream), i, j)


@helper()
def uniform01(h):
    """A double in [0, 1) from the top 53 bits of a hash.

    Parameters
    ----------
    h : uint64
        The hash.

    Returns
    -------
    float64
        (h ≫ 11) · 2⁻⁵³, in [0, 1).
    """
    return np.float64(h >> np.uint64(11)) * _INV_2_53


@helper()
def gaussian(seed, stream, i, j):
    """Standard normal N(0, 1) keyed by (seed, stream, i, j) (Box–Muller).

    Parameters
    ----------
    seed, stream, i, j : int64
        The key words.

    Returns
    -------
    float64
        The deviate.

    Notes
    -----
    With u₁ = 1 − uniform01(h₁) in (0, 1] (so the log is finite), h₁ = hash4(seed, stream, i, j),
    and u₂ = uniform01(mix64(h₁ ⊕ 0x9E3779B97F4A7C15)): √(−2 ln u₁) · cos(2π u₂), the cosine
    half of Box–Muller.
    """
    h1 = hash4(seed, stream, i, j)
    h2 = mix64(h1 ^ _GOLDEN)
    u1 = 1.0 - uniform01(h1)          # (0, 1]: log is finite
    u2 = uniform01(h2)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@helper()
def uniform_offset(seed, stream, i, j):
    """A uniform deviate on [−√3, √3) (mean 0, variance 1) keyed by (seed, stream, i, j): one hash.

    Parameters
    ----------
    seed, stream, i, j : int64
        The key words.

    Returns
    -------
    float64
        (uniform01(hash4(seed, stream, i, j)) − ½) · 2√3.
    """
    return (uniform01(hash4(seed, stream, i, j)) - 0.5) * 3.4641016151377544


def derive_seed(seed: int, *words: int) -> int:
    """A new int64 seed for a sub-stream (a layer, an octave), from Python.

    Parameters
    ----------
    seed : int
        The seed to derive from.
    *words : int
        The sub-stream's key words, hashed in one at a time.

    Returns
    -------
    int
        The derived seed, a non-negative int64; with no words, ``int(seed)`` unchanged.

    Notes
    -----
    For each word w in turn: h ← hash4(h, 0x5EED, w, 0) with its top bit cleared, from h = seed.
    """
    h = int(seed)
    for w in words:
        h = int(hash4(h, 0x5EED, int(w), 0)) & 0x7FFFFFFFFFFFFFFF
    return h


def uniform_py(seed: int, stream: int, i: int, j: int) -> float:
    """:func:`uniform01` of ``hash4(seed, stream, i, j)``, from Python (for per-object draws).

    Parameters
    ----------
    seed, stream, i, j : int
        The key words (int64).

    Returns
    -------
    float
        The deviate in [0, 1).
    """
    return float(int(hash4(int(seed), int(stream), int(i), int(j))) >> 11) * _INV_2_53
