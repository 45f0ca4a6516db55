"""Water stage: fBm shorelines (paper II.D, eq. (12)–(13)), carved beds and banks (III.B.2),
and the ripple field of eq. (11), verified by R/S analysis (thesis 1.3.1–1.3.2).

Per body: an outline (given, or a round basin at the lowest ground), a natural shoreline
around it of the target dimension (:mod:`fractscape.water.shoreline`), the water level (given, or
the median ground on the shoreline minus the low end of ``bank_m``), then the terrain:

* inside the shoreline the ground is lowered to the bed, level − depth · min(1, d/shelf)
  with d the distance from the shore (ground already lower stays);
* outside, the ground's height above the level is clipped into ``bank_m`` at the shore and
  the correction fades out over ``BANK_BLEND_M``, so the bank (the ground one cell outside
  the shoreline minus the level) meets the paper's 0.3–0.8 m.

The stage adds the grids ``water_mask`` (uint8, 1 on water), ``water_depth`` (m), recomputes
``slope`` on the carved terrain, marks water and its one-cell rim as ``exclusion`` for the
vegetation stage, and leaves B_H, φ, A and f for the ripple frames (``ctx.objects``): B_H and φ
on each body's bounding box, A and f as its numbers.

Every grid a body needs is its block of the site grid (its bounding box, grown by how far carving
reaches), and the shoreline's lattice holds only its fBm field beside small arrays (docs/water.md,
Memory): the stage's memory grows with the bodies, not with the site.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..memo import ProcessMemo

from .._rng import derive_seed
from ..stage_spec import StageSpec
from .ripple import frame_count

__all__ = ["BANK_BLEND_M", "LEVEE_WARN_M", "RS_LINES", "RS_LENGTH", "PHASE_WAVELENGTH_M", "water_level", "carve",
           "bounding_box", "carve_window", "shore_ring", "cells_inside", "ripple_warnings",
           "zone_template_frequency", "WaterStage", "ripple_field", "rs_increments", "NOMINAL_GRID",
           "NOMINAL_SEEDS", "nominal_hurst",]

BANK_BLEND_M = 3.0
#: ground moved by more than this (or water this much deeper than depth_m) warns: a far-off level
LEVEE_WARN_M = 1.5
RS_LINES = 128          # rows + columns of B_H whose increments the R/S check reads
RS_LENGTH = 512
#: wavelength of the smooth phase field φ of eq. (11) (a single Perlin octave)
PHASE_WAVELENGTH_M = 6.0


def water_level(height: np.ndarray, shore_ring: np.ndarray, bank_m: tuple) -> float:
    """The water level: the median ground on the cells just outside the shoreline, less the middle of the bank range.

    Parameters
    ----------
    height : (rows, cols) float array
        Ground height in metres (the site grid or any block of it).
    shore_ring : (rows, cols) bool array
        The dry cells just outside the shoreline (:func:`shore_ring`), on the same block.
    bank_m : (float, float)
        Allowed bank height (low, high) in metres.

    Returns
    -------
    float
        Level in metres, median(height on ``shore_ring``) − (low + high)/2, so the least ground is
        moved to bring the banks into the range; ``height.min()`` when the ring is empty.
    """
    values = height[shore_ring]
    middle = 0.5 * (bank_m[0] + bank_m[1])
    return float(np.median(values)) - middle if values.size else float(height.min())


def carve(height: np.ndarray, water: np.ndarray, cell_size_m: float, *, level_m: float, bank_m: tuple,
          depth_m: float, shelf_m: float, protected: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(new height, water depth): the bed inside ``water``, banks clipped into ``bank_m`` outside.

    Parameters
    ----------
    height : (rows, cols) float array
        Ground height in metres.
    water : (rows, cols) bool array
        The body's water cells.
    cell_size_m : float
        Cell edge in metres.
    level_m : float
        Water level in metres.
    bank_m : (float, float)
        Allowed bank height (low, high) in metres above the level.
    depth_m : float
        Depth of the bed below the level in metres, reached ``shelf_m`` from the shore.
    shelf_m : float
        Width in metres of the shelf over which the bed deepens from the shore.
    protected : (rows, cols) bool array, optional
        Cells left as they are (other bodies' water).

    Returns
    -------
    height : (rows, cols) float64 array
        The carved ground in metres.
    depth : (rows, cols) float64 array
        Water depth in metres: the level minus the carved ground on ``water``, 0 elsewhere.

    Raises
    ------
    ValueError
        If ``water`` has no cell (the shoreline encloses no cell centre of the grid).

    Notes
    -----
    With d_in the distance (m) of a water cell from the nearest dry cell and d_out that of a dry
    cell from the nearest water cell (Euclidean distance transforms), the bed is
    level − depth_m · min(1, d_in / shelf_m), ground already lower staying; outside, the ground's
    height above the level, a = h − level, is corrected to h + (clip(a, low, high) − a) · fade with
    fade = clip(1 − (d_out − Δ) / BANK_BLEND_M, 0, 1) (Δ = ``cell_size_m``): in full where
    d_out ≤ Δ, none from d_out = Δ + BANK_BLEND_M on.

    The arrays may be any block of the grid that holds :func:`carve_window` of ``water``: beyond
    it no ground moves, and the block's distances are the grid's (every water cell and a dry rim
    lie in it), so the stage carves only that block.
    """
    from scipy.ndimage import distance_transform_edt

    if not water.any():
        raise ValueError("the shoreline encloses no cell centre of the grid")

    d_in = distance_transform_edt(water) * cell_size_m            # from the nearest dry cell
    d_out = distance_transform_edt(~water) * cell_size_m          # from the nearest water cell
    lo, hi = bank_m
    above = height - level_m
    correction = np.clip(above, lo, hi) - above
    fade = np.clip(1.0 - (d_out - cell_size_m) / BANK_BLEND_M, 0.0, 1.0)
    out = np.where(water, height, height + correction * fade)
    bed = level_m - depth_m * np.minimum(1.0, d_in / shelf_m)
    out = np.where(water, np.minimum(height, bed), out)
    if protected is not None:
        out = np.where(protected, height, out)
    depth = np.where(water, level_m - out, 0.0)
    return out, depth


