"""The walkable network: routes from the entrances to every zone, then spurs into each zone.

Shared by the paths stage (on the shaped terrain) and the conventional layout (on its flat
grading), so both are routed by the same rules (:mod:`fractscape.design.routing`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Network", "build_network", "design_layer_bytes", "entrance_cell", "polyline_cells"]

#: the design layer's peak (the zones stage and the design checks): zone masks and blend weights,
#: the search's 21 B a cell, its inputs' copies, target masks, reach grids (measured 89–104 B a
#: cell on A and C, 4 and 6 zones), and per zone its inside and check masks
DESIGN_BYTES_PER_CELL = 96
ZONE_BYTES_PER_CELL = 2


def design_layer_bytes(config) -> int:
    """Peak memory of the design layer's steps (shaping, routing, checks) beyond the kept grids.

    Parameters
    ----------
    config : ProjectConfig
        The project; its ``site`` grid size, ``zones`` and ``entrances`` are read.

    Returns
    -------
    int
        Bytes: rows × columns × (``DESIGN_BYTES_PER_CELL`` + ``ZONE_BYTES_PER_CELL`` × zones);
        0 when the project has neither zones nor entrances.
    """
    if not (config.zones or config.entrances):
        return 0
    return config.site.rows * config.site.columns * (DESIGN_BYTES_PER_CELL + ZONE_BYTES_PER_CELL * len(config.zones))


def polyline_cells(grid, points, width_m: float) -> np.ndarray:
    """Cells within width/2 of a polyline given in site metres.

    Parameters
    ----------
    grid : SiteGrid
        The site frame.
    points : sequence of (float, float)
        The polyline's vertices (x, y) in site metres.
    width_m : float
        The band's full width in metres.

    Returns
    -------
    (rows, cols) bool array
        Cells whose centre lies in the band (:func:`fractscape.site.rasterise.polygon_mask` of its
        outline > 0.5); all False when the band is empty.

    Notes
    -----
    The band is the polyline buffered by ``width_m / 2`` (shapely) with flat caps, so it ends at
    the end points, and round joins; only its exterior outline is rasterised.
    """
    from shapely.geometry import LineString

    from ..site.rasterise import polygon_mask

    band = LineString(points).buffer(0.5 * width_m, cap_style="flat", join_style="round")
    if band.is_empty:
        return np.zeros(grid.shape, dtype=bool)
    return polygon_mask(grid, np.asarray(band.exterior.coords)[:-1]) > 0.5


def entrance_cell(grid, point) -> tuple[int, int]:
    """The grid cell of an entrance (points on the far edges belong to the last row or column).

    Parameters
    ----------
    grid : SiteGrid
        The site frame.
    point : (float, float)
        The entrance (x, y) in site metres.

    Returns
    -------
    (int, int)
        Its cell (row, col), row 0 the north edge.

    Raises
    ------
    ValueError
        When the point lies outside the site (:meth:`SiteGrid.cell_of`).
    """
    row, col = grid.cell_of(*point)
    return int(row), int(col)


@dataclass
class Network:
    """The walkable network: routes (to each zone, then spurs into it), cells and reach."""

    routes: list            # (zone, spur index or None, Route); a spur's route.source is -1 off the network
    unreachable: list       # zones no route reaches
    path: np.ndarray        # bool: paved path cells (routed, rasterised at the path width, and fixed paths)
    fixed: np.ndarray       # bool: the fixed paths' cells
    reach: np.ndarray       # walking distance to the nearest path cell, inf beyond design.reach_m
    blocked: np.ndarray     # bool: buildings and water
    moved_entrances: list   # indices of entrances whose cell was blocked (water): routes start at the nearest open cell


#: a spur branches off the network within this many reaches (``design.reach_m``) of its zone's bounding box
SPUR_WINDOW_REACHES = 2.0


def _branch_points(entrances, network, zone, margin: int) -> tuple[np.ndarray, np.ndarray]:
    """The cells a spur into ``zone`` may start from, as (row, col), and for each the index of the
    entrance it is (−1: a network cell): the entrances and network cells within ``margin`` cells of
    the zone's bounding box, or all of them where none lies so near."""
    entrances = np.asarray(entrances, dtype=np.int64).reshape(-1, 2)
    cells = np.concatenate([entrances, np.argwhere(network)])
    which = np.concatenate([np.arange(len(entrances)), np.full(len(cells) - len(entrances), -1)])
    rows, cols = np.nonzero(zone)
    near = ((cells[:, 0] >= rows.min() - margin) & (cells[:, 0] <= rows.max() + margin)
            & (cells[:, 1] >= cols.min() - margin) & (cells[:, 1] <= cols.max() + margin))
    return (cells[near], which[near]) if near.any() else (cells, which)


def _reached_from_routes(centre, fixed) -> np.ndarray:
    """The network a spur may branch off: the routes' cells, and the fixed paths that touch them
    (8-connected), not a fixed path no entrance's route reaches."""
    from scipy import ndimage

    labels, _ = ndimage.label(centre | fixed, structure=np.ones((3, 3), bool))
    joined = np.unique(labels[centre])
    return np.isin(labels, joined[joined > 0])


