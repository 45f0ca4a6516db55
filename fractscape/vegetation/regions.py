"""Planting regions: the ground outside every zone and each zone, with its coverage target, its
species and how it changes the plants grown in it (paper IV.A; docs/design-layer.md)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

__all__ = ["SOCIAL_EDGE_M", "PlantingRegions", "Profile", "planting_regions", "reserve_species", "zone_species"]


#: social zones keep their interior open: plants stand within this distance of the zone's edge
SOCIAL_EDGE_M = 4.0


@dataclass(frozen=True)
class Profile:
    """How a zone changes the plants grown in it (paper IV.A; docs/design-layer.md): the ecological zones'
    branching-angle range, the children's perturbation factor, the elderly's growth length."""

    theta_range_deg: tuple | None = None
    perturbation: float | None = None
    growth_length: float | None = None

    def apply(self, params, species):
        """The variant's parameters adjusted: δ = δ_low + p·(δ_high − δ_low); θ₀ drawn inside the range that
        keeps every angle θ₀ + Δθ ± δ of eq. (8) within theta_range_deg; an arbor's trunk × growth_length
        (the elderly's "tall arbors")."""
        delta = params.delta_deg
        if self.perturbation is not None:
            lo, hi = species.delta_deg
            delta = lo + self.perturbation * (hi - lo)
        theta0 = params.theta0_deg
        if self.theta_range_deg is not None:
            r_lo, r_hi = self.theta_range_deg
            delta = min(delta, 0.5 * (r_hi - r_lo))
            lo_t, hi_t = r_lo + delta - params.delta_theta_deg, r_hi - delta - params.delta_theta_deg
            s_lo, s_hi = species.theta0_deg
            a, b = max(s_lo, lo_t), min(s_hi, hi_t)
            if a <= b:
                u = (theta0 - s_lo) / (s_hi - s_lo) if s_hi > s_lo else 0.5
                theta0 = a + u * (b - a)
            else:            # the species' own range misses the allowed one: the nearest allowed angle
                theta0 = float(np.clip(0.5 * (s_lo + s_hi), lo_t, hi_t)) if lo_t <= hi_t else 0.5 * (lo_t + hi_t)
        trunk = self.growth_length if self.growth_length is not None and species.kind == "arbor" else 1.0
        return replace(params, delta_deg=delta, theta0_deg=theta0, trunk_factor=trunk)


@dataclass
class PlantingRegions:
    """Region 0 is the ground outside every zone (vegetation.coverage, every species); region i + 1 is
    zone i with its coverage target, its species and its profile."""

    names: list
    coverage: list
    cap: list                   # most coverage per region (the zone's coverage_max, or its target + tolerance)
    species: list               # indices into the plant species, per region
    reserve: list               # per region: the species that must each get the first chance (count ranges)
    cell_region: np.ndarray     # int grid
    rules: list                 # per region: the slope rules (vegetation config, the zone's flat_shrub_share)
    profiles: list              # Profile; 0 is the plain one
    profile_of: np.ndarray      # region -> profile index
    keep_open: np.ndarray       # bool grid: the social zones' open interiors


def zone_species(zone, plant_species) -> list[int]:
    """The species a zone plants: for a count range, the top-weighted ones of each kind up to its high end.

    Parameters
    ----------
    zone : ResolvedZone
        The zone; its ``arbor_species`` and ``shrub_species`` values are (low, high) count ranges or None.
    plant_species : list of SpeciesConfig
        The arbor and shrub species.

    Returns
    -------
    list of int
        Sorted indices into ``plant_species``: every arbor and shrub of positive weight, or, for a kind
        with a count range, its ``int(high)`` heaviest species of positive weight (ties: the first listed).
    """
    out = []
    for kind, key in (("arbor", "arbor_species"), ("shrub", "shrub_species")):
        members = [i for i, s in enumerate(plant_species) if s.kind == kind and s.weight > 0]
        wanted = zone.values.get(key)
        if wanted is not None:
            members = sorted(sorted(members, key=lambda i: -plant_species[i].weight)[:int(wanted[1])])
        out += members
    return sorted(out)


def planting_regions(layout, config, plant_species, grid, tolerance: float = 0.05) -> PlantingRegions:
    """The planting regions: region 0 the ground outside every zone, region i + 1 zone i.

    Parameters
    ----------
    layout : SiteLayout or None
        The site plan on the grid; None: one region, the whole site.
    config : VegetationConfig
        The coverage target and slope rules of region 0, and the rules a zone does not override.
    plant_species : list of SpeciesConfig
        The arbor and shrub species.
    grid : SiteGrid
        The site frame.
    tolerance : float, optional
        A zone's coverage cap is min(its coverage_max or 1, its target + ``tolerance``).

    Returns
    -------
    PlantingRegions
        Per region its name ("site" for region 0), coverage target (the zone's, else
        ``config.coverage``), cap (None for region 0), species (all for region 0, else
        :func:`zone_species`), reserved species (a zone's species when it sets arbor_species or
        shrub_species), slope rules (``config``, with the zone's flat_shrub_share if it sets one) and
        profile (distinct :class:`Profile` of the zone's theta_range_deg, perturbation and
        growth_length; 0 the plain one); ``cell_region`` ((rows, cols) int64 array, the layout's zone
        id) and ``keep_open`` ((rows, cols) bool array: in zones with open_space_m2, the cells more
        than SOCIAL_EDGE_M inside the zone's edge).
    """
    from scipy.ndimage import distance_transform_edt

    names, coverage, species = ["site"], [config.coverage], [list(range(len(plant_species)))]
    cap, reserve = [None], [[]]
    rules = [config]
    profiles, profile_of = [Profile()], [0]
    keep_open = np.zeros(grid.shape, dtype=bool)
    if layout is None:
        return PlantingRegions(names, coverage, cap, species, reserve, np.zeros(grid.shape, dtype=np.int64), rules,
                               profiles, np.zeros(1, dtype=np.int64), keep_open)
    for z, inside in zip(layout.zones, layout.inside):
        names.append(z.name)
        target = z.coverage if z.coverage is not None else config.coverage
        coverage.append(target)
        cap.append(min(z.coverage_max if z.coverage_max is not None else 1.0, target + tolerance))
        species.append(zone_species(z, plant_species))
        reserve.append(species[-1] if (z.arbor_species is not None or z.shrub_species is not None) else [])
        rules.append(config if z.flat_shrub_share is None else replace(config, flat_shrub_share=z.flat_shrub_share))
        profile = Profile(theta_range_deg=z.theta_range_deg, perturbation=z.perturbation,
                          growth_length=z.growth_length)
        if profile not in profiles:
            profiles.append(profile)
        profile_of.append(profiles.index(profile))
        if z.open_space_m2:
            keep_open |= inside & (distance_transform_edt(inside) * grid.cell_size_m > SOCIAL_EDGE_M)
    return PlantingRegions(names, coverage, cap, species, reserve, layout.zone_id.astype(np.int64), rules, profiles,
                           np.array(profile_of, dtype=np.int64), keep_open)


def reserve_species(order: np.ndarray, region: np.ndarray, pick: np.ndarray, regions: PlantingRegions) -> np.ndarray:
    """The acceptance order with the first candidate of each reserved species moved to the front.

    Parameters
    ----------
    order : (n,) int array
        Candidate indices in acceptance order.
    region : (candidates,) int array
        Planting region of each candidate.
    pick : (candidates,) int array
        Species of each candidate (index into the plant species).
    regions : PlantingRegions
        Its ``reserve`` lists the species each region reserves.

    Returns
    -------
    (n,) array of ``order``'s dtype
        ``order`` with, for each zone that asks for a number of species, the first candidate of each
        of its species moved to the front (in their order in ``order``), the rest following in their
        order, so a small zone does not miss a species by chance; ``order`` itself when none moves.
    """
    if not any(regions.reserve) or order.size == 0:
        return order
    positions = set()           # in ``order``, of each reserved (zone, species)'s first candidate
    pick_in_order, region_in_order = pick[order], region[order]
    for k, members in enumerate(regions.reserve):
        in_zone = region_in_order == k
        for s in members:
            match = in_zone & (pick_in_order == s)
            if match.any():
                positions.add(int(np.argmax(match)))
    if not positions:
        return order
    cut = sorted(positions)
    out = np.empty_like(order)
    out[:len(cut)] = order[cut]
    # the rest keep their order: the runs of ``order`` between the moved positions, copied in turn
    at = len(cut)
    for a, b in zip([-1] + cut, cut + [order.size]):
        out[at:at + b - a - 1] = order[a + 1:b]
        at += b - a - 1
    return out