def bounding_box(mask: np.ndarray, margin: int = 0) -> tuple[slice, slice] | None:
    """(rows, cols): the smallest block holding every True cell of ``mask``, grown by ``margin``.

    Parameters
    ----------
    mask : (rows, cols) bool array
        The cells to hold.
    margin : int, optional
        Cells added on each side, within the grid.

    Returns
    -------
    (slice, slice) or None
        Row and column slices of the block; None for an empty mask.
    """
    rows = np.flatnonzero(mask.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    n_rows, n_cols = mask.shape
    return (slice(max(int(rows[0]) - margin, 0), min(int(rows[-1]) + 1 + margin, n_rows)),
            slice(max(int(cols[0]) - margin, 0), min(int(cols[-1]) + 1 + margin, n_cols)))


def carve_window(water: np.ndarray, cell_size_m: float) -> tuple[slice, slice] | None:
    """The block of the grid that :func:`carve` can change.

    Parameters
    ----------
    water : (rows, cols) bool array
        The body's water cells.
    cell_size_m : float
        Cell edge in metres.

    Returns
    -------
    (slice, slice) or None
        Row and column slices: the water's bounding box grown by the cells within the bank's blend
        of it (more than BANK_BLEND_M + one cell from every water cell the fade is 0), with a cell to
        spare, i.e. by ⌈(Δ + BANK_BLEND_M) / Δ⌉ + 1 cells; None if there is no water.
    """
    return bounding_box(water, int(math.ceil((cell_size_m + BANK_BLEND_M) / cell_size_m)) + 1)


def _blocks_meet(a: tuple[slice, slice], b: tuple[slice, slice]) -> bool:
    """Whether two blocks of the grid (row and column slices) share a cell."""
    return all(max(p.start, q.start) < min(p.stop, q.stop) for p, q in zip(a, b))


def shore_ring(water: np.ndarray) -> np.ndarray:
    """Dry cells with a water cell among their 4 neighbours: where the bank is measured.

    Parameters
    ----------
    water : (rows, cols) bool array
        Water cells.

    Returns
    -------
    (rows, cols) bool array
        True on the dry cells 4-adjacent to water.
    """
    from scipy.ndimage import binary_dilation

    return binary_dilation(water, structure=np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], bool)) & ~water


