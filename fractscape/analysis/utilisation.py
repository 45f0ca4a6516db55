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
    """Cells of the open spaces at least open_space_m2 big, and the largest open space's area in m².

    Parameters
    ----------
    zone : ResolvedZone
        The zone; its ``slope_max_deg`` and ``open_space_m2`` are read (None: no limit).
    inside : (rows, cols) bool array
        The zone's cells.
    slope : (rows, cols) float array
        Slope of each cell in degrees.
    canopy : (rows, cols) float array
        Share of each cell under canopy, 0–1.
    dry : (rows, cols) bool array
        Cells with neither water nor a building.
    cell_area : float
        Area of one cell in m².

    Returns
    -------
    cells : (rows, cols) bool array
        The cells of every open space of at least ``open_space_m2`` (every open space when
        that is unset).
    largest_m2 : float
        Area of the largest open space in m², 0 when there is none.

    Notes
    -----
    An open cell is inside the zone, dry, less than half under canopy and, where the zone
    has ``slope_max_deg``, no steeper than that; an open space is a 4-connected group of
    open cells (``scipy.ndimage.label``).
    """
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
    """Cells of the zone that meet its functional requirement (module docstring).

    Parameters
    ----------
    zone : ResolvedZone
        The zone; its ``function`` and slope limits (``slope_min_deg``, ``slope_max_deg``;
        None: no limit) and ``open_space_m2`` are read.
    inside : (rows, cols) bool array
        The zone's cells.
    slope : (rows, cols) float array
        Slope of each cell in degrees.
    canopy : (rows, cols) float array
        Share of each cell under canopy, 0–1.
    dry : (rows, cols) bool array
        Cells with neither water nor a building.
    plantable : (rows, cols) bool array
        Cells that can be planted (dry, no building or hard area).
    cell_area : float
        Area of one cell in m².

    Returns
    -------
    (rows, cols) bool array
        The cells that meet the function: ecological, ``inside & plantable``; social, the cells
        of :func:`qualifying_open_space`; any other function (leisure), dry cells inside whose
        slope lies within the zone's limits (with a 1e-9° tolerance).
    """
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
    """Effective area, path coverage and utilisation, per zone and overall (module docstring).

    Parameters
    ----------
    layout : SiteLayout
        The site plan on the grid: its ``zones``, their ``inside`` masks, and the
        ``buildings`` and ``hard`` masks are read.
    slope : (rows, cols) float array
        Slope of each cell in degrees.
    canopy : (rows, cols) float array
        Share of each cell under canopy, 0–1.
    water : (rows, cols) bool array
        Water cells.
    reach : (rows, cols) float array
        Walking distance in metres to the nearest path, ``np.inf`` beyond ``design.reach_m``
        (:func:`fractscape.design.routing.reach_distance`); a finite value is accessible.
    cell_area : float
        Area of one cell in m².

    Returns
    -------
    dict
        ``zones``: per zone, a dict of ``zone`` (name), ``area_m2`` (its dry area),
        ``meets_function_m2``, ``accessible_m2``, ``effective_m2`` (m²) and the shares
        ``path_coverage`` and ``utilisation`` of its dry area (0 for a zone with none).
        Overall: ``effective_m2``, ``landscape_area_m2`` (site less building footprints),
        ``activity_area_m2`` (the zones' dry area), ``path_coverage`` and ``utilisation``
        (None where their denominator is 0), and ``definition``, the rule in words.

    Notes
    -----
    Paper V.C, Table 4: effective cells meet their zone's function (:func:`meets_function`)
    and are accessible; utilisation = effective area / (site area − building footprints),
    path coverage = accessible zone area / zone area, both over dry ground.
    """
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