def build_network(height, grid, config, layout, water, outside=None) -> Network:
    """Routes from the entrances to every zone, then spurs into each zone, as a walkable network.

    Parameters
    ----------
    height : (rows, cols) float array
        Terrain height in metres at cell centres (the shaped terrain, or the conventional
        layout's flat grading).
    grid : SiteGrid
        The site frame.
    config : ProjectConfig
        The project: its ``design`` (grades, ``path_width_m``, ``reach_m``, ``path_coverage_min``,
        ``spurs``), ``paths`` (fixed paths) and ``entrances``.
    layout : SiteLayout or None
        The zones, buildings and hard areas on the grid; None: no zones, buildings or hard areas.
    water : (rows, cols) bool array
        Water cells.
    outside : (rows, cols) bool array, optional
        Cells beyond the site boundary, blocked like water (the design stays inside).

    Returns
    -------
    Network
        The routes (zone, spur index or None, route), the zones no route reaches, the paved path
        cells (centre lines rasterised at ``design.path_width_m``, less the blocked cells, plus the
        fixed paths), the fixed paths' cells, the reach (walking distance to the nearest path cell,
        inf beyond ``design.reach_m``), the blocked cells (buildings and water) and the entrances
        moved off a blocked cell.

    Notes
    -----
    Routes from the entrances to every zone, then spurs into each zone while less than
    ``design.path_coverage_min`` of it lies within reach (at most ``design.spurs`` per zone): each
    spur is the least-cost route to the zone's nearest cell out of reach, so the network grows
    into the zone a reach at a time. A spur starts anywhere on the network built so far (its
    routes and fixed paths, or an entrance), so its search is local. Fixed paths and hard areas
    are preferred (half cost), and a spur also prefers the routes before it. The reach grows with
    the network: after each spur only the cells it paved are searched from. Routes follow :func:`fractscape.design.routing.route_network`
    with ``design.walk_grade`` and ``design.ramp_grade``; the reach is
    :func:`fractscape.design.routing.reach_distance` over ground no steeper than ``design.reach_grade``.
    An entrance whose cell is blocked (e.g. water carved over it) starts at the nearest open cell.
    A zone no route reaches, or with no open cell, gets no spurs; a zone stops growing at the
    first spur that finds no route.
    """
    from .routing import rasterise_paths, reach_distance, route_network

    design = config.design
    cell = grid.cell_size_m
    buildings = layout.buildings if layout is not None else np.zeros(grid.shape, dtype=bool)
    blocked = buildings | water
    if outside is not None:             # beyond the site boundary: not the design's ground
        blocked = blocked | outside
    fixed = np.zeros(grid.shape, dtype=bool)
    for p in config.paths:
        fixed |= polyline_cells(grid, p.points, p.width_m or design.path_width_m)
    preferred = (fixed | (layout.hard if layout is not None else False)) & ~blocked
    sources = [entrance_cell(grid, e.point) for e in config.entrances]
    moved = []
    if any(blocked[r, c] for r, c in sources):          # e.g. water carved over an entrance
        from scipy.ndimage import distance_transform_edt

        _, (near_r, near_c) = distance_transform_edt(blocked, return_indices=True)
        for i, (r, c) in enumerate(sources):
            if blocked[r, c]:
                sources[i] = (int(near_r[r, c]), int(near_c[r, c]))
                moved.append(i)
    zones = [(z, m) for z, m in zip(layout.zones, layout.inside) if (m & ~blocked).any()] \
        if layout is not None else []
    def route(targets, *, preferred, sources=sources):
        return route_network(height, cell, sources, targets, blocked=blocked, walk_grade=design.walk_grade,
                             ramp_grade=design.ramp_grade, preferred=preferred)

    def paved(centre):
        return (rasterise_paths(centre, cell, design.path_width_m) & ~blocked) | fixed

    def paved_more(path, centre):
        """``path`` with ``centre`` paved too: rasterised in a window around it (a band of a
        centreline lies within half the width of it), the same cells as paving all again."""
        rows, cols = np.nonzero(centre)
        pad = int(math.ceil(0.5 * design.path_width_m / cell)) + 1
        window = (slice(max(rows.min() - pad, 0), rows.max() + pad + 1),
                  slice(max(cols.min() - pad, 0), cols.max() + pad + 1))
        grown = path.copy()
        grown[window] |= rasterise_paths(centre[window], cell, design.path_width_m) & ~blocked[window]
        return grown

    def reach_of(path):
        return reach_distance(height, cell, path, blocked=blocked, max_grade=design.reach_grade,
                              limit_m=design.reach_m)

    first = route({z.name: m & ~blocked for z, m in zones}, preferred=preferred)
    routes = [(r.target, None, r) for r in first.routes]
    centre = first.centreline.copy()
    path = paved(centre)
    reach = reach_of(path)
    near_cells = int(math.ceil(SPUR_WINDOW_REACHES * design.reach_m / cell))
    for z, inside in zones:
        usable = inside & ~blocked
        if z.name in first.unreachable or not usable.any():
            continue
        for k in range(design.spurs):
            out_of_reach = usable & ~np.isfinite(reach)
            if usable.sum() - out_of_reach.sum() >= design.path_coverage_min * usable.sum():
                break
            # a spur branches off the network as it stands near the zone (or leaves from an entrance
            # there): its search starts on those cells at cost 0 and settles only the ground
            # between them and the zone's nearest cell out of reach
            starts, entrance = _branch_points(sources, _reached_from_routes(centre, fixed) & ~blocked, inside,
                                              near_cells)
            spur = route({z.name: out_of_reach}, preferred=preferred | centre, sources=starts)
            if spur.unreachable:
                break
            # a spur's source is the entrance it leaves from, or -1 where it branches off the network
            routes += [(z.name, k + 1, dataclasses.replace(r, source=int(entrance[r.source]))) for r in spur.routes]
            centre |= spur.centreline
            grown = paved_more(path, spur.centreline)
            # the reach from the grown network is the lesser of the reach from what was there and
            # from the cells just paved (a shortest distance from a union of start cells, exactly)
            reach = np.minimum(reach, reach_of(grown & ~path))
            path = grown
    return Network(routes=routes, unreachable=list(first.unreachable), path=path, fixed=fixed, reach=reach,
                   blocked=blocked, moved_entrances=moved)