def cells_inside(polygon: np.ndarray, grid) -> np.ndarray:
    """Cells of the site grid whose centres lie inside ``polygon`` (site metres).

    Parameters
    ----------
    polygon : (n, 2) float array
        Vertices (x, y) in site metres.
    grid : SiteGrid
        The site frame.

    Returns
    -------
    (rows, cols) bool array
        True where the cell centre lies inside the polygon (``shapely.contains_xy``); only the
        centres within the polygon's bounding box and a cell more are tested.
    """
    import shapely

    inside = np.zeros(grid.shape, dtype=bool)
    lo, hi = np.min(polygon, axis=0), np.max(polygon, axis=0)
    cell = grid.cell_size_m
    # only the centres within the polygon's bounding box (and a cell more) can lie inside
    c0, c1 = max(int(math.floor(lo[0] / cell)) - 1, 0), min(int(math.ceil(hi[0] / cell)) + 1, grid.columns)
    r0 = max(int(math.floor((grid.depth_m - hi[1]) / cell)) - 1, 0)
    r1 = min(int(math.ceil((grid.depth_m - lo[1]) / cell)) + 1, grid.rows)
    if r0 >= r1 or c0 >= c1:
        return inside
    r, c = np.mgrid[r0:r1, c0:c1]
    x = (c + 0.5) * cell
    y = grid.depth_m - (r + 0.5) * cell
    shape = shapely.Polygon(polygon)
    shapely.prepare(shape)                     # GEOS's prepared geometry: fast for many points
    inside[r0:r1, c0:c1] = shapely.contains_xy(shape, x, y)
    return inside


def ripple_warnings(name: str, kind: str, amplitude: float, frequency: float) -> list[str]:
    """Warnings for a ripple amplitude or frequency outside the paper's range for the body's kind.

    Parameters
    ----------
    name : str
        The water body's name, for the messages.
    kind : {"static", "dynamic"}
        The waterscape kind, a key of ``RIPPLE_RANGES``.
    amplitude : float
        Ripple amplitude A of eq. (11) in metres.
    frequency : float
        Ripple frequency f of eq. (11) in Hz.

    Returns
    -------
    list of str
        One line per value outside its range (paper II.D); empty when both are inside.
    """
    from ..config.model import RIPPLE_RANGES

    out = []
    for key, value, unit in (("amplitude_m", amplitude, "m"), ("frequency_hz", frequency, "Hz")):
        lo, hi = RIPPLE_RANGES[kind][key]
        if not lo <= value <= hi:
            out.append(f"water body {name!r}: {key} {value:g} {unit} is outside the paper's {kind} range "
                       f"{lo:g}–{hi:g} {unit} (II.D); continuing")
    return out


def zone_template_frequency(layout, water: np.ndarray, reach_m: float, cell_size_m: float):
    """(zone name, f, source) for a water body from the zones that set a ripple frequency.

    Parameters
    ----------
    layout : SiteLayout or None
        The site plan on the grid (its ``zones`` and their ``inside`` masks).
    water : (rows, cols) bool array
        The body's water cells.
    reach_m : float
        A zone counts if it holds water of the body or lies within this distance (m) of it.
    cell_size_m : float
        Cell edge in metres.

    Returns
    -------
    (str, float, str) or None
        The zone's name, its ripple frequency f in Hz and where that value came from (the zone's
        ``sources`` entry); None without a layout or water, or when no such zone exists.

    Notes
    -----
    Zones that set a ripple frequency (the youth template's 0.8 Hz, paper IV.A.2) and hold the
    water or lie within ``reach_m`` of it compete: the zone holding most of its water first, then
    the nearest, then the first listed.
    """
    from scipy.ndimage import distance_transform_edt

    if layout is None or not water.any():
        return None
    candidates = [(i, z) for i, z in enumerate(layout.zones) if z.ripple_frequency_hz is not None]
    if not candidates:
        return None
    # only zones within reach_m count, and their cells within reach_m lie in this block, where the
    # distance to the water is the grid's; a zone with no cell in it is beyond reach
    rows, cols = bounding_box(water, int(math.ceil(reach_m / cell_size_m)) + 1)
    distance = distance_transform_edt(~water[rows, cols]) * cell_size_m
    best = None
    for i, z in candidates:
        inside = layout.inside[i]
        if not inside.any():
            continue
        near = inside[rows, cols]
        key = (-int((near & water[rows, cols]).sum()), float(distance[near].min(initial=math.inf)), i)
        if key[1] <= reach_m and (best is None or key < best[0]):
            best = (key, z)
    if best is None:
        return None
    z = best[1]
    return z.name, float(z.ripple_frequency_hz), z.sources["ripple_frequency_hz"]


