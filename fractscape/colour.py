"""Colour encodings the materials and the writers share: linear → 8-bit sRGB (IEC 61966-2-1),
'#rrggbb' → linear RGB, weights → 8-bit weights summing to 255, unit normals → 8-bit RGB.

Pure NumPy, a block of cells at a time (:mod:`fractscape.blocks`), knowing nothing of fractals;
the materials stage encodes its maps with them and the glTF writers' colours come from here.
"""

from __future__ import annotations

import numpy as np

from .blocks import BLOCK_CELLS, by_cell, cell_slices, row_slices

__all__ = ["albedo_srgb_u8", "encode_normals_u8", "linear_to_srgb_u8", "quantise_weights_u8",
           "srgb_hex_to_linear"]


def quantise_weights_u8(weights: np.ndarray, *, block_cells: int = BLOCK_CELLS) -> np.ndarray:
    """Weights summing to 1 on the last axis → uint8 summing to exactly 255 (largest remainder).

    Computed ``block_cells`` cells at a time (each cell's result depends on that cell alone, so
    the bytes do not depend on the block size): the uint8 result and a block's float64 and int64
    temporaries, not seven whole-grid ones.
    """
    weights = np.asarray(weights)
    flat = by_cell(weights)
    out = np.empty(flat.shape, dtype=np.uint8)
    for cells in cell_slices(len(flat), block_cells):
        scaled = np.asarray(flat[cells], dtype=np.float64) * 255.0
        base = np.floor(scaled)
        short = (255 - base.sum(axis=-1)).astype(np.int64)            # 0 … channels − 1
        order = np.argsort(-(scaled - base), axis=-1, kind="stable")   # largest remainders first
        ranks = np.argsort(order, axis=-1, kind="stable")              # each channel's place in that order
        np.add(base, ranks < short[:, None], out=base)
        out[cells] = base
    return out.reshape(weights.shape)


def _srgb_u8_into(linear: np.ndarray, out: np.ndarray) -> None:
    """IEC 61966-2-1 of linear ``linear`` (float64, clipped to [0, 1]) into uint8 ``out``, rounded."""
    c = np.clip(linear, 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    np.multiply(srgb, 255.0, out=srgb)
    out[...] = np.round(srgb, out=srgb)


def linear_to_srgb_u8(linear: np.ndarray, *, block_cells: int = BLOCK_CELLS) -> np.ndarray:
    """Linear-light values in [0, 1] → 8-bit sRGB (IEC 61966-2-1), ``block_cells`` cells (entries
    along the last axis) at a time."""
    linear = np.asarray(linear)
    flat = by_cell(linear)
    out = np.empty(flat.shape, dtype=np.uint8)
    for cells in cell_slices(len(flat), block_cells):
        _srgb_u8_into(flat[cells], out[cells])
    return out.reshape(linear.shape)


def albedo_srgb_u8(weights: np.ndarray, albedo_linear: np.ndarray, *, block_cells: int = BLOCK_CELLS
                   ) -> np.ndarray:
    """The 8-bit sRGB base colour of (rows, cols, k) material ``weights`` mixing the (k, 3) linear
    ``albedo_linear``: ``linear_to_srgb_u8(Σ_j weights[..., j] · albedo_linear[j])``, a block of
    whole rows (about ``block_cells`` cells) at a time.

    The sum runs material by material in element-wise NumPy, not as ``weights @ albedo_linear``:
    a matrix product goes to BLAS, whose kernel (and its use of fused multiply-adds) OpenBLAS
    picks by processor, so the same versions gave other bytes on another CPU. Element-wise, every
    cell's colour is the same operations in the same order on any machine and in any block.
    """
    weights = np.asarray(weights)
    if weights.ndim != 3:
        raise ValueError(f"expected (rows, cols, k) weights, got shape {weights.shape}")
    albedo = np.asarray(albedo_linear, dtype=np.float64)
    rows, cols = weights.shape[:2]
    out = np.empty((rows, cols, albedo.shape[1]), dtype=np.uint8)
    for block in row_slices(rows, cols, block_cells):
        w = weights[block]
        mix = w[..., 0, None] * albedo[0]
        for j in range(1, albedo.shape[0]):
            mix += w[..., j, None] * albedo[j]
        _srgb_u8_into(mix, out[block])
    return out


def srgb_hex_to_linear(colour: str) -> np.ndarray:
    """'#rrggbb' (sRGB) → linear RGB floats (IEC 61966-2-1), the values glTF colours hold."""
    c = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def encode_normals_u8(normals: np.ndarray, *, block_cells: int = BLOCK_CELLS) -> np.ndarray:
    """Unit normals in [-1, 1] → 8-bit RGB (n + 1)/2 · 255, rounded, ``block_cells`` cells at a time."""
    normals = np.asarray(normals)
    flat = by_cell(normals)
    out = np.empty(flat.shape, dtype=np.uint8)
    for cells in cell_slices(len(flat), block_cells):
        v = np.clip(flat[cells], -1.0, 1.0)
        np.add(v, 1.0, out=v)
        np.multiply(v, 127.5, out=v)
        out[cells] = np.round(v, out=v)
    return out.reshape(normals.shape)
