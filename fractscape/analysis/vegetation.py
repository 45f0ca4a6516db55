"""Vegetation measures: coverage (paper eq. (10)) and species diversity (paper Table 5)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["COVER_SUBSAMPLE", "coverage_sum", "coverage_union", "shannon_index"]

#: sub-cells per cell edge of the canopy-cover raster (so cover per cell has 1/16 steps)
COVER_SUBSAMPLE = 4


def coverage_sum(canopy_areas_m2, total_area_m2: float) -> float:
    """C = Σ S_i / S_total of eq. (10), as the paper writes it: overlaps count twice (can exceed 1).

    Parameters
    ----------
    canopy_areas_m2 : array_like of float
        Canopy area S_i of each plant in m².
    total_area_m2 : float
        Ground area S_total in m².

    Returns
    -------
    float
        Coverage C, ≥ 0 (may exceed 1); 0 when ``total_area_m2`` ≤ 0.
    """
    return float(np.sum(canopy_areas_m2) / total_area_m2) if total_area_m2 > 0 else 0.0


def coverage_union(cover_share: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Share of the ground under at least one canopy (overlaps once): the mean of the
    per-cell canopy cover, over the cells where ``weights`` (a zone mask) is set.

    Parameters
    ----------
    cover_share : (rows, cols) float array
        Share of each cell under at least one canopy, 0–1.
    weights : (rows, cols) bool or float array, optional
        A zone mask (or cell weights); default every cell.

    Returns
    -------
    float
        Coverage 0–1: Σ cover · weights / Σ weights, or the plain mean without ``weights``;
        0 when the weights sum to 0 or less.
    """
    if weights is None:
        return float(cover_share.mean())
    total = float(weights.sum())
    return float((cover_share * weights).sum() / total) if total > 0 else 0.0


def shannon_index(counts) -> dict:
    """Shannon diversity H = −Σ pᵢ ln pᵢ over individuals per species, with richness and evenness.

    Parameters
    ----------
    counts : iterable of int
        Individuals of each species; species with none are ignored.

    Returns
    -------
    dict
        ``nats`` and ``bits`` (log₂): H; ``richness``: species richness S (species with at
        least one plant); ``evenness``: Pielou's evenness J = H / ln S (undefined, None, for
        S < 2); ``individuals``: the total count. No plants at all: H = 0, S = 0.

    Notes
    -----
    pᵢ is species i's share of the individuals. The paper's H ≈ 2.87 (Table 5) for at most
    8 species can only be bits: ln 8 ≈ 2.08 (docs/vegetation.md).

    Examples
    --------
    >>> round(shannon_index([10, 10, 10, 10])["bits"], 6)
    2.0
    """
    c = np.asarray([n for n in counts if n > 0], dtype=np.float64)
    richness = int(c.size)
    if richness == 0:
        return {"nats": 0.0, "bits": 0.0, "richness": 0, "evenness": None, "individuals": 0}
    p = c / c.sum()
    h = max(0.0, float(-(p * np.log(p)).sum()))      # one species: 0, not −0
    return {"nats": h, "bits": h / math.log(2.0), "richness": richness,
            "evenness": h / math.log(richness) if richness > 1 else None, "individuals": int(c.sum())}