#: shorelines fitted before in this process, by every argument of the fit (:mod:`fractscape.memo`:
#: on only in ``fractscape watch``, where an edit of a body's depth or colour keeps its shoreline)
SHORELINE_MEMO = ProcessMemo("shorelines")


def _fitted_shoreline(outline, **kwargs):
    """:func:`fractscape.water.shoreline.fit_shoreline`, from :data:`SHORELINE_MEMO` where it holds
    the same outline (bytes) and arguments."""
    from .shoreline import fit_shoreline

    points = np.ascontiguousarray(outline, dtype=np.float64)
    key = (points.shape, points.tobytes(), tuple(sorted(kwargs.items())))
    shore = SHORELINE_MEMO.get(key)
    if shore is None:
        shore = fit_shoreline(points, **kwargs)
        SHORELINE_MEMO.put(key, shore)
    return shore


class WaterStage:
    """Adds ``water_mask``, ``water_depth``; carves ``height`` and recomputes ``slope``."""

    name = "water"
    channels = {"water_mask": "1 on water, 0 dry", "water_depth": "m"}
    spec = StageSpec(config=("seed", "water", "design"), reads=("height", "exclusion", "boundary_distance"),
                     writes=("height", "slope", "water_mask", "water_depth", "exclusion"), reads_objects=("layout",),
                     writes_objects=("water",), writes_metrics=("terrain", "water"), kind="non-local")

    def enabled(self, config) -> bool:
        return bool(config.water.bodies)

    def peak_bytes(self, config) -> int:
        """The shoreline lattice of the largest body ((2^L + 1)² points, L from the body's square,
        widened by its widest band, over ``shoreline_detail``): the fBm field that F is built in
        (8 B a point), the first pass of the band w(x) over the outline's columns (at most 8 B) and the
        outline's nearest-edge codes from which s is recomputed (1 B up to 128 vertices); then the
        ripple field's lattice and the water grids (a height copy, the slope, the depth). Community C's
        water stage measured +16.6 MiB at 0.5 m and +64.0 MiB at 0.25 m (``python
        bench/memory_stages.py configs/community_c.yaml [--set site.cell_size_m=0.25]``) against 72 and
        84 MiB from this formula (its widest band takes L = 11 at both)."""
        from ..kernels.polygon import edge_code_dtype
        from .shoreline import (BAND_SIGMA_SHARE, DEFAULT_ROUGHNESS_SHARE, MAX_LEVELS, MIN_LEVELS, ROUGHNESS_STEPS,
                                polygon_area, shoreline_detail)

        if not config.water.bodies:
            return 0
        site = config.site
        largest = 0
        for body in config.water.bodies:
            if body.outline is not None:
                xs, ys = zip(*body.outline)
                size = max(max(xs) - min(xs), max(ys) - min(ys))
                radius = max(0.5 * size, math.sqrt(abs(polygon_area(np.asarray(body.outline, dtype=float))) / math.pi))
            else:
                radius = math.sqrt(body.area_m2 / math.pi)
                size = 2 * radius
            band = body.roughness_m or ROUGHNESS_STEPS[-1] * DEFAULT_ROUGHNESS_SHARE * radius
            side = size + 2 * band * (2 + 3 * BAND_SIGMA_SHARE)          # the band lies outside, 2w wide
            detail = shoreline_detail(body.dimension, site.cell_size_m)
            levels = min(MAX_LEVELS, max(MIN_LEVELS, math.ceil(math.log2(side / detail))))
            vertices = len(body.outline) if body.outline is not None else 48     # basin_outline's
            per_point = 8 + 8 + edge_code_dtype(vertices).itemsize                # F, w(x)'s first pass, s's codes
            largest = max(largest, ((1 << levels) + 1) ** 2 * per_point)
        ripple_side = (1 << max(1, math.ceil(math.log2(max(site.rows, site.columns))))) + 1
        return largest + ripple_side ** 2 * 8 + site.rows * site.columns * 8 * 3

    def run(self, ctx) -> None:
        from ..analysis.dimension import hurst_from_variogram
        from ..analysis.hurst import rescaled_range_hurst
        from ..analysis.slope_stats import height_statistics, slope_statistics
        from ..config.model import RIPPLE_RANGES
        from ..kernels.diamond_square import midpoint_fbm
        from ..kernels.noise import fractal_noise
        from ..kernels.slope import slope_deg
        from .shoreline import DEFAULT_ROUGHNESS_SHARE, DIMENSION_TOLERANCE, MIN_OUTLINE_COVER, basin_outline

        config = ctx.config.water
        grid = ctx.grid
        cell = grid.cell_size_m
        # the terrain's height, copied when the first body carves it (a shoreline's fit needs none);
        # every per-body grid below is its block of the grid (its bounding box, or carve_window)
        height, carved = ctx.grids["height"], False
        terrain = height
        # beyond the site boundary the ground stays the existing ground: no water, no bank
        outside = ctx.grids["boundary_distance"] <= 0.0 if "boundary_distance" in ctx.grids else None
        shape = grid.shape
        mask_all = np.zeros(shape, dtype=bool)
        depths = []                              # (block, water depth there) per body
        bodies, records = [], []
        for index, body in enumerate(config.bodies):
            name = body.name or f"water_{index + 1}"
            if body.outline is not None:
                outline = np.asarray(body.outline, dtype=np.float64)
            else:
                radius = math.sqrt(body.area_m2 / math.pi)
                rough = body.roughness_m or DEFAULT_ROUGHNESS_SHARE * radius
                layout = ctx.objects.get("layout")
                avoid = mask_all if layout is None else mask_all | layout.no_water
                if "boundary_distance" in ctx.grids:        # a basin is placed inside the site boundary
                    avoid = avoid | (ctx.grids["boundary_distance"] <= 0.0)
                outline = basin_outline(height, cell, body.area_m2, margin_m=3.0 * rough, avoid=avoid)
            try:
                fit = functools.partial(_fitted_shoreline, dimension=body.dimension, roughness_m=body.roughness_m,
                                        seed=derive_seed(ctx.config.seed, 0x3A7E, index), stream=index,
                                        site_size_m=(grid.width_m, grid.depth_m), cell_size_m=cell,
                                        edge_margin_m=1.5 * cell, form=config.midpoint)
                shore = fit(outline)
                if body.outline is None and shore.area_m2 > 0:
                    # a basin's water lies over its outline and the band beyond: shrink the outline
                    # about its centre so the water comes out at about area_m2
                    centre = outline.mean(axis=0)
                    outline = centre + (outline - centre) * math.sqrt(body.area_m2 / shore.area_m2)
                    shore = fit(outline)
                water = cells_inside(shore.polygon, grid)
                block = carve_window(water, cell)
                if block is None:
                    raise ValueError("the shoreline encloses no cell centre of the grid")
                if outside is not None and (water & outside).any():
                    raise ValueError(f"its shoreline reaches beyond the site boundary ({int((water & outside).sum())} "
                                     "cells); draw the outline farther inside or give a smaller roughness_m")
                wet, others = water[block], mask_all[block]
                if (wet & others).any():
                    raise ValueError("its shoreline overlaps an earlier water body's; move it or merge the two")
                ground = height[block]
                ring = shore_ring(wet) & ~others               # the block holds the water's 4-neighbours
                level = body.level_m if body.level_m is not None else water_level(ground, ring, body.bank_m)
                carved_ground, depth = carve(ground, wet, cell, level_m=level, bank_m=body.bank_m,
                                             depth_m=body.depth_m, shelf_m=body.shelf_m, protected=others)
            except ValueError as exc:
                from ..errors import ConfigError, Problem

                raise ConfigError([Problem(f"water.bodies[{index}]", f"{name}: {exc}", file=ctx.project.file)]) \
                    from None
            if not carved:
                height, carved = height.copy(), True
            moved = float(np.abs(carved_ground - ground)[~wet].max(initial=0.0))
            height[block] = carved_ground
            depths.append((block, depth))
            if moved > LEVEE_WARN_M or depth.max() > body.depth_m + LEVEE_WARN_M:
                ctx.warnings.append(
                    f"water body {name!r}: the level {level:.2f} m lies far from the ground: banks were built or cut "
                    f"by up to {moved:.1f} m and the water is up to {depth.max():.1f} m deep; check level_m")
            if shore.outline_cover < MIN_OUTLINE_COVER:
                ctx.warnings.append(
                    f"water body {name!r}: the shoreline's water covers only {100 * shore.outline_cover:.0f} % of "
                    "the outline (a narrow neck fell dry); widen the neck or give roughness_m")
            if abs(shore.dimension - body.dimension) > DIMENSION_TOLERANCE:
                ctx.warnings.append(
                    f"water body {name!r}: shoreline dimension {shore.dimension:.3f} misses the target "
                    f"{body.dimension:g} by more than ±{DIMENSION_TOLERANCE:g} (docs/water.md: "
                    + ("about 1.7 is the most a shoreline reaches on this lattice; a larger roughness_m widens "
                       "the band it may fill)" if shore.dimension < body.dimension else
                       "the outline is too small or too close to the site's edge for so smooth a shoreline)"))
            bank = height[block][ring] - level
            ok = (bank >= body.bank_m[0] - 1e-9) & (bank <= body.bank_m[1] + 1e-9)
            a = body.amplitude_m if body.amplitude_m is not None else float(np.mean(RIPPLE_RANGES[body.kind]["amplitude_m"]))
            f = body.frequency_hz if body.frequency_hz is not None else float(np.mean(RIPPLE_RANGES[body.kind]["frequency_hz"]))
            frequency_source = "water body" if body.frequency_hz is not None else f"middle of the {body.kind} range"
            zone = zone_template_frequency(ctx.objects.get("layout"), water, ctx.config.design.water_reach_m, cell) \
                if body.frequency_hz is None and body.kind == "dynamic" else None
            if zone is not None and body.kind == "dynamic":
                f, frequency_source = zone[1], f"zone {zone[0]!r} ({zone[2]})"
            ctx.warnings.extend(ripple_warnings(name, body.kind, a, f))
            mask_all |= water
            bodies.append({"name": name, "polygon": shore.polygon, "level_m": level, "config": body, "mask": water,
                           "ripple": {"block": bounding_box(water), "amplitude_m": a, "frequency_hz": f}})
            records.append({
                "name": name, "kind": body.kind, "placement": "outline" if body.outline is not None else "basin",
                "level_m": level, "area_m2": float(wet.sum() * cell * cell),
                "shoreline_area_m2": shore.area_m2, "perimeter_m": shore.perimeter_m,
                "target_area_m2": body.area_m2,
                "shoreline": {"target_dimension": body.dimension, "dimension": shore.dimension, "r2": shore.r2,
                              "met": bool(abs(shore.dimension - body.dimension) <= DIMENSION_TOLERANCE),
                              "tolerance": DIMENSION_TOLERANCE, "field_hurst": shore.hurst,
                              "iterations": shore.iterations, "realisation": shore.realisation,
                              "outline_cover": shore.outline_cover,
                              "band_half_width_m": shore.half_width_m, "field_sigma_m": shore.sigma_m, "box_px": list(shore.box_px),
                              "box_m": [shore.box_px[0] * shore.pixel_m, shore.box_px[1] * shore.pixel_m],
                              "image_px": shore.pixels, "vertices": int(len(shore.polygon)),
                              "roughness_m": shore.roughness_m, "midpoint": config.midpoint},
                "bank": {"range_m": list(body.bank_m), "cells": int(ring.sum()),
                         "share_within": float(ok.mean()) if ok.size else 1.0,
                         "min_m": float(bank.min()) if bank.size else None,
                         "max_m": float(bank.max()) if bank.size else None},
                "depth_m": {"max": float(depth.max()) if wet.any() else 0.0,
                            "mean": float(depth[wet].mean()) if wet.any() else 0.0},
                "ripple": {"amplitude_m": a, "frequency_hz": f, "frequency_source": frequency_source,
                           "hurst_target": body.ripple_hurst},
            })

        # a body's bank is clipped into its range when it is carved (carve), so it stays there unless
        # a later body's carving reaches it: the bank check is an invariant only for bodies whose
        # carve windows meet no other body's (docs/design-layer.md, "Invariants")
        for i, (record, (block, _)) in enumerate(zip(records, depths)):
            record["bank"]["touches_other_body"] = any(
                _blocks_meet(block, other) for j, (other, _) in enumerate(depths) if j != i)

        # the ripple field B_H (one per body's H: cells take their body's) and the phase φ, each
        # kept on its body's bounding box: the ripple frames write nothing beyond the water
        levels = max(1, math.ceil(math.log2(max(shape))))
        size = (1 << levels) + 1
        for index, (body, record) in enumerate(zip(bodies, records)):
            ripple = body["ripple"]
            rows, cols = ripple["block"]
            target = body["config"].ripple_hurst
            # midpoint fields read below their nominal H (docs/water.md): generate at the nominal H
            # whose field R/S measures as the target (a table measured once per lattice size)
            nominal = nominal_hurst(target, levels, config.midpoint) if config.midpoint == "standard" else target
            record["ripple"]["hurst_nominal"] = nominal
            field = midpoint_fbm(levels, hurst=nominal, seed=derive_seed(ctx.config.seed, 0x81B),
                                 stream=index, form=config.midpoint)
            ripple["b_h"] = ripple_field(field[rows, cols], body["mask"][rows, cols])
            # φ: a smooth field wrapped four times round [0, 2π), so it is spatially coherent (sin(… + φ) is
            # continuous across the wraps) and close to uniform on [0, 2π) as eq. (11) asks; any block
            # of it has the whole grid's bits
            smooth = fractal_noise(shape, cell_size_m=cell, wavelength_m=PHASE_WAVELENGTH_M,
                                   seed=derive_seed(ctx.config.seed, 0x9A5E), octaves=1,
                                   tile=(rows.start, cols.start, rows.stop - rows.start, cols.stop - cols.start))
            ripple["phase"] = 2.0 * math.pi * np.mod(4.0 * smooth, 1.0)
            # R/S on the increments of RS_LINES rows and as many columns (up to RS_LENGTH long)
            increments, length = rs_increments(field)
            try:
                estimate = rescaled_range_hurst(increments)
            except ValueError as exc:            # a tiny site: too short for R/S
                record["ripple"].update({"hurst_estimated": None, "hurst_raw_rs": None, "hurst_r2": None,
                                         "hurst_variogram": hurst_from_variogram(field).hurst,
                                         "hurst_method": f"R/S skipped: {exc}"})
                continue
            record["ripple"].update({"hurst_estimated": estimate.hurst, "hurst_raw_rs": estimate.raw_hurst,
                                     "hurst_variogram": hurst_from_variogram(field).hurst,
                                     "hurst_r2": estimate.r2, "hurst_method": f"R/S on the increments of {RS_LINES // 2} "
                                     f"rows and {RS_LINES // 2} columns ({length} long) of the {size}² field, "
                                     "calibrated by Monte Carlo on exact fGn of the same shape"})
        del field

        depth_all = np.zeros(shape)
        for block, depth in depths:
            depth_all[block] += depth
        if carved and outside is not None:        # a bank's cells beyond the boundary keep their ground
            height = np.where(outside, terrain, height)
        ctx.grids["height"] = height
        ctx.grids["slope"] = slope_deg(height, cell)
        ctx.grids["water_mask"] = mask_all.view(np.uint8)          # 0/1, sharing the mask's bytes
        ctx.grids["water_depth"] = depth_all
        from scipy.ndimage import binary_dilation

        from ..site.layout import excluded

        ctx.grids["exclusion"] = excluded(ctx.grids.get("exclusion"), binary_dilation(mask_all, iterations=1))
        ctx.objects["water"] = {"bodies": bodies}
        if "terrain" in ctx.metrics:
            ctx.metrics["terrain"]["slope_deg"] = slope_statistics(ctx.grids["slope"])
            ctx.metrics["terrain"]["height_m"] = height_statistics(height)
        n_frames = frame_count(config)
        ctx.metrics["water"] = {"bodies": records, "water_share": float(mask_all.mean()),
                                "frames": {"count": n_frames if config.frames else 0, "fps": config.fps,
                                           "duration_s": config.duration_s,
                                           "formula": "W = A·sin(2πft + φ)·B_H  (eq. (11))"},
                                "terrain_after_carving": True}


