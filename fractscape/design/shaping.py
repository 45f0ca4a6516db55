"""Zones stage: the site plan on the grid, and terrain shaping per zone (paper IV.A, Table 1's
"generation optimization – verification and adjustment").

Each zone's limits come from its templates (:mod:`fractscape.design.presets`). Shaping, for every
zone z with mean height m_z, elevation coefficient k_z and weight w_z (1 inside, fading to 0
over ``design.blend_m`` outside, 0 inside other zones and buildings):

1. relief scaled about the zone's mean: h ← h + w_z·(1 − k_z)·(m_z − h), i.e. h' = m_z + k_z·(h − m_z)
   inside (eq. (5)'s elevation coefficient acting on the zone's own relief, not pulling it down to
   H_min; docs/design-layer.md);
2. where the zone asks for a lower slope bound (children: 5–10°), mounds of constant slope
   (Worley F1 cones, :func:`fractscape.kernels.noise.cell_distance`) are added;
3. buildings and hard areas become level pads at their median ground height;
4. one slope-limited envelope over the whole grid with a talus per cell
   (:func:`fractscape.kernels.relax.slope_envelope`, exact, no sweeps to run out of): each zone's
   upper slope limit inside it and over its blend band, rising beyond it, so no cliff appears at
   an edge. ``design.relax`` picks the cut, the fill or (default) their mean.

Then every zone is measured (slope and relief statistics); a zone that fails halves its
elevation coefficient (bisection towards 0) and, for a lower slope bound, steepens its mounds,
for at most ``design.rounds`` rounds. The rounds, the final parameters and any residual
violation are reported, never silently dropped.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._rng import derive_seed
from ..site.ground import TIE_IN_GRADE, tie_in
from ..site.layout import excluded
from .network import design_layer_bytes
from .presets import terrain_checks
from ..stage_spec import StageSpec

__all__ = ["FREE_TALUS_DEG", "TALUS_MARGIN_DEG", "TALUS_RAMP_DEG_PER_M", "PAD_BLEND_M", "MOUND_MARGIN_DEG",
           "MOUND_RELIEF_SHARE", "MOUND_PITCH_MAX_M", "MOUND_MIN_CELLS", "MOUND_STEP",
           "mound_slope_deg", "mound_pitch_m", "shaping_talus", "ZonesStage"]

#: talus where no zone sets a slope limit: (almost) no limit there
FREE_TALUS_DEG = 89.0
#: the envelope aims this far under a zone's upper slope limit, so that rounding (≈ 1e-13°) and the
#: checks' own arithmetic cannot leave slopes a hair above the limit
TALUS_MARGIN_DEG = 0.1
#: beyond a zone's blend band its slope limit relaxes by this much per metre
TALUS_RAMP_DEG_PER_M = 4.0
#: buildings' pads fade out over this distance
PAD_BLEND_M = 4.0
#: mound slope: this far below the upper limit (or above the lower one when there is no upper limit)
MOUND_MARGIN_DEG = 0.5
#: mounds use this share of the zone's relief limit
MOUND_RELIEF_SHARE = 0.8
MOUND_PITCH_MAX_M = 8.0
MOUND_MIN_CELLS = 4
#: a failing lower bound steepens the mounds by this factor per round (up to the upper limit)
MOUND_STEP = 1.15


def mound_slope_deg(zone) -> float | None:
    """Slope of the mounds a zone with a lower slope bound gets (None: no bound, no mounds).

    Parameters
    ----------
    zone : ResolvedZone
        The zone; its ``slope_min_deg`` and ``slope_max_deg`` are read.

    Returns
    -------
    float or None
        Degrees: ``max(slope_min_deg, slope_max_deg − MOUND_MARGIN_DEG)`` when the zone has an upper
        limit too, ``slope_min_deg + 2`` when it has none; None when it has no lower bound.
    """
    if zone.slope_min_deg is None:
        return None
    if zone.slope_max_deg is not None:
        return max(zone.slope_min_deg, zone.slope_max_deg - MOUND_MARGIN_DEG)
    return zone.slope_min_deg + 2.0


def mound_pitch_m(zone, slope: float, cell_size_m: float) -> float:
    """Feature spacing of the mounds (the pitch of :func:`fractscape.kernels.noise.cell_distance`).

    Parameters
    ----------
    zone : ResolvedZone
        The zone; its ``relief_max_m`` is read.
    slope : float
        The mounds' slope s in degrees (:func:`mound_slope_deg`).
    cell_size_m : float
        Cell edge Δ in metres.

    Returns
    -------
    float
        The pitch in metres, ``min(MOUND_RELIEF_SHARE · relief_max_m / tan(s), MOUND_PITCH_MAX_M)``
        and at least ``MOUND_MIN_CELLS · Δ``; ``max(MOUND_PITCH_MAX_M, MOUND_MIN_CELLS · Δ)`` when the
        zone has no relief limit.

    Notes
    -----
    The mounds' height tan(s)·F1_max ≈ tan(s)·pitch stays within MOUND_RELIEF_SHARE of the zone's
    relief limit, and a mound spans at least MOUND_MIN_CELLS cells (finer ones are not resolved by
    the grid's slope, eq. (6)). tan(s) is taken as at least 1e-6.
    """
    if zone.relief_max_m is None:
        return max(MOUND_PITCH_MAX_M, MOUND_MIN_CELLS * cell_size_m)
    pitch = MOUND_RELIEF_SHARE * zone.relief_max_m / max(1e-6, math.tan(math.radians(slope)))
    return float(max(min(pitch, MOUND_PITCH_MAX_M), MOUND_MIN_CELLS * cell_size_m))


def shaping_talus(zones, weights, cell_size_m: float) -> np.ndarray:
    """The talus per cell of the shaping envelope (:func:`fractscape.kernels.relax.slope_envelope`).

    Parameters
    ----------
    zones : list of ResolvedZone
        The zones; their ``slope_max_deg`` is read.
    weights : list of (rows, cols) float arrays
        Each zone's blend weight (:attr:`fractscape.site.layout.SiteLayout.weight`): > 0 over the
        zone and its blend band.
    cell_size_m : float
        Cell edge in metres.

    Returns
    -------
    (rows, cols) float64 array
        The talus in degrees; a (1, 1) array of ``FREE_TALUS_DEG`` when there are no weights.

    Notes
    -----
    A zone's upper slope limit over the zone and its blend band, rising by TALUS_RAMP_DEG_PER_M
    with the distance beyond the band (so the envelope does not leave a cliff where the limit
    would otherwise end), FREE_TALUS_DEG far away. Per cell, over the zones z with an upper limit
    and some weight > 0,

    .. math:: T = \\min\\left(T_{free}, \\min_z \\big(\\max(0.1, s_z - m) + r \\, d_z\\big)\\right)

    with :math:`T_{free}` = ``FREE_TALUS_DEG``, :math:`s_z` the zone's ``slope_max_deg``,
    :math:`m` = ``TALUS_MARGIN_DEG``, :math:`r` = ``TALUS_RAMP_DEG_PER_M`` and :math:`d_z` the
    distance in metres to the nearest cell of weight > 0 (0 on them).
    """
    from scipy.ndimage import distance_transform_edt

    talus = np.full(weights[0].shape if weights else (1, 1), FREE_TALUS_DEG)
    for z, w in zip(zones, weights):
        if z.slope_max_deg is not None and (w > 0).any():
            beyond = distance_transform_edt(w <= 0) * cell_size_m
            limit = max(0.1, z.slope_max_deg - TALUS_MARGIN_DEG)
            talus = np.minimum(talus, limit + TALUS_RAMP_DEG_PER_M * beyond)
    return np.minimum(talus, FREE_TALUS_DEG)


class ZonesStage:
    """Adds the grid ``zone`` (0 outside, i + 1 in zone i); shapes ``height`` and recomputes ``slope``;
    marks buildings and hard areas in ``exclusion``; leaves the layout in ``ctx.objects['layout']``."""

    name = "zones"
    channels = {"zone": "zone index + 1 (0: no zone; names in the report)"}
    spec = StageSpec(config=("seed", "site", "design", "buildings"),
                     reads=("height", "exclusion", "existing", "boundary_distance"),
                     writes=("height", "slope", "zone", "exclusion"), reads_objects=("layout",),
                     writes_objects=("layout",), writes_metrics=("terrain", "zones"), kind="non-local")

    def enabled(self, config) -> bool:
        return bool(config.zones or config.buildings)

    def peak_bytes(self, config) -> int:
        return design_layer_bytes(config)

    def run(self, ctx) -> None:
        from ..kernels.noise import cell_distance
        from ..kernels.relax import slope_envelope
        from ..kernels.slope import slope_deg
        from ..analysis.slope_stats import height_statistics, slope_statistics

        config = ctx.config
        design = config.design
        grid = ctx.grid
        cell = grid.cell_size_m
        layout = ctx.objects["layout"]
        base = ctx.grids["height"]
        zones = layout.zones

        # the talus per cell: each zone's upper slope limit inside it and over its blend band
        talus = shaping_talus(zones, layout.weight, cell)
        # the zones' own ground (pads are flat by construction and not the zone's to shape)
        ground = [m & ~layout.buildings & ~layout.hard for m in layout.inside]
        means = [float(base[g].mean()) if g.any() else float(base[m].mean()) if m.any() else float(base.mean())
                 for g, m in zip(ground, layout.inside)]
        pads = []
        from ..site.rasterise import polygon_mask

        for b in config.buildings:
            inside = polygon_mask(grid, b.polygon) > 0.5
            level = float(np.median(base[inside])) if inside.any() else float(base.mean())
            pads.append((polygon_mask(grid, b.polygon, feather_m=PAD_BLEND_M), level))
        mounds = {}
        for i, z in enumerate(zones):
            s = mound_slope_deg(z)
            if s is not None:
                pitch = mound_pitch_m(z, s, cell)
                f1 = cell_distance(grid.shape, cell_size_m=cell, pitch_m=pitch,
                                   seed=derive_seed(config.seed, 0x40D, i))
                mounds[i] = {"slope_deg": s, "pitch_m": pitch, "shape": f1.max() - f1}

        boundary = ctx.grids.get("boundary_distance")
        reference = ctx.grids.get("existing", base)
        grade = config.site.ground.tie_in_grade if config.site.ground is not None else TIE_IN_GRADE
        k = [float(z.elevation_coefficient) for z in zones]
        previous = [None] * len(zones)
        stuck = [False] * len(zones)
        k_start = list(k)
        history = []
        checks = []
        for round_index in range(1, design.rounds + 1):
            height = base.copy()
            for i, (z, w) in enumerate(zip(zones, layout.weight)):
                if k[i] < 1.0:
                    height += w * (1.0 - k[i]) * (means[i] - base)
                if i in mounds:
                    m = mounds[i]
                    height += w * math.tan(math.radians(m["slope_deg"])) * m["shape"]
            for weight, level in pads:
                height += weight * (level - height)
            height, changed = slope_envelope(height, cell_size_m=cell, talus_deg=talus, mode=design.relax)
            if boundary is not None:        # outside the boundary the ground stays as it was
                height = tie_in(height, reference, boundary, band_m=0.0, grade=grade)
            slope = slope_deg(height, cell)
            checks = [terrain_checks(z, height, slope, m) for z, m in zip(zones, ground)]
            failing = [i for i, c in enumerate(checks) if not all(x["passed"] for x in c)]
            history.append({"round": round_index, "elevation_coefficients": [round(v, 6) for v in k],
                            "relax": {"mode": design.relax, "cells_changed": changed},
                            "failing": [zones[i].name for i in failing]})
            if not failing or round_index == design.rounds:
                break
            for i in failing:
                names = {x["constraint"] for x in checks[i] if not x["passed"]}
                measured = {x["constraint"]: x["measured"] for x in checks[i]}
                if names & {"slope_max_deg", "relief_max_m"} and not stuck[i]:
                    # halving k that no longer changes what fails cannot help: the limit is set by the
                    # ground around the zone (or by the mounds), so stop bisecting and report it
                    if previous[i] is not None and all(
                            abs(measured[c] - previous[i].get(c, math.inf)) <= 1e-3 * max(1.0, abs(measured[c]))
                            for c in names & {"slope_max_deg", "relief_max_m"}):
                        stuck[i] = True
                    else:
                        k[i] *= 0.5                  # bisect towards 0 (flat at the zone's mean)
                previous[i] = measured
                if "slope_min_deg" in names and i in mounds:
                    top = zones[i].slope_max_deg or 89.0
                    mounds[i]["slope_deg"] = min(top, mounds[i]["slope_deg"] * MOUND_STEP)

        ctx.grids["height"] = height
        ctx.grids["slope"] = slope
        ctx.grids["zone"] = layout.zone_id          # class grids stay in their integer type (EXR: float32)
        ctx.grids["exclusion"] = excluded(ctx.grids.get("exclusion"), layout.buildings | layout.hard)
        # the blend weights (8 bytes a cell per zone) were for shaping only: not kept for the writers
        ctx.objects["layout"] = dataclasses.replace(layout, weight=None)
        ctx.metrics["terrain"]["slope_deg"] = slope_statistics(slope)
        ctx.metrics["terrain"]["height_m"] = height_statistics(height)
        shaping = []
        for i, z in enumerate(zones):
            residual = [x for x in checks[i] if not x["passed"]]
            record = {"zone": z.name, "elevation_coefficient_start": k_start[i], "elevation_coefficient": k[i],
                      "mean_height_m": means[i], "area_m2": float(layout.inside[i].sum() * cell * cell),
                      "residual": residual}
            if i in mounds:
                record["mounds"] = {"slope_deg": mounds[i]["slope_deg"], "pitch_m": mounds[i]["pitch_m"]}
            shaping.append(record)
            for x in residual:
                ctx.warnings.append(f"zone {z.name!r}: after {len(history)} shaping rounds {x['constraint']} is "
                                    f"{x['measured']:.3g} ({x['statistic']}), target {x['target']}")
        ctx.metrics["zones"] = {"shaping": {"rounds": len(history), "history": history, "zones": shaping,
                                            "blend_m": design.blend_m},
                                "zones": [z.report() for z in zones]}
