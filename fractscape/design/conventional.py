"""The conventional layout of a site, measured like the generated design (paper V, "traditional design").

The paper compares its designs with "traditional CAD modeling (fixed functional zoning, manual
layout)" (V.C). fractscape builds that comparison from the same project: the same site, zones,
buildings, entrances and water, but

* flat grading: the ground is the least-squares plane through the generated terrain's dry cells;
* a uniform lawn;
* regular tree rows: the project's most abundant arbor species on a square grid in every zone (and
  on the ground outside zones), spaced a = r·√(π/C) so its canopies (radius r from the middle of the
  species' canopy range) cover the zone's coverage target C, off paths, water, buildings and the
  social zones' open interiors;
* paths routed by the same rules over the flat ground.

Then the same utilisation, coverage and diversity measures run on it
(:mod:`fractscape.analysis.utilisation`), so the report can put the two side by side.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["flat_grading", "tree_rows", "conventional_layout"]


def flat_grading(height: np.ndarray, dry: np.ndarray) -> np.ndarray:
    """The least-squares plane h = a + b·col + c·row through the dry cells.

    Parameters
    ----------
    height : (rows, cols) float array
        The generated terrain's height in metres.
    dry : (rows, cols) bool array
        The cells the plane is fitted to.

    Returns
    -------
    (rows, cols) float64 array
        The plane's height in metres at every cell (col and row are cell indices); zeros when no
        cell is dry. When the dry cells lie on one line the plane is fitted along it and level
        across.

    Notes
    -----
    Solved from its centred normal equations (two unknowns once the means are taken out) by
    Cramer's rule, with element-wise NumPy and its pairwise sums: ``np.linalg.lstsq`` goes through
    LAPACK and BLAS, whose kernels OpenBLAS picks by processor, and the plane's last bits decide
    where the tree rows fall (one tree more or less on community B on another CPU). With dc, dr, dh
    the deviations of col, row and h from their means over the dry cells, and S_cc, S_rr, S_cr,
    S_ch, S_rh the sums of dc·dc, dr·dr, dc·dr, dc·dh, dr·dh over them::

        D = S_cc·S_rr − S_cr²
        b = (S_ch·S_rr − S_rh·S_cr) / D
        c = (S_rh·S_cc − S_ch·S_cr) / D
        a = mean(h) − b·mean(col) − c·mean(row)

    D ≤ 10⁻¹²·max(S_cc·S_rr, 1) counts as dry cells on one line: then b = S_ch / S_cc (0 when
    S_cc = 0) and c = S_rh / S_rr only when S_cc = 0 (else 0).
    """
    rows, cols = height.shape
    rr, cc = np.mgrid[0:rows, 0:cols]
    r, c, h = rr[dry].astype(np.float64), cc[dry].astype(np.float64), height[dry].astype(np.float64)
    if h.size == 0:
        return np.zeros(height.shape)
    dr, dc, dh = r - r.mean(), c - c.mean(), h - h.mean()
    s_cc, s_rr, s_cr = float(np.sum(dc * dc)), float(np.sum(dr * dr)), float(np.sum(dc * dr))
    s_ch, s_rh = float(np.sum(dc * dh)), float(np.sum(dr * dh))
    det = s_cc * s_rr - s_cr * s_cr
    if det <= 1e-12 * max(s_cc * s_rr, 1.0):      # dry cells on one line: fit along it, level across
        b = s_ch / s_cc if s_cc > 0 else 0.0
        g = s_rh / s_rr if s_rr > 0 and s_cc == 0 else 0.0
    else:
        b = (s_ch * s_rr - s_rh * s_cr) / det
        g = (s_rh * s_cc - s_ch * s_cr) / det
    a = float(h.mean()) - b * float(c.mean()) - g * float(r.mean())
    return a + b * cc + g * rr


def tree_rows(region_mask: np.ndarray, keep_free: np.ndarray, cell_size_m: float, radius_m: float,
              coverage: float, depth_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions (x, y) of a square planting grid of spacing a = r·√(π/C) over the region's cells.

    Parameters
    ----------
    region_mask : (rows, cols) bool array
        The cells to plant.
    keep_free : (rows, cols) bool array
        Cells no tree may stand on (paths, water, buildings, hard areas, open interiors).
    cell_size_m : float
        Cell edge in metres.
    radius_m : float
        Canopy radius r in metres.
    coverage : float
        Canopy cover target C, a share of the ground (0–1).
    depth_m : float
        The site's north–south extent in metres (to find a point's row).

    Returns
    -------
    x, y : 1-D float64 arrays
        Site metres (x east, y north) of the trees; empty when ``coverage`` ≤ 0, ``radius_m`` ≤ 0
        or the region has no cell.

    Notes
    -----
    One canopy πr² per a² of ground: :math:`a = r \\sqrt{\\pi / C}`. The grid's points lie at
    a/2, 3a/2, … from the site's south-west corner, east and north; a point is kept where the cell
    holding it is in ``region_mask`` and not in ``keep_free``.
    """
    if coverage <= 0 or radius_m <= 0 or not region_mask.any():
        return np.zeros(0), np.zeros(0)
    spacing = radius_m * math.sqrt(math.pi / coverage)      # one canopy πr² per a² of ground
    rows, cols = region_mask.shape
    xs = np.arange(0.5 * spacing, cols * cell_size_m, spacing)
    ys = np.arange(0.5 * spacing, rows * cell_size_m, spacing)
    gx, gy = np.meshgrid(xs, ys)
    gx, gy = gx.ravel(), gy.ravel()
    c = np.minimum((gx / cell_size_m).astype(np.int64), cols - 1)
    r = np.minimum(((depth_m - gy) / cell_size_m).astype(np.int64), rows - 1)
    keep = region_mask[r, c] & ~keep_free[r, c]
    return gx[keep], gy[keep]


