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
3. Every (species, angle class, seed) used is derived and measured once
   (:func:`fractscape.vegetation.tree.derive_variants`); after step 4 the variants that plants use are grown.
4. Greedy Poisson-disk acceptance in priority order, spacing (1 − overlap)·(sᵢ + sⱼ) with
   s = r/√d from the grown canopy radius r and the density weight d, until the union canopy
   cover reaches the coverage target.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from .._rng import derive_seed
from ..analysis.vegetation import COVER_SUBSAMPLE, coverage_sum, coverage_union, shannon_index
from ..site.rasterise import sample_bilinear, sample_nearest
from .regions import PlantingRegions, planting_regions, reserve_species
from .species import PLANT_KINDS, resolved_species
from .tree import TARGET_DIMENSION, angle_offset_deg, derived_and_measured, draw_variant, variant_name
from ..stage_spec import StageSpec

__all__ = ["MAX_CANDIDATES", "MIN_DENSITY", "MAX_COVER_SUBCELLS", "CANDIDATE_BLOCK", "CANDIDATE_BYTES",
           "COVER_BYTES_PER_SUBCELL", "VEGETATION_BYTES_PER_CELL", "Plants", "Candidates", "variant_keys",
           "find_candidates", "candidate_pitch_m", "shrub_share", "choose_species",
           "shortfall_reason", "canopy_warnings", "range_warnings", "Placement", "place_plants", "VegetationStage"]

#: most candidates of one run: a huge site gets a coarser lattice (spacing still holds, packing is looser)
MAX_CANDIDATES = 4_000_000
#: cells of lower density weight get no plants
MIN_DENSITY = 1e-3
MAX_COVER_SUBCELLS = 64_000_000
#: lattice cells sorted out at a time in step 1, so the per-cell temporaries stay small
CANDIDATE_BLOCK = 1 << 14
#: peak memory (fractscape.memory): per candidate its position, slope, dimension, species, class,
#: radius and a block's deviates; per sub-cell of the cover raster; per cell the stage's own grids
#: beside the cover raster (38 B a cell with it)
CANDIDATE_BYTES = 80
COVER_BYTES_PER_SUBCELL = 1
VEGETATION_BYTES_PER_CELL = 24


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


@dataclass
class Candidates:
    """The candidates that may grow a plant (steps 1–3), one entry each in lattice order, and the
    distinct variants they ask for."""

    x: np.ndarray               # float64, site metres
    y: np.ndarray
    order: np.ndarray           # int64: the candidates by priority, earliest exponential clock first
    yaw_u: np.ndarray           # float64: the yaw deviate in [0, 1)
    weight: np.ndarray | None   # float64 density weight d; None: 1 everywhere
    region: np.ndarray          # int32, planting region
    pick: np.ndarray            # int16, index into the plant species
    variant: np.ndarray         # int32, index into variants
    variants: list              # distinct (species, profile, angle class, variant seed), lexicographic
    on_site: int                # lattice candidates on the site
    dropped_excluded: int       # of those, excluded or of density weight below MIN_DENSITY
    no_species: int             # of the rest, those whose slope allows none of their region's species

    def __len__(self) -> int:
        return int(self.x.size)


#: what :func:`_block_candidates` returns per candidate
_BLOCK_ARRAYS = ("x", "y", "clock", "yaw_u", "weight", "region", "pick", "angle_class", "variant_seed")


