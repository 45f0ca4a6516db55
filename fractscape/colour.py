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

    Parameters
    ----------
    weights : (..., k) float array
        Per-cell weights of k channels (e.g. (rows, cols, k) material weights), each cell's
        summing to 1.
    block_cells : int, optional
        Cells computed at a time (each cell's result depends on that cell alone, so the bytes
        do not depend on the block size).

    Returns
    -------
    uint8 array of ``weights``' shape
        Each cell's k values sum to exactly 255.

    Notes
    -----
    Largest-remainder rounding: each channel gets :math:`\\lfloor 255 w_j \\rfloor`, then the
    :math:`255 - \\sum_j \\lfloor 255 w_j \\rfloor` channels with the largest remainders
    :math:`255 w_j - \\lfloor 255 w_j \\rfloor` get one more (ties: the lower channel first).
    Memory: the uint8 result and a block's float64 and int64 temporaries, not seven whole-grid
    ones.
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
    along the last axis) at a time.

    Parameters
    ----------
    linear : float array
        Linear-light values, any shape (e.g. (rows, cols, 3) RGB); clipped to [0, 1].
    block_cells : int, optional
        Cells encoded at a time.

    Returns
    -------
    uint8 array of ``linear``'s shape
        The sRGB-encoded values, 0 … 255.

    Notes
    -----
    The IEC 61966-2-1 transfer function, scaled to 255 and rounded:

    .. math:: s = 12.92 \\, c \\ (c \\le 0.0031308), \\quad s = 1.055 \\, c^{1/2.4} - 0.055 \\ \\text{otherwise}
    """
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

    Parameters
    ----------
    weights : (rows, cols, k) float array
        Material weights of each cell.
    albedo_linear : (k, 3) float array
        Linear RGB albedo of each material, in [0, 1]; cast to float64.
    block_cells : int, optional
        About how many cells a block of whole rows holds.

    Returns
    -------
    (rows, cols, 3) uint8 array
        sRGB base colour (IEC 61966-2-1), row 0 as in ``weights``.

    Raises
    ------
    ValueError
        If ``weights`` is not 3-D.

    Notes
    -----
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
    """'#rrggbb' (sRGB) → linear RGB floats (IEC 61966-2-1), the values glTF colours hold.

    Parameters
    ----------
    colour : str
        An sRGB colour as ``'#rrggbb'`` (hex digits after the leading character).

    Returns
    -------
    (3,) float64 array
        Linear RGB in [0, 1].

    Notes
    -----
    With :math:`c` = each byte / 255, the IEC 61966-2-1 decoding

    .. math:: l = c / 12.92 \\ (c \\le 0.04045), \\quad l = ((c + 0.055) / 1.055)^{2.4} \\ \\text{otherwise}
    """
    c = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def encode_normals_u8(normals: np.ndarray, *, block_cells: int = BLOCK_CELLS) -> np.ndarray:
    """Unit normals in [-1, 1] → 8-bit RGB (n + 1)/2 · 255, rounded, ``block_cells`` cells at a time.

    Parameters
    ----------
    normals : (..., 3) float array
        Unit normal vectors (e.g. (rows, cols, 3)); components clipped to [-1, 1].
    block_cells : int, optional
        Cells encoded at a time.

    Returns
    -------
    uint8 array of ``normals``' shape
        Each component encoded as :math:`\\operatorname{round}((n + 1) \\cdot 127.5)`.
    """
    normals = np.asarray(normals)
    flat = by_cell(normals)
    out = np.empty(flat.shape, dtype=np.uint8)
    for cells in cell_slices(len(flat), block_cells):
        v = np.clip(flat[cells], -1.0, 1.0)
        np.add(v, 1.0, out=v)
        np.multiply(v, 127.5, out=v)
        out[cells] = np.round(v, out=v)
    return out.reshape(normals.shape)
