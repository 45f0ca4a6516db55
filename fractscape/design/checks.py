"""Design checks stage: every zone's constraints and the element collaborative constraints
(paper Table 1) on the finished design, accessibility and space utilisation (V.C), and the
conventional layout beside them (:mod:`fractscape.design.conventional`).

Each check is a record {constraint, statistic, target, measured, passed, source}; the report lists
them per zone and for the site, and ``fractscape generate --strict`` exits 3 when one fails.
"""

from __future__ import annotations

import numpy as np

from .network import design_layer_bytes
from .presets import terrain_checks, within
from ..stage_spec import StageSpec

__all__ = ["BANK_BAND_M", "BANK_EXCLUDE_M", "BANK_SHARE_MIN", "PAPER_REFERENCE", "water_distance_m", "check",
           "zone_checks", "site_checks", "DesignChecksStage"]

#: plants closer than this to a shoreline stand on its bank
BANK_BAND_M = 2.0
#: zone terrain limits skip water and the ground this close to it (the bank, checked as bank_height)
BANK_EXCLUDE_M = 1.0
#: share of shoreline cells whose bank height must lie in the body's bank range
BANK_SHARE_MIN = 0.9

#: the paper's figures (V.C, Tables 4 and 5), shown beside ours and labelled as the paper's
PAPER_REFERENCE = {
    "source": "paper V.C, Tables 4 and 5 (their projects, their measurements; not reproduced by fractscape)",
    "utilisation_percent": {"A": 75.6, "B": 79.1, "C": 80.2, "average": 78.3},
    "traditional_utilisation_percent": {"A": 62.3, "B": 64.5, "C": 65.8, "average": 64.2},
    "shannon_h": {"A": 2.63, "B": 2.91, "C": 3.07, "average": 2.87},
    "traditional_shannon_h": {"A": 1.85, "B": 2.07, "C": 2.18, "average": 2.03},
}


def water_distance_m(ctx) -> np.ndarray:
    """Distance of every cell to the nearest water cell in metres (inf without water), computed once a run.

    Parameters
    ----------
    ctx : Context
        The run's context (or a stage's view of it): its ``grid``, the ``water_mask`` grid
        (water where > 0.5; no grid: no water) and its cache of derived values.

    Returns
    -------
    (rows, cols) float64 array
        Euclidean distance in metres from each cell centre to the nearest water cell centre
        (``scipy.ndimage.distance_transform_edt`` × ``cell_size_m``), 0 on water; ``np.inf``
        everywhere when there is no water.

    Notes
    -----
    Kept in ``ctx.derived("water_distance_m", ...)``, so later calls of the run return the same array.
    """
    def make():
        from scipy.ndimage import distance_transform_edt

        water = ctx.grids.get("water_mask", np.zeros(ctx.grid.shape)) > 0.5
        return distance_transform_edt(~water) * ctx.grid.cell_size_m if water.any() else np.full(ctx.grid.shape, np.inf)
    return ctx.derived("water_distance_m", make)


def check(constraint: str, statistic: str, target: str, measured, passed: bool, source: str | None) -> dict:
    """One check record, as the report lists it.

    Parameters
    ----------
    constraint : str
        The constraint's key (e.g. ``"coverage"``, ``"bank_height[pond]"``).
    statistic : str
        What is measured, in words.
    target : str
        The target, in words (e.g. ``"≤ 8°"``).
    measured
        The measured value (a number, a list, or None where there is nothing to measure).
    passed : bool
        Whether the constraint holds.
    source : str or None
        Where the target comes from; None or empty: ``"fractscape"``.

    Returns
    -------
    dict
        ``{constraint, statistic, target, measured, passed, source}``, ``passed`` as a bool.
    """
    return {"constraint": constraint, "statistic": statistic, "target": target, "measured": measured,
            "passed": bool(passed), "source": source or "fractscape"}


