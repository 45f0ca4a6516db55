"""The planting schedule (planting_schedule.csv): what the nursery supplies, zone by zone."""

from __future__ import annotations

import numpy as np

__all__ = ["SCHEDULE_COLUMNS", "planting_schedule"]

SCHEDULE_COLUMNS = ["zone", "species", "botanical_name", "kind", "count", "area_m2", "mean_height_m",
                    "mean_canopy_m2", "drought_tolerant"]


def planting_schedule(plants, species: list, areas_m2: dict) -> list[dict]:
    """The nursery list: count per species per zone (arbors, shrubs), area per lawn and ground cover.

    Parameters
    ----------
    plants : fractscape.vegetation.stage.Plants
        The placed plants.
    species : list of SpeciesConfig
        The project's species, library values filled in, in the order the schedule lists them.
    areas_m2 : dict
        Area per lawn and ground-cover species (the vegetation metrics' ``areas_m2``).

    Returns
    -------
    list of dict
        One row per (zone, species) planted and per area species, keys :data:`SCHEDULE_COLUMNS`.
    """
    rows = []
    for zone in sorted(set(plants.zone)) or ["site"]:
        for s in species:
            if s.kind in ("lawn", "groundcover"):
                continue
            pick = [i for i in range(len(plants)) if plants.species[i] == s.name and plants.zone[i] == zone]
            if not pick:
                continue
            grown = [plants.variants[plants.variant[i]] for i in pick]
            rows.append({"zone": zone, "species": s.name, "botanical_name": s.botanical_name, "kind": s.kind,
                         "count": len(pick), "mean_height_m": round(float(np.mean([g.height_m for g in grown])), 2),
                         "mean_canopy_m2": round(float(np.mean([g.canopy_area_m2 for g in grown])), 2),
                         "drought_tolerant": bool(s.drought_tolerant)})
    for s in species:
        if s.kind in ("lawn", "groundcover"):
            rows.append({"zone": "site", "species": s.name, "botanical_name": s.botanical_name, "kind": s.kind,
                         "area_m2": round(areas_m2.get(s.name, 0.0), 1),
                         "drought_tolerant": bool(s.drought_tolerant)})
    return rows
