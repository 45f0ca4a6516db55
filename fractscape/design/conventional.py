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

    Solved from its centred normal equations (two unknowns once the means are taken out) by
    Cramer's rule, with element-wise NumPy and its pairwise sums: ``np.linalg.lstsq`` goes through
    LAPACK and BLAS, whose kernels OpenBLAS picks by processor, and the plane's last bits decide
    where the tree rows fall (one tree more or less on community B on another CPU).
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
    """Positions (x, y) of a square planting grid of spacing a = r·√(π/C) over the region's cells."""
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
    """Measures of the conventional layout of ``ctx``'s site (module docstring)."""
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