def zone_checks(ctx, zone, inside: np.ndarray, use: dict) -> list[dict]:
    """Every constraint of one zone on the finished design.

    Parameters
    ----------
    ctx : Context
        The run's context: its ``grid``, ``config`` (``design``, ``vegetation``), the grids
        ``height``, ``slope``, ``vegetation`` (canopy share) and ``water_mask``, and the objects
        ``layout``, ``plants`` and ``water``.
    zone : ResolvedZone
        The zone, its limits and their sources.
    inside : (rows, cols) bool array
        The zone's cells.
    use : dict or None
        The zone's entry of :func:`fractscape.analysis.utilisation.utilisation` (its
        ``path_coverage``); None when there are no paths (no path-coverage check).

    Returns
    -------
    list of dict
        Check records (:func:`check`): the terrain limits (:func:`fractscape.design.presets.terrain_checks`
        on the zone's ground, without buildings, water and the cells within ``BANK_EXCLUDE_M`` of
        it), ``coverage`` (with vegetation enabled, within ``design.coverage_tolerance``) and
        ``coverage_max`` (the union of canopies over the zone's dry ground, eq. (10)), the arbor
        and shrub species counts (when plants are placed), ``theta_range_deg`` (the branching angles
        θ₀ + Δθ ± δ of eq. (8), (14) of the zone's plants), ``open_space_m2`` (largest contiguous
        open space), ``no_water``, ``dynamic_water`` (distance to the nearest dynamic water body
        ≤ ``design.water_reach_m``), each where the zone sets it, and ``path_coverage``
        (≥ ``design.path_coverage_min``, paper V.C) where ``use`` is given. A zone with no dry
        ground outside buildings gets the one failing check ``open_ground`` instead.
    """
    from ..analysis.utilisation import qualifying_open_space

    grid = ctx.grid
    cell_area = grid.cell_size_m ** 2
    layout = ctx.objects["layout"]
    design = ctx.config.design
    canopy = ctx.grids.get("vegetation", np.zeros(grid.shape))
    water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
    # the banks are the water's own constraint (bank_height), not the zone's ground
    ground = inside & ~layout.buildings & (water_distance_m(ctx) > BANK_EXCLUDE_M)
    if not (inside & ~layout.buildings & ~water).any():
        return [check("open_ground", "dry ground of the zone not under a building", "> 0 m²", 0.0, False,
                      "a zone is activity ground: one under a building or water holds nothing to check")]
    out = list(terrain_checks(zone, ctx.grids["height"], ctx.grids["slope"], ground))
    plants = ctx.objects.get("plants")
    dry_zone = inside & ~water & ~layout.buildings
    coverage = float(canopy[dry_zone].mean()) if dry_zone.any() else 0.0   # a share of the zone's ground
    if zone.coverage is not None and ctx.config.vegetation.enabled:
        tol = design.coverage_tolerance
        out.append(check("coverage", "union of canopies over the zone (eq. (10))",
                         f"{zone.coverage:.0%} ± {tol:.0%}", coverage, abs(coverage - zone.coverage) <= tol + 1e-9,
                         zone.sources["coverage"]))
    if zone.coverage_max is not None:
        out.append(check("coverage_max", "union of canopies over the zone (eq. (10))", f"≤ {zone.coverage_max:.0%}",
                         coverage, within(coverage, None, zone.coverage_max), zone.sources["coverage_max"]))
    planted = plants is not None and ctx.config.vegetation.enabled
    in_zone = [i for i, name in enumerate(plants.zone) if name == zone.name] if planted else []
    for kind, key in (("arbor", "arbor_species"), ("shrub", "shrub_species")):
        wanted = zone.values.get(key)
        if wanted is None or not planted:        # nothing planted: not applicable (like coverage)
            continue
        present = sorted({plants.species[i] for i in in_zone if plants.species_info[plants.species[i]].kind == kind})
        out.append(check(key, f"{kind} species planted in the zone ({', '.join(present) or 'none'})",
                         f"{wanted[0]:g}–{wanted[1]:g}", len(present), within(len(present), *wanted),
                         zone.sources[key]))
    if zone.theta_range_deg is not None and in_zone:
        lo_hi = [(v.params.theta0_deg + v.params.delta_theta_deg - v.params.delta_deg,
                  v.params.theta0_deg + v.params.delta_theta_deg + v.params.delta_deg)
                 for v in (plants.variants[plants.variant[i]] for i in in_zone)]
        low, high = min(a for a, _ in lo_hi), max(b for _, b in lo_hi)
        r_lo, r_hi = zone.theta_range_deg
        out.append(check("theta_range_deg", "branching angles θ₀ + Δθ ± δ of eq. (8), (14) of the zone's plants",
                         f"within {r_lo:g}–{r_hi:g}°", [round(low, 3), round(high, 3)],
                         low >= r_lo - 1e-6 and high <= r_hi + 1e-6, zone.sources["theta_range_deg"]))
    if zone.open_space_m2:
        dry = ~water & ~layout.buildings
        _, largest = qualifying_open_space(zone, inside, ctx.grids["slope"], canopy, dry, cell_area)
        out.append(check("open_space_m2", "largest contiguous open space (dry, no canopy or building, slope within "
                         "the limit)", f"≥ {zone.open_space_m2:g} m²", largest, largest >= zone.open_space_m2,
                         zone.sources["open_space_m2"]))
    if not zone.allow_water:
        wet = float((water & inside).sum() * cell_area)
        out.append(check("no_water", "water area in the zone (element collaborative constraint)", "0 m² (not declared)",
                         wet, wet == 0.0, zone.sources["allow_water"]))
    if zone.dynamic_water:
        from scipy.ndimage import distance_transform_edt

        dynamic = np.zeros(grid.shape, dtype=bool)
        for b in ctx.objects.get("water", {}).get("bodies", []):
            if b["config"].kind == "dynamic":
                dynamic |= b["mask"]
        distance = float(distance_transform_edt(~dynamic)[inside].min() * grid.cell_size_m) if dynamic.any() \
            else None                                                # no dynamic water body at all
        out.append(check("dynamic_water", "distance from the zone to the nearest dynamic water body"
                         + ("" if dynamic.any() else " (the project has none)"),
                         f"≤ {design.water_reach_m:g} m", distance,
                         distance is not None and distance <= design.water_reach_m, zone.sources["dynamic_water"]))
    if use is not None:
        out.append(check("path_coverage", f"share of the zone within {design.reach_m:g} m walk of a path",
                         f"≥ {design.path_coverage_min:.0%}", use["path_coverage"],
                         use["path_coverage"] >= design.path_coverage_min, "paper V.C: path coverage ≥ 90 %"))
    return out