def conventional_layout(ctx) -> dict:
    """Measures of the conventional layout of ``ctx``'s site (module docstring).

    Parameters
    ----------
    ctx : Context
        The run's context after the design stages: its ``config`` (``vegetation``, ``design``,
        ``paths``, ``entrances``), ``grid``, the ``layout`` object and the ``height`` and
        ``water_mask`` grids.

    Returns
    -------
    dict
        ``description``; ``trees`` (count), ``tree_species`` (the most abundant arbor by weight, or
        None) and ``tree_canopy_radius_m`` (r = √(mean of its canopy area range / π)); the
        utilisation measures ``utilisation``, ``path_coverage``, ``effective_m2`` and ``zones``
        (:func:`fractscape.analysis.utilisation.utilisation`); ``coverage`` (mean canopy share of
        the site) and ``zone_coverage`` (per zone); ``diversity`` (Shannon index of one species,
        0 by construction, with a note); ``slope_deg_p95`` of the flat grading.
    """
    from ..analysis.utilisation import utilisation
    from ..analysis.vegetation import COVER_SUBSAMPLE, shannon_index
    from ..kernels.placement import stamp_disks
    from ..kernels.slope import slope_deg
    from .network import build_network
    from ..vegetation.regions import SOCIAL_EDGE_M

    config, grid, layout = ctx.config, ctx.grid, ctx.objects["layout"]
    cell = grid.cell_size_m
    water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
    dry = ~water & ~layout.buildings
    height = flat_grading(ctx.grids["height"], dry)
    slope = slope_deg(height, cell)

    net = build_network(height, grid, config, layout, water)
    path, reach = net.path, net.reach

    # regular rows of the most abundant arbor
    from ..vegetation.species import resolved_species
    from scipy.ndimage import distance_transform_edt

    arbors = [s for s in resolved_species(config.vegetation) if s.kind == "arbor" and s.weight > 0]
    species = max(arbors, key=lambda s: s.weight) if arbors else None
    radius = math.sqrt(0.5 * (species.canopy_m2[0] + species.canopy_m2[1]) / math.pi) if species else 0.0
    keep_free = path | water | layout.buildings | layout.hard
    for z, inside in zip(layout.zones, layout.inside):
        if z.open_space_m2:
            keep_free = keep_free | (inside & (distance_transform_edt(inside) * cell > SOCIAL_EDGE_M))
    regions = [(~(layout.zone_id > 0), config.vegetation.coverage)]
    regions += [(m, z.coverage if z.coverage is not None else config.vegetation.coverage)
                for z, m in zip(layout.zones, layout.inside)]
    xs, ys = [], []
    for mask, coverage in regions:
        x, y = tree_rows(mask, keep_free, cell, radius, coverage, grid.depth_m)
        xs.append(x)
        ys.append(y)
    x, y = np.concatenate(xs), np.concatenate(ys)
    sub = COVER_SUBSAMPLE
    cover = np.zeros((grid.rows * sub, grid.columns * sub), dtype=np.uint8)
    if x.size:
        stamp_disks(x, y, np.full(x.size, radius), grid.depth_m, cover, cell / sub)
    canopy = cover.reshape(grid.rows, sub, grid.columns, sub).mean(axis=(1, 3))

    use = utilisation(layout, slope=slope, canopy=canopy, water=water, reach=reach, cell_area=cell * cell)
    zone_cover = [{"zone": z.name, "coverage": float(canopy[m].mean()) if m.any() else 0.0}
                  for z, m in zip(layout.zones, layout.inside)]
    return {
        "description": "flat grading (least-squares plane), uniform lawn, regular rows of "
                       f"{species.name if species else 'no arbor'} at each zone's coverage target, the same zones, "
                       "entrances, buildings and water; paths routed by the same rules (docs/design-layer.md)",
        "trees": int(x.size), "tree_species": species.name if species else None, "tree_canopy_radius_m": radius,
        "utilisation": use["utilisation"], "path_coverage": use["path_coverage"],
        "effective_m2": use["effective_m2"], "zones": use["zones"],
        "coverage": float(canopy.mean()), "zone_coverage": zone_cover,
        "diversity": {**shannon_index([int(x.size)]),
                      "note": "0 by construction: one species in regular rows; not a measured comparison"},
        "slope_deg_p95": float(np.percentile(slope, 95)),
    }
