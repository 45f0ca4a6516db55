"""Blue-noise plant placement: hash-keyed candidates, greedy Poisson-disk acceptance, canopy cover.

Candidates are one jittered point per cell of a fine lattice, each carrying uniform
deviates keyed by (seed, lattice row, lattice column, slot), so any tile of the lattice can
be made alone. Acceptance walks the candidates in the order of their priority deviate and
keeps one when no kept plant stands closer than ``factor · (sᵢ + sⱼ)`` (sᵢ its spacing radius) (a Poisson-disk
set with per-species radii; Bridson-style dart throwing made order-independent of
threads by the fixed priority order). Each kept plant stamps its canopy disk into a
sub-cell cover raster, and acceptance stops once ``target`` sub-cells are covered.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import helper, kernel
from .._rng import hash4, uniform01

__all__ = ["N_DEVIATES", "candidate_deviates", "stamp_disk", "accept_plants", "stamp_disks"]

N_DEVIATES = 8       # x jitter, y jitter, keep, category, species, variant, priority, yaw


@kernel()
def candidate_deviates(row0, lattice_rows, lattice_cols, seed, out):
    """The uniform deviates of the lattice cells of ``lattice_rows`` rows from ``row0``, into ``out``.

    Parameters
    ----------
    row0 : int
        First lattice row of the block.
    lattice_rows : int
        Rows of the block.
    lattice_cols : int
        Columns of the whole lattice.
    seed : int
        The placement's seed.
    out : (≥ lattice_rows · lattice_cols, N_DEVIATES) float64 array
        Output: ``out[(i - row0) * lattice_cols + j, k]`` = uniform deviate k of lattice cell (i, j).

    Returns
    -------
    None
        The deviates, each in [0, 1), are written into ``out``.

    Notes
    -----
    Deviate k of lattice cell (i, j) is a hash of (seed, k, i, j), so any block of rows draws the
    deviates the whole lattice would. The ``N_DEVIATES`` slots are x jitter, y jitter, keep,
    category, species, variant, priority and yaw.
    """
    for di in range(lattice_rows):
        i = row0 + di
        for j in range(lattice_cols):
            n = di * lattice_cols + j
            for k in range(N_DEVIATES):
                out[n, k] = uniform01(hash4(seed, 0x504C_0000 + k, i, j))


@helper()
def _disk_bounds(cover, px, py, r, depth_m, sub_m):
    sub_rows, sub_cols = cover.shape
    c0 = max(0, int((px - r) / sub_m))
    c1 = min(sub_cols - 1, int((px + r) / sub_m))
    r0 = max(0, int((depth_m - py - r) / sub_m))
    r1 = min(sub_rows - 1, int((depth_m - py + r) / sub_m))
    return r0, r1, c0, c1


@helper()
def stamp_disk(cover, px, py, r, depth_m, sub_m, cell_region, sub, covered):
    """Set the sub-cells of ``cover`` whose centres lie within r of (px, py).

    Parameters
    ----------
    cover : (rows·sub, cols·sub) uint8 array
        Cover raster, row 0 north; 1 marks a covered sub-cell.
    px, py : float
        Disk centre in site metres (x east, y north).
    r : float
        Disk radius, metres.
    depth_m : float
        North–south extent of the raster, metres (y of its north edge).
    sub_m : float
        Sub-cell edge, metres.
    cell_region : (rows, cols) int64 array
        Region of every grid cell.
    sub : int
        Sub-cells per cell edge.
    covered : (regions,) int64 array
        Covered sub-cells per region; each newly set sub-cell adds 1 to its cell's region.

    Returns
    -------
    int
        How many sub-cells were newly set.
    """
    r0, r1, c0, c1 = _disk_bounds(cover, px, py, r, depth_m, sub_m)
    new = 0
    for rr in range(r0, r1 + 1):
        cy = depth_m - (rr + 0.5) * sub_m
        for cc in range(c0, c1 + 1):
            cx = (cc + 0.5) * sub_m
            if cover[rr, cc] == 0 and (cx - px) ** 2 + (cy - py) ** 2 <= r * r:
                cover[rr, cc] = 1
                covered[cell_region[rr // sub, cc // sub]] += 1
                new += 1
    return new


@helper()
def _exceeds_a_cap(cover, px, py, r, depth_m, sub_m, cell_region, sub, covered, caps, adds):
    """Whether stamping the disk would take any region past its cap (``caps[k]`` < 0: no cap).
    ``adds`` is scratch space of one entry per region, left zeroed."""
    r0, r1, c0, c1 = _disk_bounds(cover, px, py, r, depth_m, sub_m)
    for rr in range(r0, r1 + 1):
        cy = depth_m - (rr + 0.5) * sub_m
        for cc in range(c0, c1 + 1):
            cx = (cc + 0.5) * sub_m
            if cover[rr, cc] == 0 and (cx - px) ** 2 + (cy - py) ** 2 <= r * r:
                adds[cell_region[rr // sub, cc // sub]] += 1
    over = False
    for k in range(adds.size):
        if adds[k] > 0 and caps[k] >= 0 and covered[k] + adds[k] > caps[k]:
            over = True
        adds[k] = 0
    return over


@helper()
def _open_regions(targets, covered):
    """How many regions with a target have not reached it."""
    n = 0
    for k in range(targets.size):
        if targets[k] > 0 and covered[k] < targets[k]:
            n += 1
    return n


@kernel()
def accept_plants(x, y, spacing, radius, order, factor, bucket_m, width_m, depth_m, cover, sub_m, region,
                  cell_region, sub, targets, caps, covered, accepted):
    """Greedy Poisson-disk acceptance in ``order`` with canopy stamping, up to a coverage target per region.

    Parameters
    ----------
    x, y : (n,) float64 arrays
        Candidate positions in site metres (x east, y north).
    spacing : (n,) float64 array
        Spacing radius of each candidate, metres.
    radius : (n,) float64 array
        Canopy radius of each candidate, metres.
    order : int64 array
        Candidate indices in the order they are tried.
    factor : float
        Plants i and j stand at least ``factor · (spacing[i] + spacing[j])`` apart.
    bucket_m : float
        Edge of the buckets of the neighbour search, metres; at least twice the largest
        ``factor · spacing``.
    width_m, depth_m : float
        East–west and north–south extent of the site, metres.
    cover : (rows·s, cols·s) uint8 array
        Cover raster, row 0 north; updated in place.
    sub_m : float
        Sub-cell edge, metres.
    region : (n,) int array
        Region of each candidate.
    cell_region : (rows, cols) int64 array
        Region of every grid cell, for the sub-cells it holds.
    sub : int
        Sub-cells s per cell edge.
    targets : (regions,) int64 array
        Covered sub-cells wanted per region (≤ 0: met from the start).
    caps : (regions,) int64 array
        Most covered sub-cells per region (< 0: no cap).
    covered : (regions,) int64 array
        Covered sub-cells per region; updated in place.
    accepted : (n,) bool array
        Output: set True for every kept candidate.

    Returns
    -------
    int
        The covered sub-cells in all: those the kept plants' canopies newly set.

    Notes
    -----
    Plants i and j may not stand closer than ``factor · (spacing[i] + spacing[j])``, whatever
    their regions; ``bucket_m`` must be at least twice the largest ``factor · spacing``. Each kept
    plant stamps its canopy ``radius``.

    ``cover`` (rows·s, cols·s) uint8, row 0 north; a plant of canopy radius r at (x, y)
    covers the sub-cells whose centres lie within r of it. Regions (zones; 0 the ground outside
    them; one more for ground that does not count, such as water) have their own targets:
    ``covered[k]`` counts the covered sub-cells of region k (``cell_region`` per grid cell). A
    candidate of ``region[i]`` is skipped once its region's target is met (target ≤ 0: met from
    the start), and so is one whose canopy would take any region past its cap (``caps[k]``
    sub-cells, < 0: none), its own included, so that neither the last plant nor a neighbour's
    canopy overshoots a zone. Acceptance stops when every region with a target is met.
    """
    nbx = max(1, int(math.ceil(width_m / bucket_m)))
    nby = max(1, int(math.ceil(depth_m / bucket_m)))
    head = np.full(nbx * nby, -1, dtype=np.int64)
    nxt = np.full(x.size, -1, dtype=np.int64)
    adds = np.zeros(targets.size, dtype=np.int64)
    open_regions = _open_regions(targets, covered)
    total = 0
    for n in range(order.size):
        if open_regions == 0:
            break
        i = order[n]
        k = region[i]
        if targets[k] <= 0 or covered[k] >= targets[k]:
            continue
        bx = min(nbx - 1, int(x[i] / bucket_m))
        by = min(nby - 1, int(y[i] / bucket_m))
        ok = True
        for qy in range(max(0, by - 1), min(nby, by + 2)):
            for qx in range(max(0, bx - 1), min(nbx, bx + 2)):
                j = head[qy * nbx + qx]
                while j >= 0:
                    d = factor * (spacing[i] + spacing[j])
                    if (x[i] - x[j]) ** 2 + (y[i] - y[j]) ** 2 < d * d:
                        ok = False
                        break
                    j = nxt[j]
                if not ok:
                    break
            if not ok:
                break
        if not ok:
            continue
        if _exceeds_a_cap(cover, x[i], y[i], radius[i], depth_m, sub_m, cell_region, sub, covered, caps, adds):
            continue
        accepted[i] = True
        b = by * nbx + bx
        nxt[i] = head[b]
        head[b] = i
        total += stamp_disk(cover, x[i], y[i], radius[i], depth_m, sub_m, cell_region, sub, covered)
        open_regions = _open_regions(targets, covered)
    return total


@kernel()
def stamp_disks(x, y, radius, depth_m, cover, sub_m):
    """Stamp canopy disks (as in :func:`accept_plants`) into ``cover``.

    Parameters
    ----------
    x, y : (n,) float64 arrays
        Disk centres in site metres (x east, y north).
    radius : (n,) float64 array
        Canopy radius of each disk, metres.
    depth_m : float
        North–south extent of the raster, metres.
    cover : (rows·s, cols·s) uint8 array
        Cover raster, row 0 north; updated in place.
    sub_m : float
        Sub-cell edge, metres.

    Returns
    -------
    int
        The sub-cells newly set.
    """
    # one region for the whole raster: every sub-cell index divided by a sub larger than the raster is 0
    cell_region = np.zeros((1, 1), dtype=np.int64)
    covered = np.zeros(1, dtype=np.int64)
    whole = max(cover.shape[0], cover.shape[1])
    total = 0
    for i in range(x.size):
        total += stamp_disk(cover, x[i], y[i], radius[i], depth_m, sub_m, cell_region, whole, covered)
    return total