def site_checks(ctx) -> tuple[list[dict], list[dict]]:
    """The element collaborative constraints between terrain, vegetation and water (paper Table 1).

    Parameters
    ----------
    ctx : Context
        The run's context: its ``grid``, ``config.vegetation``, the grids ``water_mask`` and
        ``path``, the objects ``plants`` and ``layout``, and the ``water`` and ``paths`` metrics.

    Returns
    -------
    constraints : list of dict
        Check records (:func:`check`): ``bank_planting`` (plants within ``BANK_BAND_M`` of a shore
        on slopes above ``vegetation.steep_slope_deg`` that are not drought-tolerant shrubs: none,
        paper III.B.2), ``bank_height[name]`` of water bodies whose bank touches another body
        (≥ ``BANK_SHARE_MIN`` of shoreline cells within the bank range, paper III.B.2: banks
        0.3–0.8 m) and ``zones_reached`` (no zone unreachable, paper V.C), where they apply.
    invariants : list of dict
        Check records of what holds by construction: no plants on water, on buildings or hard
        areas, on paths, and ``bank_height[name]`` of the other water bodies.

    Notes
    -----
    An invariant holds by construction: water, buildings, hard areas and paths are in the
    ``exclusion`` grid before placement, so no plant can stand on them; a bank is clipped into its
    range when its body is carved, so it stays there unless another body's carving reaches it.
    They are still measured, so a broken invariant (a bug) fails the design loudly, but they are
    not design constraints a project can miss.
    """
    from ..site.rasterise import sample_nearest

    grid = ctx.grid
    cell = grid.cell_size_m
    out, invariants = [], []
    plants = ctx.objects.get("plants")
    water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
    layout = ctx.objects["layout"]
    if plants is not None and len(plants):
        def on(mask):
            return int(sample_nearest(mask, plants.x, plants.y, cell).sum())

        excluded_first = "excluded before placement (the exclusion grid)"
        invariants.append(check("no_plants_on_water", "plants standing on water", "0", on(water), on(water) == 0,
                                excluded_first))
        hard = layout.buildings | layout.hard
        invariants.append(check("no_plants_on_buildings", "plants on building footprints or hard areas", "0",
                                on(hard), on(hard) == 0, f"issue: hard areas get no planting; {excluded_first}"))
        if "path" in ctx.grids:
            path = ctx.grids["path"] > 0.5
            invariants.append(check("no_plants_on_paths", "plants standing on paths", "0", on(path), on(path) == 0,
                                    excluded_first))
        if water.any():
            near = water_distance_m(ctx) <= BANK_BAND_M
            veg = ctx.config.vegetation
            bank = sample_nearest(near, plants.x, plants.y, cell) & (plants.slope_deg > veg.steep_slope_deg)
            wrong = int(sum(1 for i in np.flatnonzero(bank)
                            if not (plants.species_info[plants.species[i]].kind == "shrub"
                                    and plants.species_info[plants.species[i]].drought_tolerant)))
            out.append(check("bank_planting", f"plants within {BANK_BAND_M:g} m of a shore on slopes above "
                             f"{veg.steep_slope_deg:g}° that are not drought-tolerant shrubs", "0", wrong, wrong == 0,
                             "paper III.B.2 (slopes > 25°: drought-tolerant shrubs)"))
    for record in ctx.metrics.get("water", {}).get("bodies", []):
        share = record["bank"]["share_within"]
        lo, hi = record["bank"]["range_m"]
        touches = record["bank"]["touches_other_body"]
        bank = check(f"bank_height[{record['name']}]", f"share of shoreline cells whose bank is {lo:g}–{hi:g} m",
                     f"≥ {BANK_SHARE_MIN:.0%}", share, share >= BANK_SHARE_MIN,
                     "paper III.B.2: banks 0.3–0.8 m" + ("" if touches else
                                                         "; clipped into the range when the body is carved"))
        (out if touches else invariants).append(bank)
    paths = ctx.metrics.get("paths")
    if paths is not None:
        out.append(check("zones_reached", "zones no walkable route reaches", "none", paths["unreachable"],
                         not paths["unreachable"], "paper V.C: accessibility"))
    return out, invariants