def _block_candidates(u, row0, lat_cols, pitch, grid, grids, excluded, density, regions, plant_species,
                      config) -> dict:
    """Steps 1 and 2 for the lattice rows from ``row0`` whose deviates are ``u``: the arrays of
    :data:`_BLOCK_ARRAYS` for the candidates kept (weight None without density), and the counts."""
    cell = grid.cell_size_m
    rows = u.shape[0] // lat_cols
    x = (np.tile(np.arange(lat_cols), rows) + u[:, 0]) * pitch
    y = (np.repeat(np.arange(row0, row0 + rows), lat_cols) + u[:, 1]) * pitch
    # plants stand within the cell centres' hull, where the terrain mesh is
    half = 0.5 * cell
    on_site = (x >= half) & (x <= grid.width_m - half) & (y >= half) & (y <= grid.depth_m - half)
    keep = on_site & ~sample_nearest(excluded, x, y, cell)
    weight = None
    if density is not None:
        weight = np.clip(sample_nearest(density, x, y, cell), 0.0, 1.0)
        keep &= weight >= MIN_DENSITY
    counts = {"on_site": int(np.count_nonzero(on_site)), "kept": int(np.count_nonzero(keep))}
    idx = np.flatnonzero(keep)
    x, y = x[idx], y[idx]
    slope = sample_nearest(grids["slope"], x, y, cell)
    region = sample_nearest(regions.cell_region, x, y, cell)
    pick = np.full(x.size, -1, dtype=np.int64)
    for k, members in enumerate(regions.species):
        where = np.flatnonzero(region == k)
        if members and where.size:
            local = choose_species(u[idx[where], 3], u[idx[where], 4], slope[where],
                                   [plant_species[m] for m in members], regions.rules[k])
            pick[where] = np.where(local >= 0, np.asarray(members)[np.maximum(local, 0)], -1)
    ok = np.flatnonzero(pick >= 0)
    counts["no_species"] = int(x.size - ok.size)
    x, y, slope, region, pick = x[ok], y[ok], slope[ok], region[ok], pick[ok]
    idx = idx[ok]
    clock = -np.log1p(-u[idx, 6])
    if weight is not None:
        weight = weight[idx]
        clock /= weight
    delta_theta = _delta_theta(x, y, pick, slope, grid, grids, plant_species, config)
    return {"x": x, "y": y, "clock": clock, "yaw_u": u[idx, 7], "weight": weight,
            "region": region.astype(np.int32), "pick": pick.astype(np.int16),
            "angle_class": np.round(delta_theta / config.angle_step_deg).astype(np.int64),
            "variant_seed": np.minimum((u[idx, 5] * config.variants).astype(np.int64),
                                       config.variants - 1).astype(np.int8), **counts}


def _delta_theta(x, y, pick, slope, grid, grids, plant_species, config) -> np.ndarray:
    """Δθ = k·(α − α₀) + k_eco·(D − 1.3) of eq. (14) and (8-1) at the candidates (D = 1.3 without a
    dimension grid or where it is not finite)."""
    cell = grid.cell_size_m
    dim = sample_nearest(grids["dimension"], x, y, cell) if "dimension" in grids else np.full(x.size, 1.3)
    dim = np.where(np.isfinite(dim), dim, 1.3)
    alpha0 = np.array([s.ideal_slope_deg for s in plant_species])[pick] if pick.size else np.zeros(0)
    return angle_offset_deg(slope, dim, alpha0, k_slope=config.k_slope, k_eco_deg=config.k_eco_deg)


def variant_keys(species, profile, angle_class, variant_seed, *, variants: int) -> tuple[list, np.ndarray]:
    """The distinct (species, profile, angle class, variant seed) rows in lexicographic order, and each row's index.

    Parameters
    ----------
    species, profile, angle_class, variant_seed : (n,) int arrays
        Per candidate its species index, zone profile, angle class (may be negative) and variant
        seed (in [0, ``variants``)).
    variants : int
        Variant seeds per species and angle class.

    Returns
    -------
    keys : list of (int, int, int, int)
        The distinct rows, in lexicographic order.
    index : (n,) int32 array
        Each row's index into ``keys``.

    Notes
    -----
    The four are read as the digits of one int64 in mixed radix (each from 0 within its range),
    whose numeric order is the rows' lexicographic order, so one sort of n integers finds them
    (rows of a range too wide for an int64 are sorted as rows).
    """
    if not species.size:
        return [], np.zeros(0, dtype=np.int32)
    a_min = int(angle_class.min())
    radix = [int(species.max()) + 1, int(profile.max()) + 1, int(angle_class.max()) - a_min + 1, variants]
    if math.prod(radix) >= 2 ** 63:
        rows = np.stack([species, profile, angle_class, variant_seed], axis=1).astype(np.int64)
        unique, index = np.unique(rows, axis=0, return_inverse=True)
        return [tuple(int(v) for v in row) for row in unique], index.reshape(-1).astype(np.int32)
    key = species.astype(np.int64)
    for digit, base in ((profile, radix[1]), (angle_class - a_min, radix[2]), (variant_seed, radix[3])):
        key *= base
        key += digit
    unique = np.unique(key)
    index = np.searchsorted(unique, key).astype(np.int32)
    del key
    digits = []
    for base in radix[:0:-1]:
        digits.append(unique % base)
        unique = unique // base
    v, a, p, s = digits + [unique]
    return [(int(si), int(pi), int(ai) + a_min, int(vi)) for si, pi, ai, vi in zip(s, p, a, v)], index


