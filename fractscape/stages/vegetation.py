"""Vegetation stage: grow the paper's arbors and shrubs (II.C) and place them by slope (III.B.2).

Inputs from earlier stages: ``height``, ``slope`` (eq. (6)) and ``dimension`` (the local
terrain dimension of eq. (8-1)); optionally ``exclusion`` (1 where nothing may grow: water,
paths, buildings, open social space — the water and design-layer stages fill it in) and
``plant_density`` (a per-cell weight d in [0, 1]: plants per area ∝ d). The project's
``vegetation.exclude`` polygons are added to the exclusion.

Steps:

1. Candidates: one jittered point per lattice cell, its deviates keyed by position
   (:mod:`fractscape.kernels.placement`), dropped where excluded (or of density weight 0).
2. Each candidate's category by its slope α (III.B.2): α > steep_slope_deg: drought-tolerant
   shrubs only; α < flat_slope_deg: arbors (and flat_shrub_share shrubs) over lawn; between,
   the shrub share rises linearly to 1. Then a species by weight, an angle class from
   Δθ = k·(α − α₀) + k_eco·(D − 1.3) (eq. (14) and (8-1)) and one of ``variants`` seeds.
3. Every (species, angle class, seed) used is grown once (:func:`fractscape.plants.grow_variants`).
4. Greedy Poisson-disk acceptance in priority order, spacing (1 − overlap)·(sᵢ + sⱼ) with
   s = r/√d from the grown canopy radius r and the density weight d, until the union canopy
   cover reaches the coverage target.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .._rng import derive_seed
from ..analysis.vegetation import coverage_sum, coverage_union, shannon_index
from ..geometry import sample_bilinear, sample_nearest
from ..plants import (PLANT_KINDS, TARGET_DIMENSION, angle_offset_deg, draw_variant, grow_variants,
                      resolved_species)

#: most candidates of one run: a huge site gets a coarser lattice (spacing still holds, packing is looser)
MAX_CANDIDATES = 4_000_000
#: cells of lower density weight get no plants
MIN_DENSITY = 1e-3
#: sub-cells per cell edge of the canopy-cover raster (so cover per cell has 1/16 steps)
COVER_SUBSAMPLE = 4
MAX_COVER_SUBCELLS = 64_000_000


@dataclass
class Plants:
    """The placed plants (arrays of one entry per plant) and the grown variants they use."""

    variants: list              # GrownVariant, those used
    variant: np.ndarray         # index into variants
    species: list               # name per plant
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    yaw_rad: np.ndarray
    slope_deg: np.ndarray
    delta_theta_deg: np.ndarray  # the exact eq. (8-1) + (14) offset at the plant (variants use its class centre)
    zone: list
    species_info: dict          # name -> resolved species record

    def __len__(self) -> int:
        return int(self.x.size)

    def table(self) -> list[dict]:
        """The plant table: id, species, x, y, z, height, canopy radius, rotation, zone."""
        rows = []
        for i in range(len(self)):
            v = self.variants[self.variant[i]]
            rows.append({"id": i + 1, "species": self.species[i], "x_m": round(float(self.x[i]), 3),
                         "y_m": round(float(self.y[i]), 3), "z_m": round(float(self.z[i]), 3),
                         "height_m": round(v.height_m, 3), "canopy_radius_m": round(v.canopy_radius_m, 3),
                         "rotation_deg": round(math.degrees(float(self.yaw_rad[i])), 2), "zone": self.zone[i],
                         "variant": variant_name(v.params), "slope_deg": round(float(self.slope_deg[i]), 2),
                         "delta_theta_deg": round(float(self.delta_theta_deg[i]), 3)})
        return rows


def candidate_pitch_m(width_m: float, depth_m: float, r_min_m: float, factor: float) -> float:
    """Lattice pitch of the candidates: ½·(1 − overlap)·r_min, so the smallest plants can pack
    densely, but no finer than MAX_CANDIDATES allow on the site."""
    return max(0.05, 0.5 * factor * r_min_m, math.sqrt(width_m * depth_m / MAX_CANDIDATES))


def variant_name(params) -> str:
    sign = "p" if params.angle_class >= 0 else "m"
    return f"{params.species}_a{sign}{abs(params.angle_class)}_v{params.variant}"


def shrub_share(slope_deg: np.ndarray, flat: float, steep: float, flat_share: float) -> np.ndarray:
    """Share of shrubs among the plants on a slope (III.B.2; linear between the thresholds)."""
    if steep <= flat:
        ramp = (slope_deg > flat).astype(np.float64)
    else:
        ramp = np.clip((slope_deg - flat) / (steep - flat), 0.0, 1.0)
    return flat_share + (1.0 - flat_share) * ramp


def choose_species(u_cat, u_species, slope_deg, species: list, config) -> np.ndarray:
    """Species index per candidate (−1: nothing may grow there) by the slope rules."""
    kinds = np.array([s.kind for s in species])
    weights = np.array([s.weight for s in species], dtype=np.float64)
    drought = np.array([bool(s.drought_tolerant) for s in species])
    steep = slope_deg > config.steep_slope_deg
    want_shrub = u_cat < shrub_share(slope_deg, config.flat_slope_deg, config.steep_slope_deg,
                                     config.flat_shrub_share)
    out = np.full(slope_deg.shape, -1, dtype=np.int64)
    pools = {
        "arbor": (kinds == "arbor") & (weights > 0),
        "shrub": (kinds == "shrub") & (weights > 0),
        "steep": (kinds == "shrub") & drought & (weights > 0),
    }
    for pool, where in (("steep", steep), ("shrub", ~steep & want_shrub), ("arbor", ~steep & ~want_shrub)):
        members = np.flatnonzero(pools[pool])
        if members.size == 0 or not where.any():
            continue
        cum = np.cumsum(weights[members])
        pick = np.searchsorted(cum, u_species[where] * cum[-1], side="right")
        out[where] = members[np.minimum(pick, members.size - 1)]
    return out


def shortfall_reason(n_plant_species: int, dropped_excluded: int, no_species: int, *, candidates_total: int) -> str:
    """Why placement stopped below its coverage target, in words."""
    if n_plant_species == 0:
        return "no arbor or shrub species is listed (lawn and ground cover are areas)"
    parts = []
    if candidates_total == 0:
        return "the site has no ground to plant"
    if dropped_excluded:
        parts.append(f"{dropped_excluded / candidates_total:.0%} of the ground is excluded or has no density")
    if no_species:
        parts.append(f"{no_species / candidates_total:.0%} of it has no listed species allowed on its slope "
                     "(steep ground needs a drought-tolerant shrub, flat ground an arbor)")
    if dropped_excluded + no_species < candidates_total:
        parts.append("the rest is full at the required spacing")
    return "; ".join(parts)


def canopy_warnings(plants: Plants) -> list[str]:
    """One line per species whose grown crowns leave its canopy_m2 range."""
    out = []
    for name, s in plants.species_info.items():
        areas = [v.canopy_area_m2 for v in plants.variants if v.params.species == name]
        lo, hi = s.canopy_m2
        outside = [a for a in areas if not lo <= a <= hi]
        if outside:
            out.append(f"vegetation species {name!r}: {len(outside)} of {len(areas)} grown variants have crowns of "
                       f"{min(outside):.1f}–{max(outside):.1f} m², outside its canopy_m2 [{lo:g}, {hi:g}]; "
                       "spacing and coverage use the grown crowns")
    return out


def range_warnings(species) -> list[str]:
    """One line per species parameter outside the recommended range for its kind (the paper's, II.C;
    shrub trunk and twig lengths, which the paper does not give, ours)."""
    from ..config.model import PAPER_RANGES

    out = []
    for s in species:
        column = 0 if s.kind == "arbor" else 1
        for key, ranges in PAPER_RANGES.items():
            lo, hi = ranges[column]
            a, b = getattr(s, key)
            if a < lo or b > hi:
                out.append(f"vegetation species {s.name!r}: {key} [{a:g}, {b:g}] leaves the recommended "
                           f"{s.kind} range {lo:g}–{hi:g} (docs/vegetation.md); growing it as given")
    return out


class VegetationStage:
    """Adds the grid ``vegetation`` (share of each cell under canopy) and ``ctx.objects['plants']``."""

    name = "vegetation"
    channels = {"vegetation": "share of cell under canopy (0–1)"}

    def enabled(self, config) -> bool:
        return config.vegetation.enabled

    def run(self, ctx) -> None:
        from ..geometry import polygon_mask
        from ..kernels.placement import N_DEVIATES, accept_plants, candidate_deviates

        config = ctx.config.vegetation
        grid = ctx.grid
        cell = grid.cell_size_m
        species = resolved_species(config)
        plant_species = [s for s in species if s.kind in PLANT_KINDS]
        excluded = ctx.grids.get("exclusion", np.zeros((grid.rows, grid.columns))) > 0.5
        for mask in config.exclude:
            excluded |= polygon_mask(grid, mask.polygon, invert=mask.invert) > 0.5
        density = ctx.grids.get("plant_density")

        # 1. candidates on a lattice fine enough for the smallest canopy
        factor = 1.0 - config.canopy_overlap
        r_min = min((math.sqrt(s.canopy_m2[0] / math.pi) for s in plant_species), default=1.0)
        pitch = candidate_pitch_m(grid.width_m, grid.depth_m, r_min, factor)
        lat_cols = max(1, int(math.ceil(grid.width_m / pitch)))
        lat_rows = max(1, int(math.ceil(grid.depth_m / pitch)))
        seed = derive_seed(ctx.config.seed, 0x0E6E)
        u = np.empty((lat_rows * lat_cols, N_DEVIATES))
        candidate_deviates(lat_rows, lat_cols, seed, u)
        jj, ii = np.meshgrid(np.arange(lat_cols), np.arange(lat_rows))
        x = (jj.ravel() + u[:, 0]) * pitch
        y = (ii.ravel() + u[:, 1]) * pitch
        # plants stand within the cell centres' hull, where the terrain mesh is
        half = 0.5 * cell
        on_site = (x >= half) & (x <= grid.width_m - half) & (y >= half) & (y <= grid.depth_m - half)
        weight = np.ones(x.size) if density is None else np.clip(sample_nearest(density, x, y, cell), 0.0, 1.0)
        keep = on_site & ~sample_nearest(excluded, x, y, cell) & (weight >= MIN_DENSITY)
        candidates_on_site = int(np.count_nonzero(on_site))
        dropped_excluded = candidates_on_site - int(np.count_nonzero(keep))
        x, y, u, weight = x[keep], y[keep], u[keep], weight[keep]
        slope = sample_nearest(ctx.grids["slope"], x, y, cell)
        dim = sample_nearest(ctx.grids["dimension"], x, y, cell) if "dimension" in ctx.grids else np.full(x.size, 1.3)
        dim = np.where(np.isfinite(dim), dim, 1.3)

        # 2. species, angle class, variant
        pick = choose_species(u[:, 3], u[:, 4], slope, plant_species, config) if plant_species else \
            np.full(x.size, -1)
        ok = pick >= 0
        no_species = int(np.count_nonzero(~ok))
        x, y, u, slope, dim, pick, weight = x[ok], y[ok], u[ok], slope[ok], dim[ok], pick[ok], weight[ok]
        alpha0 = np.array([s.ideal_slope_deg for s in plant_species])[pick] if pick.size else np.zeros(0)
        delta_theta = angle_offset_deg(slope, dim, alpha0, k_slope=config.k_slope, k_eco_deg=config.k_eco_deg)
        angle_class = np.round(delta_theta / config.angle_step_deg).astype(np.int64)
        variant_seed = np.minimum((u[:, 5] * config.variants).astype(np.int64), config.variants - 1)

        # 3. grow every variant that a candidate may use
        keys = sorted(set(zip(pick.tolist(), angle_class.tolist(), variant_seed.tolist())))
        params = [draw_variant(plant_species[s], variant=v, angle_class=a,
                               delta_theta_deg=a * config.angle_step_deg,
                               seed=derive_seed(ctx.config.seed, 0x7EE, s, a + 10_000, v))
                  for s, a, v in keys]
        check = getattr(ctx, "check_stop", None)
        grown = grow_variants(params, max_symbols=config.max_symbols, check_stop=check)
        index = {k: i for i, k in enumerate(keys)}
        cand_variant = np.array([index[k] for k in zip(pick.tolist(), angle_class.tolist(), variant_seed.tolist())],
                                dtype=np.int64)
        radius = np.array([g.canopy_radius_m for g in grown])[cand_variant] if grown else np.zeros(0)

        # 4. Poisson-disk acceptance up to the coverage target
        sub = COVER_SUBSAMPLE
        while sub > 1 and grid.rows * grid.columns * sub * sub > MAX_COVER_SUBCELLS:
            sub //= 2
        cover = np.zeros((grid.rows * sub, grid.columns * sub), dtype=np.uint8)
        target = int(math.ceil(config.coverage * cover.size))
        # the density weight d acts twice, so that it holds before and after the ground fills up:
        # exponential clocks of rate d order the candidates (early plants arrive with intensity ∝ d)
        # and spacing grows as 1/√d (a full stand holds ∝ d plants per area)
        order = np.argsort(-np.log1p(-u[:, 6]) / weight, kind="stable")
        spacing = radius / np.sqrt(weight)
        accepted = np.zeros(x.size, dtype=np.bool_)
        bucket = max(1e-3, 2.0 * factor * float(spacing.max(initial=r_min)))
        covered = 0
        if target > 0 and x.size:
            covered = accept_plants(x, y, spacing, radius, order, factor, bucket, grid.width_m, grid.depth_m,
                                    cover, cell / sub, target, accepted)
        cover_share = cover.reshape(grid.rows, sub, grid.columns, sub).mean(axis=(1, 3))
        ctx.grids["vegetation"] = cover_share

        # keep the plants in a stable order (north-west first) and only the variants they use
        chosen = np.flatnonzero(accepted)
        chosen = chosen[np.lexsort((x[chosen], -y[chosen]))]
        used = sorted(set(cand_variant[chosen].tolist()))
        remap = {old: new for new, old in enumerate(used)}
        info = {s.name: s for s in plant_species}
        plants = Plants(
            variants=[grown[i] for i in used],
            variant=np.array([remap[v] for v in cand_variant[chosen]], dtype=np.int64),
            species=[plant_species[s].name for s in pick[chosen]],
            x=x[chosen], y=y[chosen], z=sample_bilinear(ctx.grids["height"], x[chosen], y[chosen], cell),
            yaw_rad=2.0 * math.pi * u[chosen, 7], slope_deg=slope[chosen],
            delta_theta_deg=delta_theta[chosen], zone=["site"] * int(chosen.size), species_info=info)
        ctx.warnings.extend(range_warnings(plant_species))
        ctx.warnings.extend(canopy_warnings(plants))
        ctx.objects["plants"] = plants
        ctx.objects["species"] = species
        ctx.metrics["vegetation"] = self._metrics(ctx, plants, species, grown, cover_share, excluded, covered,
                                                  cover.size, target, x.size)
        if target > 0 and covered < target:
            ctx.warnings.append(
                f"vegetation.coverage: reached {covered / cover.size:.1%} of the site, below the target "
                f"{config.coverage:.0%}: " + shortfall_reason(len(plant_species), dropped_excluded, no_species,
                                                              candidates_total=candidates_on_site))

    @staticmethod
    def _metrics(ctx, plants: Plants, species, grown, cover_share, excluded, covered, subcells, target,
                 candidates) -> dict:
        config = ctx.config.vegetation
        grid = ctx.grid
        site_area = grid.width_m * grid.depth_m
        canopy_areas = np.array([plants.variants[v].canopy_area_m2 for v in plants.variant])
        counts = {s.name: 0 for s in species if s.kind in PLANT_KINDS}
        for name in plants.species:
            counts[name] += 1
        diversity = shannon_index(list(counts.values()))
        slope = ctx.grids["slope"]
        open_ground = (~excluded) & (cover_share < 0.5)
        areas = {}
        for s in species:
            if s.kind == "lawn":
                areas[s.name] = open_ground & (slope < config.flat_slope_deg)
            elif s.kind == "groundcover":
                areas[s.name] = open_ground & (slope >= config.flat_slope_deg) & (slope <= config.steep_slope_deg)
        cell_area = grid.cell_size_m ** 2
        steep = plants.slope_deg > config.steep_slope_deg
        flat = plants.slope_deg < config.flat_slope_deg
        kinds = np.array([plants.species_info[n].kind for n in plants.species]) if len(plants) else np.array([])
        drought = np.array([bool(plants.species_info[n].drought_tolerant) for n in plants.species], dtype=bool)
        variants = []
        for v in plants.variants:
            p = v.params
            lo, hi = plants.species_info[p.species].canopy_m2
            variants.append({
                "name": variant_name(p), "parameters": asdict(p), "levels_K": p.levels, "branches_M": p.branches,
                "segments": int(len(v.seg_start)), "segments_per_level": v.segments_per_level(),
                "expected_segments_per_level": p.expected_segments(), "leaves": int(len(v.leaf_pos)),
                "height_m": v.height_m, "canopy_area_m2": v.canopy_area_m2,
                "canopy_in_species_range": bool(lo <= v.canopy_area_m2 <= hi),
                "trunk_radius_m": float(v.radius[0]) if len(v.radius) else 0.0,
                "silhouette": v.silhouette, "plants": int(np.sum(plants.variant == len(variants)))})
        dims = {}
        for kind in PLANT_KINDS:
            ds = [x["silhouette"]["dimension"] for x in variants if x["parameters"]["kind"] == kind]
            if ds:
                dims[kind] = {"target": TARGET_DIMENSION[kind], "mean": float(np.mean(ds)),
                              "min": float(np.min(ds)), "max": float(np.max(ds)), "variants": len(ds)}
        return {
            "plants": len(plants),
            "candidates": int(candidates),
            "coverage": {
                "target": config.coverage,
                "union": coverage_union(cover_share),
                "sum_eq10": coverage_sum(canopy_areas, site_area),
                "reached": bool(covered >= target),
                "constraint_uses": "union (the ground under canopy, overlaps once)",
                "total_area_m2": site_area,
                "raster": f"canopy disks of radius √(S_i/π) on {subcells // (grid.rows * grid.columns)} "
                          "sub-cells per cell",
            },
            "diversity": {**diversity, "counted": "individual arbors and shrubs (lawn and ground cover are areas)"},
            "species_counts": counts,
            "areas_m2": {name: float(mask.sum() * cell_area) for name, mask in areas.items()},
            "excluded_area_m2": float(excluded.sum() * cell_area),
            "placement_rules": {
                "flat_slope_deg": config.flat_slope_deg, "steep_slope_deg": config.steep_slope_deg,
                "plants_on_steep": int(steep.sum()),
                "plants_on_steep_not_drought_tolerant_shrubs": int(np.sum(steep & ~((kinds == "shrub") & drought))),
                "shrubs_on_flat": int(np.sum(flat & (kinds == "shrub"))),
                "arbors_on_flat": int(np.sum(flat & (kinds == "arbor"))),
            },
            "silhouette_dimension": dims,
            "variants": variants,
            "angle_adjustment_deg": {
                "formula": "Δθ = k·(α − α₀) + k_eco·(D_terrain − 1.3)  (eq. (14), (8-1))",
                "k": config.k_slope, "k_eco_deg": config.k_eco_deg, "class_step_deg": config.angle_step_deg,
                "min": float(plants.delta_theta_deg.min()) if len(plants) else None,
                "max": float(plants.delta_theta_deg.max()) if len(plants) else None,
            },
            "plant_table": plants.table(),
        }