class DesignChecksStage:
    """Adds the ``design`` metrics: constraints per zone and for the site, utilisation, the conventional layout."""

    name = "design checks"
    channels: dict = {}
    spec = StageSpec(config=("design", "vegetation", "entrances", "paths"),
                     reads=("height", "slope", "vegetation", "water_mask", "path"),
                     reads_objects=("layout", "paths", "plants", "water"), reads_metrics=("paths", "vegetation", "water"),
                     writes_metrics=("design",), kind="global")

    def enabled(self, config) -> bool:
        return bool(config.zones)

    def peak_bytes(self, config) -> int:
        return design_layer_bytes(config)

    def run(self, ctx) -> None:
        from ..analysis.utilisation import utilisation

        grid = ctx.grid
        layout = ctx.objects["layout"]
        water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
        paths = ctx.objects.get("paths")
        reach = paths["reach_m"] if paths is not None else np.full(grid.shape, np.inf)
        use = utilisation(layout, slope=ctx.grids["slope"], canopy=ctx.grids.get("vegetation", np.zeros(grid.shape)),
                          water=water, reach=reach, cell_area=grid.cell_size_m ** 2)
        zones = []
        for z, inside, u in zip(layout.zones, layout.inside, use["zones"]):
            checks = zone_checks(ctx, z, inside, u if paths is not None else None)
            zones.append({"zone": z.name, "function": z.function, "group": z.group,
                          "passed": all(c["passed"] for c in checks), "checks": checks})
        site, invariants = site_checks(ctx)
        if paths is not None and use["path_coverage"] is not None:
            d = ctx.config.design
            site.append(check("path_coverage", f"share of all zones' area within {d.reach_m:g} m walk of a path",
                              f"≥ {d.path_coverage_min:.0%}", use["path_coverage"],
                              use["path_coverage"] >= d.path_coverage_min, "paper V.C: path coverage ≥ 90 %"))
        failed = [f"{z['zone']}: {c['constraint']}" for z in zones for c in z["checks"] if not c["passed"]]
        failed += [f"site: {c['constraint']}" for c in site if not c["passed"]]
        failed += [f"invariant: {c['constraint']}" for c in invariants if not c["passed"]]
        plants = ctx.metrics.get("vegetation", {})
        design = {"passed": not failed, "failed": failed, "zones": zones, "site": site, "invariants": invariants,
                  "utilisation": use,
                  "diversity": plants.get("diversity"), "coverage": plants.get("coverage", {}).get("union")}
        if ctx.config.design.baseline:
            from .conventional import conventional_layout

            base = conventional_layout(ctx)
            design["conventional"] = base
            design["comparison"] = {
                "utilisation": {"design": use["utilisation"], "conventional": base["utilisation"]},
                "path_coverage": {"design": use["path_coverage"], "conventional": base["path_coverage"]},
                "coverage": {"design": design["coverage"], "conventional": base["coverage"]},
            }
            # the conventional layout plants one species in rows, so its Shannon index is 0 by
            # construction: reported there with that note, not compared as if it were measured
        design["paper_reference"] = PAPER_REFERENCE
        ctx.metrics["design"] = design