def find_candidates(ctx, regions: PlantingRegions, plant_species: list, excluded: np.ndarray,
                    pitch: float) -> Candidates:
    """Steps 1–2 and the variants of step 3: the lattice's candidates that may grow a plant.

    Parameters
    ----------
    ctx : Context
        The run: its grid, seed, ``vegetation`` section and the grids ``slope`` and, if present,
        ``dimension`` and ``plant_density``.
    regions : PlantingRegions
        The planting regions (:func:`fractscape.vegetation.regions.planting_regions`).
    plant_species : list of SpeciesConfig
        The arbor and shrub species.
    excluded : (rows, cols) bool array
        Cells where nothing may grow.
    pitch : float
        Lattice pitch in metres (:func:`candidate_pitch_m`).

    Returns
    -------
    Candidates
        The candidates, in lattice order, with their priority order and their distinct variants.

    Notes
    -----
    The candidates are sorted out :data:`CANDIDATE_BLOCK` lattice cells at a time; their priority
    order is that of exponential clocks of rate d, the density weight (see :func:`place_plants`).
    """
    from ..kernels.placement import N_DEVIATES, candidate_deviates

    grid, config = ctx.grid, ctx.config.vegetation
    lat_cols = max(1, int(math.ceil(grid.width_m / pitch)))
    lat_rows = max(1, int(math.ceil(grid.depth_m / pitch)))
    density = ctx.grids.get("plant_density")
    block_rows = max(1, CANDIDATE_BLOCK // lat_cols)
    u = np.empty((block_rows * lat_cols, N_DEVIATES))        # one block's deviates at a time
    seed = derive_seed(ctx.config.seed, 0x0E6E)
    parts = {name: [] for name in _BLOCK_ARRAYS}
    on_site = kept = no_species = 0
    for row0 in range(0, lat_rows, block_rows):
        rows = min(lat_rows, row0 + block_rows) - row0
        candidate_deviates(row0, rows, lat_cols, seed, u)
        block = _block_candidates(u[:rows * lat_cols], row0, lat_cols,
                                  pitch, grid, ctx.grids, excluded, density, regions, plant_species, config)
        on_site += block["on_site"]
        kept += block["kept"]
        no_species += block["no_species"]
        for name in _BLOCK_ARRAYS:
            parts[name].append(block[name])
    del u, block
    c = {name: None if density is None and name == "weight" else np.concatenate(parts.pop(name))
         for name in _BLOCK_ARRAYS}
    variants, variant = variant_keys(c["pick"], regions.profile_of[c["region"]], c.pop("angle_class"),
                                     c.pop("variant_seed"), variants=config.variants)
    # the density weight orders the candidates by exponential clocks of rate d (see place_plants)
    order = np.argsort(c.pop("clock"), kind="stable")
    return Candidates(order=order, variant=variant, variants=variants, on_site=on_site,
                      dropped_excluded=on_site - kept, no_species=no_species, **c)


def candidate_pitch_m(width_m: float, depth_m: float, r_min_m: float, factor: float) -> float:
    """Lattice pitch of the candidates: ½·(1 − overlap)·r_min, no finer than MAX_CANDIDATES allow on the site.

    Parameters
    ----------
    width_m, depth_m : float
        Size of the site in metres.
    r_min_m : float
        Smallest canopy radius r_min of the species in metres.
    factor : float
        1 − canopy_overlap.

    Returns
    -------
    float
        Pitch in metres, max(0.05, ½ · factor · r_min, √(width · depth / MAX_CANDIDATES)): the
        smallest plants can pack densely, but the site holds at most MAX_CANDIDATES candidates.
    """
    return max(0.05, 0.5 * factor * r_min_m, math.sqrt(width_m * depth_m / MAX_CANDIDATES))


def shrub_share(slope_deg: np.ndarray, flat: float, steep: float, flat_share: float) -> np.ndarray:
    """Share of shrubs among the plants on a slope (III.B.2; linear between the thresholds).

    Parameters
    ----------
    slope_deg : float array
        Slope α in degrees.
    flat, steep : float
        The flat and steep thresholds in degrees (flat_slope_deg, steep_slope_deg).
    flat_share : float
        Share of shrubs on flat ground (flat_shrub_share).

    Returns
    -------
    float64 array of ``slope_deg``'s shape
        flat_share + (1 − flat_share) · clip((α − flat) / (steep − flat), 0, 1); with steep ≤ flat
        the ramp is a step, 1 above ``flat``.
    """
    if steep <= flat:
        ramp = (slope_deg > flat).astype(np.float64)
    else:
        ramp = np.clip((slope_deg - flat) / (steep - flat), 0.0, 1.0)
    return flat_share + (1.0 - flat_share) * ramp


def choose_species(u_cat, u_species, slope_deg, species: list, config) -> np.ndarray:
    """Species index per candidate (−1: nothing may grow there) by the slope rules.

    Parameters
    ----------
    u_cat : (n,) float array
        Uniform deviates in [0, 1): a candidate grows a shrub if ``u_cat`` < :func:`shrub_share`.
    u_species : (n,) float array
        Uniform deviates in [0, 1) that draw the species by weight.
    slope_deg : (n,) float array
        Slope α at the candidates in degrees.
    species : list of SpeciesConfig
        The species to choose from.
    config : VegetationConfig
        Its steep_slope_deg, flat_slope_deg and flat_shrub_share are read.

    Returns
    -------
    (n,) int64 array
        Index into ``species``, or −1 where the pool is empty.

    Notes
    -----
    Above steep_slope_deg only drought-tolerant shrubs; elsewhere a shrub or an arbor by ``u_cat``.
    Within the pool, species of positive weight, each with probability ∝ its weight.
    """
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
    """Why placement stopped below its coverage target, in words.

    Parameters
    ----------
    n_plant_species : int
        Arbor and shrub species listed.
    dropped_excluded : int
        Candidates dropped as excluded or of too small a density weight.
    no_species : int
        Candidates whose slope allows none of their region's species.
    candidates_total : int
        Lattice candidates on the site.

    Returns
    -------
    str
        The reasons, with their shares of the ground, joined by "; ".
    """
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
    """One line per species whose grown crowns leave its canopy_m2 range.

    Parameters
    ----------
    plants : Plants
        The placed plants, their grown variants and species.

    Returns
    -------
    list of str
        One warning per species some of whose variants grown as listed (profile 0) have a canopy
        area outside its canopy_m2 range; variants grown for a zone's profile are not checked.
    """
    out = []
    for name, s in plants.species_info.items():
        # a zone that sets the branching angles (ecological, 30–60°) or the trunk grows crowns the species'
        # own range does not describe: those are reported per variant, not warned about
        areas = [v.canopy_area_m2 for v in plants.variants if v.params.species == name and v.params.profile == 0]
        lo, hi = s.canopy_m2
        outside = [a for a in areas if not lo <= a <= hi]
        if outside:
            out.append(f"vegetation species {name!r}: {len(outside)} of {len(areas)} grown variants have crowns of "
                       f"{min(outside):.1f}–{max(outside):.1f} m², outside its canopy_m2 [{lo:g}, {hi:g}]; "
                       "spacing and coverage use the grown crowns")
    return out


def range_warnings(species) -> list[str]:
    """One line per species parameter outside the recommended range for its kind.

    Parameters
    ----------
    species : iterable of SpeciesConfig
        The arbor and shrub species, library values filled in.

    Returns
    -------
    list of str
        One warning per species and key of PAPER_RANGES whose [low, high] leaves the range of its kind
        (the arbor column for arbors, the shrub column otherwise).

    Notes
    -----
    The ranges are the paper's (II.C), except the shrub trunk and twig lengths, which the paper
    does not give (ours).
    """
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


@dataclass
class Placement:
    """Step 4's result: the accepted candidates and the canopy cover they give."""

    chosen: np.ndarray          # int64, indices of the accepted candidates (ascending)
    cover_share: np.ndarray     # float64 grid: share of each cell under canopy
    covered: int                # sub-cells under canopy
    subcells: int               # sub-cells of the cover raster
    sub: int                    # sub-cells per cell edge
    target: int                 # sub-cells to cover, all regions
    targets: np.ndarray         # int64 per region
    covered_by_region: np.ndarray
    region_cells: np.ndarray    # dry cells per region


def place_plants(ctx, cand: Candidates, canopy_radius_m: list, regions: PlantingRegions, factor: float,
                 r_min: float) -> Placement:
    """Step 4: greedy Poisson-disk acceptance in priority order up to each region's coverage target.

    Parameters
    ----------
    ctx : Context
        The run: its grid, and the grid ``water_mask`` and the layout's buildings if present.
    cand : Candidates
        The candidates (:func:`find_candidates`).
    canopy_radius_m : list of float
        Grown canopy radius r of each variant in metres.
    regions : PlantingRegions
        The planting regions with their coverage targets and caps.
    factor : float
        1 − canopy_overlap: plants i and j stand at least factor · (sᵢ + sⱼ) apart.
    r_min : float
        Smallest canopy radius in metres; the least spacing the neighbour buckets are sized for.

    Returns
    -------
    Placement
        The accepted candidates and the canopy cover they give.

    Notes
    -----
    :func:`fractscape.kernels.placement.accept_plants` accepts in the order of ``cand.order`` with
    each zone's reserved species first (:func:`fractscape.vegetation.regions.reserve_species`), at
    spacing s = r/√d (d the density weight). Targets and caps are shares of each region's dry
    ground (water and buildings do not count) on a cover raster of up to COVER_SUBSAMPLE² sub-cells
    a cell, at most MAX_COVER_SUBCELLS in all.
    """
    from ..kernels.placement import accept_plants

    grid = ctx.grid
    cell = grid.cell_size_m
    radius = np.array(canopy_radius_m)[cand.variant] if canopy_radius_m else np.zeros(0)
    sub = COVER_SUBSAMPLE
    while sub > 1 and grid.rows * grid.columns * sub * sub > MAX_COVER_SUBCELLS:
        sub //= 2
    cover = np.zeros((grid.rows * sub, grid.columns * sub), dtype=np.uint8)
    # targets are shares of each region's ground: water and buildings do not count
    dry = ~(ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5)
    layout = ctx.objects.get("layout")
    if layout is not None:
        dry &= ~layout.buildings
    n_regions = len(regions.coverage)
    region_cells = np.bincount(regions.cell_region[dry], minlength=n_regions)
    # canopy over water and buildings counts towards no region (the last, uncounted one)
    count_region = np.where(dry, regions.cell_region, n_regions).astype(np.int64)
    targets = np.zeros(n_regions + 1, dtype=np.int64)
    caps = np.full(n_regions + 1, -1, dtype=np.int64)
    for k in range(n_regions):
        targets[k] = int(math.ceil(regions.coverage[k] * region_cells[k] * sub * sub))
        if regions.cap[k] is not None:
            caps[k] = int(math.floor(regions.cap[k] * region_cells[k] * sub * sub))
    target = int(targets.sum())
    covered_by_region = np.zeros(targets.size, dtype=np.int64)
    # the density weight d acts twice, so that it holds before and after the ground fills up:
    # exponential clocks of rate d order the candidates (early plants arrive with intensity ∝ d)
    # and spacing grows as 1/√d (a full stand holds ∝ d plants per area)
    order = reserve_species(cand.order, cand.region, cand.pick, regions)
    spacing = radius if cand.weight is None else radius / np.sqrt(cand.weight)
    accepted = np.zeros(len(cand), dtype=np.bool_)
    bucket = max(1e-3, 2.0 * factor * float(spacing.max(initial=r_min)))
    covered = 0
    if target > 0 and len(cand):
        covered = accept_plants(cand.x, cand.y, spacing, radius, order, factor, bucket, grid.width_m, grid.depth_m,
                                cover, cell / sub, cand.region, count_region, sub, targets, caps,
                                covered_by_region, accepted)
    cover_share = cover.reshape(grid.rows, sub, grid.columns, sub).mean(axis=(1, 3))
    return Placement(np.flatnonzero(accepted), cover_share, int(covered), int(cover.size), sub, target,
                     targets[:n_regions], covered_by_region[:n_regions], region_cells)


class VegetationStage:
    """Adds the grid ``vegetation`` (share of each cell under canopy) and ``ctx.objects['plants']``."""

    name = "vegetation"
    channels = {"vegetation": "share of cell under canopy (0–1)"}
    spec = StageSpec(config=("seed", "vegetation", "design"),
                     reads=("height", "slope", "dimension", "exclusion", "plant_density", "water_mask"),
                     writes=("vegetation",), reads_objects=("layout",), writes_objects=("plants", "species"),
                     writes_metrics=("vegetation",), kind="non-local")

    def enabled(self, config) -> bool:
        return config.vegetation.enabled

    def peak_bytes(self, config) -> int:
        """Candidates of the placement lattice and the canopy-cover raster (the grown plants are small)."""
        if not config.vegetation.enabled:
            return 0
        site = config.site
        species = [s for s in resolved_species(config.vegetation) if s.kind in ("arbor", "shrub")]
        if not species:
            return 0
        r_min = min(math.sqrt(s.canopy_m2[0] / math.pi) for s in species)
        pitch = candidate_pitch_m(site.width_m, site.depth_m, r_min, 1.0 - config.vegetation.canopy_overlap)
        candidates = math.ceil(site.width_m / pitch) * math.ceil(site.depth_m / pitch)
        cells = site.rows * site.columns
        subcells = min(cells * COVER_SUBSAMPLE ** 2, max(cells, MAX_COVER_SUBCELLS))
        return candidates * CANDIDATE_BYTES + subcells * COVER_BYTES_PER_SUBCELL + cells * VEGETATION_BYTES_PER_CELL

    def run(self, ctx) -> None:
        from ..site.rasterise import polygon_mask

        config = ctx.config.vegetation
        grid = ctx.grid
        cell = grid.cell_size_m
        species = resolved_species(config)
        plant_species = [s for s in species if s.kind in PLANT_KINDS]
        excluded = ctx.grids.get("exclusion", np.zeros((grid.rows, grid.columns))) > 0.5
        for mask in config.exclude:
            excluded |= polygon_mask(grid, mask.polygon, invert=mask.invert) > 0.5
        regions = planting_regions(ctx.objects.get("layout"), config, plant_species, grid,
                                   tolerance=ctx.config.design.coverage_tolerance)
        excluded |= regions.keep_open

        # 1.–2. candidates on a lattice fine enough for the smallest canopy; species, angle class, variant
        factor = 1.0 - config.canopy_overlap
        r_min = min((math.sqrt(s.canopy_m2[0] / math.pi) for s in plant_species), default=1.0)
        pitch = candidate_pitch_m(grid.width_m, grid.depth_m, r_min, factor)
        cand = find_candidates(ctx, regions, plant_species, excluded, pitch)

        # 3. grow every variant that a candidate may use:
        # one variant per distinct (species, profile, angle class, seed), in lexicographic order
        params = [replace(regions.profiles[p].apply(
                      draw_variant(plant_species[s], variant=v, angle_class=a, delta_theta_deg=a * config.angle_step_deg,
                                   seed=derive_seed(ctx.config.seed, 0x7EE, s, a + 10_000, v)), plant_species[s]),
                          profile=p)
                  for s, p, a, v in cand.variants]
        # every variant is measured, but only those that plants use keep their geometry (grown after step 4)
        derived, measures = derived_and_measured(params, max_symbols=config.max_symbols,
                                                 check_stop=getattr(ctx, "check_stop", None))
        placed = place_plants(ctx, cand, [m.canopy_radius_m for m in measures], regions, factor, r_min)
        ctx.grids["vegetation"] = placed.cover_share

        # keep the plants in a stable order (north-west first) and only the variants they use
        chosen = placed.chosen
        chosen = chosen[np.lexsort((cand.x[chosen], -cand.y[chosen]))]
        used = sorted(set(cand.variant[chosen].tolist()))
        remap = {old: new for new, old in enumerate(used)}
        x_c, y_c, pick_c = cand.x[chosen], cand.y[chosen], cand.pick[chosen]
        # slope and Δθ are looked up again for the chosen few
        slope_c = sample_nearest(ctx.grids["slope"], x_c, y_c, cell)
        placed_variant = np.array([remap[v] for v in cand.variant[chosen]], dtype=np.int64)
        yaw_rad = 2.0 * math.pi * cand.yaw_u[chosen]
        zone = [regions.names[k] for k in cand.region[chosen]]
        counts = {"candidates": len(cand), "on_site": cand.on_site, "dropped_excluded": cand.dropped_excluded,
                  "no_species": cand.no_species}
        del cand                # the candidates go before the geometry of the used variants is grown
        plants = Plants(
            variants=derived.grow(used, measures=measures), variant=placed_variant,
            species=[plant_species[s].name for s in pick_c],
            x=x_c, y=y_c, z=sample_bilinear(ctx.grids["height"], x_c, y_c, cell), yaw_rad=yaw_rad, slope_deg=slope_c,
            delta_theta_deg=_delta_theta(x_c, y_c, pick_c, slope_c, grid, ctx.grids, plant_species, config),
            zone=zone, species_info={s.name: s for s in plant_species})
        del derived
        ctx.warnings.extend(range_warnings(plant_species))
        ctx.warnings.extend(canopy_warnings(plants))
        ctx.objects["plants"] = plants
        ctx.objects["species"] = species
        ctx.metrics["vegetation"] = self._metrics(ctx, plants, species, placed.cover_share, excluded,
                                                  placed.covered, placed.subcells, placed.target,
                                                  counts["candidates"])
        targets, covered_by_region, sub = placed.targets, placed.covered_by_region, placed.sub
        met = (targets <= 0) | (covered_by_region >= targets)
        if placed.target > 0 and not met.all():
            reason = shortfall_reason(len(plant_species), counts["dropped_excluded"], counts["no_species"],
                                      candidates_total=counts["on_site"])
            if len(targets) == 1:
                ctx.warnings.append(f"vegetation.coverage: reached {placed.covered / placed.subcells:.1%} of the "
                                    f"site, below the target {config.coverage:.0%}: " + reason)
            else:
                short = [f"{regions.names[k]} "
                         f"{covered_by_region[k] / max(1, placed.region_cells[k] * sub * sub):.1%} "
                         f"(target {regions.coverage[k]:.0%})" for k in np.flatnonzero(~met)]
                ctx.warnings.append("vegetation coverage below target in " + ", ".join(short) + ": " + reason)

    @staticmethod
    def _metrics(ctx, plants: Plants, species, cover_share, excluded, covered, subcells, target,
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
        }
