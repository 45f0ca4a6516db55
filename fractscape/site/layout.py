"""The site layout: the site plan's zones, buildings and hard areas rasterised on the grid.

Zones resolve their limits from the presets (:func:`fractscape.design.presets.resolve_zone`);
each is rasterised by cell centre (even-odd rule, :func:`fractscape.site.rasterise.polygon_mask`),
with a blend weight that fades over ``design.blend_m`` outside it, which the terrain (a zone's own
N_max) and the zones' shaping use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.presets import resolve_zone
from .rasterise import polygon_mask

__all__ = ["SiteLayout", "excluded", "site_layout"]


@dataclass
class SiteLayout:
    """The site plan on the grid."""

    zones: list                 # ResolvedZone
    inside: list                # bool grid per zone (cell centre inside its polygon)
    weight: list | None         # float grid per zone: 1 inside, fading over the blend band, 0 in other zones;
                                # None once the zones stage (its last user) has shaped the terrain
    zone_id: np.ndarray         # unsigned int grid, the narrowest for the zone count: 0 outside every zone, i + 1 in zone i
    buildings: np.ndarray       # bool: building footprints
    hard: np.ndarray            # bool: hard areas (paving)
    no_water: np.ndarray        # bool: where water may not be placed (zones that do not allow it, buildings)

    def mask_of(self, name: str) -> np.ndarray:
        return self.inside[[z.name for z in self.zones].index(name)]


def excluded(kept: np.ndarray | None, mask: np.ndarray) -> np.ndarray:
    """The ``exclusion`` grid ``kept`` so far with ``mask`` added, as uint8.

    Parameters
    ----------
    kept : (rows, cols) uint8 array or None
        The ``exclusion`` grid so far (1 where nothing may be planted); None: none yet.
    mask : (rows, cols) bool array
        More cells where nothing may be planted.

    Returns
    -------
    (rows, cols) uint8 array
        A new grid, 1 where ``kept`` or ``mask`` is (the element-wise maximum); ``kept`` is not changed.
    """
    return mask.astype(np.uint8) if kept is None else np.maximum(kept, mask.astype(np.uint8))


def site_layout(config, grid) -> SiteLayout:
    """Rasterise the site plan's zones, buildings and hard areas on the grid.

    Parameters
    ----------
    config : ProjectConfig
        The project; its ``zones``, ``buildings`` and ``design.blend_m`` are read.
    grid : SiteGrid
        The site frame.

    Returns
    -------
    SiteLayout
        Per zone its resolved limits (:func:`fractscape.design.presets.resolve_zone`), its cells
        (a cell belongs to a polygon when its centre lies inside, even-odd rule) and its blend
        weight (1 inside, fading to 0 over ``design.blend_m``, 0 in other zones, buildings and
        hard areas); the zone id grid (the first zone wins an overlap), the building and hard-area
        masks, and where water may not be placed.
    """

    zones = [resolve_zone(z, i) for i, z in enumerate(config.zones)]
    inside = [polygon_mask(grid, z.polygon) > 0.5 for z in zones]
    zone_id = np.zeros(grid.shape, dtype=np.min_scalar_type(len(zones)))
    for i, m in enumerate(inside):
        zone_id[m & (zone_id == 0)] = i + 1
    buildings = np.zeros(grid.shape, dtype=bool)
    hard = np.zeros(grid.shape, dtype=bool)
    for b in config.buildings:
        m = polygon_mask(grid, b.polygon) > 0.5
        if b.kind == "building":
            buildings |= m
        else:
            hard |= m
    taken = zone_id > 0
    weight = []
    blend = config.design.blend_m
    for i, z in enumerate(zones):
        w = polygon_mask(grid, z.polygon, feather_m=blend) if blend > 0 else inside[i].astype(np.float64)
        w = np.where(taken & ~inside[i], 0.0, w)
        weight.append(np.where(buildings | hard, 0.0, w))
    no_water = buildings | hard
    for z, m in zip(zones, inside):
        if not z.allow_water:
            no_water = no_water | m
    return SiteLayout(zones=zones, inside=inside, weight=weight, zone_id=zone_id, buildings=buildings, hard=hard,
                      no_water=no_water)