def ripple_field(field: np.ndarray, water: np.ndarray) -> np.ndarray:
    """B_H of eq. (11) on a body's block, normalised to span [−1, 1] on the water.

    Parameters
    ----------
    field : (rows, cols) float array
        The midpoint field on the body's block.
    water : (rows, cols) bool array
        The body's water cells on the same block.

    Returns
    -------
    (rows, cols) float64 array
        B_H: the field less its mean over the body's water, over the largest |deviation| there (so
        B_H spans [−1, 1] on the water), 0 off the water.
    """
    values = field[water]
    mean = values.mean() if values.size else 0.0
    peak = float(np.abs(values - mean).max()) if values.size else 1.0
    out = np.zeros(field.shape)
    out[water] = ((field - mean) / (peak or 1.0))[water]
    return out


def rs_increments(field: np.ndarray) -> tuple[np.ndarray, int]:
    """The increments of RS_LINES/2 rows and as many columns of a square lattice that the R/S check reads.

    Parameters
    ----------
    field : (n, n) float array
        The square lattice (a midpoint field).

    Returns
    -------
    increments : (RS_LINES, length) float array
        First differences along RS_LINES/2 evenly spaced rows, then along as many columns, each
        taken over the first ``length`` + 1 points.
    length : int
        Increments per line, min(n − 1, RS_LENGTH).
    """
    size = field.shape[0]
    pick = np.linspace(0, size - 1, RS_LINES // 2).astype(np.int64)
    length = min(size - 1, RS_LENGTH)
    return np.concatenate([np.diff(field[pick, :length + 1], axis=1),
                           np.diff(field[:length + 1, pick], axis=0).T]), length


#: nominal H of the midpoint generator at which its effective (R/S) H is measured
NOMINAL_GRID = np.linspace(0.3, 0.98, 18)
NOMINAL_SEEDS = (11, 12, 13, 14)


@functools.lru_cache(maxsize=16)
def _effective_hurst_table(levels: int, form: str) -> np.ndarray:
    """Mean calibrated R/S H of midpoint fields at each nominal H of NOMINAL_GRID (fixed seeds),
    computed once per machine (:func:`fractscape.calibration.cached_tables`: the kernel cache
    folder, under a hash of this module's and the R/S module's sources and the table's parameters)."""
    from pathlib import Path

    from ..analysis import hurst
    from ..calibration import cached_tables

    def compute() -> dict:
        from ..kernels.diamond_square import midpoint_fbm

        out = np.empty(NOMINAL_GRID.size)
        for i, h in enumerate(NOMINAL_GRID):
            out[i] = np.mean([hurst.rescaled_range_hurst(rs_increments(midpoint_fbm(
                levels, hurst=float(h), seed=seed, form=form))[0]).hurst for seed in NOMINAL_SEEDS])
        return {"table": np.maximum.accumulate(out)}

    key = (Path(__file__).read_bytes() + Path(hurst.__file__).read_bytes()
           + repr((levels, form, NOMINAL_GRID.tolist(), NOMINAL_SEEDS, RS_LINES, RS_LENGTH)).encode())
    return cached_tables(f"effective-hurst-{levels}-{form}", key, compute, ("table",))["table"]


def nominal_hurst(target: float, levels: int, form: str = "standard") -> float:
    """The generator's nominal H whose field R/S reads as ``target`` (clipped to the measured range).

    Parameters
    ----------
    target : float
        The Hurst exponent R/S analysis should measure.
    levels : int
        Levels L of the midpoint lattice ((2^L + 1)² points).
    form : {"standard", "paper"}, optional
        Midpoint displacement of the field.

    Returns
    -------
    float
        The nominal H, interpolated in a table of the calibrated R/S H of midpoint fields at each
        nominal H of NOMINAL_GRID (seeds NOMINAL_SEEDS, measured once per ``levels`` and ``form``)
        and clipped to NOMINAL_GRID's range [0.3, 0.98]; ``target`` itself when the lattice is too
        small for R/S.
    """
    try:
        table = _effective_hurst_table(levels, form)
    except ValueError:                   # too small a lattice for R/S: no correction
        return target
    return float(np.clip(np.interp(target, table, NOMINAL_GRID), NOMINAL_GRID[0], NOMINAL_GRID[-1]))
