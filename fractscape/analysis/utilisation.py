"""Effective activity area and space utilisation (paper V.C, Table 4).

The paper defines the effective activity area as the area that meets both its zone's functional
requirement ("flatness for leisure, slope for vegetation") and accessibility (path coverage ≥ 90 %),
and the space utilisation rate as its share of the landscape. fractscape makes both cell-wise:

* a cell *meets its function* when, in a zone of function
  - leisure: its slope (eq. (6)) lies within the zone's slope limits and it is dry ground;
  - social: it belongs to an open space (dry, no building, less than half under canopy, slope within
    the zone's limit) of at least the zone's open_space_m2 (the largest one when none is that big
    is not counted: the paper asks for a concentrated space);
  - ecological: it is ground that can be planted (dry, no building or hard area): the slope
    rules of III.B.2 put drought-tolerant shrubs even on the steepest ground;
* a cell is *accessible* when it lies within ``design.reach_m`` walking distance of a path
  (:func:`fractscape.design.routing.reach_distance`);
* utilisation = effective area / landscape area, the landscape area being the site less its
  building footprints; per zone, effective area / the zone's dry area (water is not activity
  ground; path coverage uses the same dry area).
"""

from __future__ import annotations

import numpy as np

__all__ = ["qualifying_open_space", "meets_function", "utilisation"]


def qualifying_open_space(zone, inside, slope, canopy, dry, cell_area: float) -> tuple[np.ndarray, float]:
    """Cells of the open spaces at least open_space_m2 big, and the largest open space's area in m²."""
    from scipy.ndimage import label

    open_cells = inside & dry & (canopy < 0.5)
    if zone.slope_max_deg is not None:
        open_cells &= slope <= zone.slope_max_deg
    labels, n = label(open_cells)
    if n == 0:
        return np.zeros_like(inside), 0.0
    sizes = np.bincount(labels.ravel()) * cell_area
    sizes[0] = 0.0
    need = zone.open_space_m2 or 0.0
    keep = np.flatnonzero(sizes >= max(need, 1e-12))
    return np.isin(labels, keep) & open_cells, float(sizes.max())


def meets_function(zone, inside, slope, canopy, dry, plantable, cell_area: float) -> np.ndarray:
    """Cells of the zone that meet its functional requirement (module docstring)."""
    if zone.function == "ecological":
        return inside & plantable
    if zone.function == "social":
        cells, _ = qualifying_open_space(zone, inside, slope, canopy, dry, cell_area)
        return cells
    ok = inside & dry
    if zone.slope_max_deg is not None:
        ok &= slope <= zone.slope_max_deg + 1e-9
    if zone.slope_min_deg is not None:
        ok &= slope >= zone.slope_min_deg - 1e-9
    return ok


def utilisation(layout, *, slope, canopy, water, reach, cell_area: float) -> dict:
    """Effective area, path coverage and utilisation, per zone and overall (module docstring)."""
    dry = ~water & ~layout.buildings
    plantable = dry & ~layout.hard
    accessible = np.isfinite(reach) & ~layout.buildings & ~water
    zones = []
    effective_total = 0.0
    zone_area_total = 0.0
    accessible_total = 0.0
    for z, inside in zip(layout.zones, layout.inside):
        usable = inside & ~layout.buildings & ~water
        area = float(usable.sum() * cell_area)
        meets = meets_function(z, usable, slope, canopy, dry, plantable, cell_area)
        effective = meets & accessible
        reached = usable & accessible
        zones.append({"zone": z.name, "area_m2": area, "meets_function_m2": float(meets.sum() * cell_area),
                      "accessible_m2": float(reached.sum() * cell_area),
                      "effective_m2": float(effective.sum() * cell_area),
                      "path_coverage": float(reached.sum() / max(1, usable.sum())),
                      "utilisation": float(effective.sum() / max(1, usable.sum()))})
        effective_total += float(effective.sum() * cell_area)
        zone_area_total += area
        accessible_total += float(reached.sum() * cell_area)
    landscape = float((~layout.buildings).sum() * cell_area)
    return {"zones": zones, "effective_m2": effective_total, "landscape_area_m2": landscape,
            "activity_area_m2": zone_area_total,
            "path_coverage": accessible_total / zone_area_total if zone_area_total else None,
            "utilisation": effective_total / landscape if landscape else None,
            "definition": "effective = meets its zone's function and lies within reach_m walking distance of a path; "
                          "utilisation = effective area / (site area − building footprints) (docs/design-layer.md)"}
