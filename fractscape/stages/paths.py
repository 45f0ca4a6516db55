"""Paths stage: a walkable network from the entrances to every zone (paper V.C), and accessibility.

Routes are least-cost paths over the finished terrain (:mod:`fractscape.routing`): the cost per
metre rises steeply with the running grade, grades above ``design.ramp_grade`` (ADA 2010 §405.2,
1:12) are not walkable, buildings and water are blocked, and fixed paths and hard areas are
preferred, so routes share a network. The centre lines are rasterised at the path width into the
``path`` channel; paths are kept free of plants (``exclusion``).

A cell is *accessible* when it lies within ``design.reach_m`` walking distance of a path over
ground no steeper than the ramp grade (:func:`fractscape.routing.reach_distance`).
"""

from __future__ import annotations

import numpy as np


def polyline_cells(grid, points, width_m: float) -> np.ndarray:
    """Cells within width/2 of a polyline given in site metres."""
    from shapely.geometry import LineString

    from ..geometry import polygon_mask

    band = LineString(points).buffer(0.5 * width_m, cap_style="flat", join_style="round")
    if band.is_empty:
        return np.zeros(grid.shape, dtype=bool)
    return polygon_mask(grid, np.asarray(band.exterior.coords)[:-1]) > 0.5


def entrance_cell(grid, point) -> tuple[int, int]:
    """The grid cell of an entrance (points on the far edges belong to the last row or column)."""
    row, col = grid.cell_of(*point)
    return int(row), int(col)


class PathsStage:
    """Adds the grid ``path`` (1 on paths), ``ctx.objects['paths']`` and the ``paths`` metrics."""

    name = "paths"
    channels = {"path": "1 on a path, 0 off"}

    def enabled(self, config) -> bool:
        return bool(config.entrances)

    def run(self, ctx) -> None:
        from ..routing import rasterise_paths, reach_distance, route_network

        config = ctx.config
        design = config.design
        grid = ctx.grid
        cell = grid.cell_size_m
        layout = ctx.objects.get("layout")
        height = ctx.grids["height"]
        water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
        buildings = layout.buildings if layout is not None else np.zeros(grid.shape, dtype=bool)
        blocked = buildings | water
        fixed = np.zeros(grid.shape, dtype=bool)
        for p in config.paths:
            fixed |= polyline_cells(grid, p.points, p.width_m or design.path_width_m)
        preferred = fixed | (layout.hard if layout is not None else False)
        sources = [entrance_cell(grid, e.point) for e in config.entrances]
        targets = {}
        if layout is not None:
            for z, m in zip(layout.zones, layout.inside):
                targets[z.name] = m & ~blocked
        network = route_network(height, cell, sources, targets, blocked=blocked & ~preferred,
                                walk_grade=design.walk_grade, ramp_grade=design.ramp_grade,
                                preferred=preferred & ~blocked)
        routed = rasterise_paths(network.centreline, cell, design.path_width_m) & ~blocked
        path = routed | fixed
        reach = reach_distance(height, cell, path, blocked=blocked, max_grade=design.ramp_grade,
                               limit_m=design.reach_m)
        ctx.grids["path"] = path.astype(np.float64)
        ctx.grids["exclusion"] = np.maximum(ctx.grids.get("exclusion", np.zeros(grid.shape)), ctx.grids["path"])
        ctx.objects["paths"] = {"network": network, "mask": path, "reach_m": reach, "blocked": blocked}
        names = [e.name or f"entrance_{i + 1}" for i, e in enumerate(config.entrances)]
        for name in network.unreachable:
            ctx.warnings.append(f"paths: no walkable route (grades ≤ {design.ramp_grade:.2%}) reaches zone {name!r} "
                                "from any entrance")
        ctx.metrics["paths"] = {
            "entrances": [{"name": n, "point_m": list(e.point), "cell": list(c)}
                          for n, e, c in zip(names, config.entrances, sources)],
            "cost_function": "cost per metre 1 + (g/g_walk)² on walks (g ≤ g_walk), rising steeply on ramps "
                             "(g_walk < g ≤ g_ramp), not walkable above (docs/design.md)",
            "walk_grade": design.walk_grade, "ramp_grade": design.ramp_grade,
            "width_m": design.path_width_m, "reach_m": design.reach_m,
            "routes": [{"zone": r.target, "from": names[r.source], "length_m": r.length_m, "cost": r.cost,
                        "max_grade": r.max_grade, "ramp_length_m": r.ramp_length_m} for r in network.routes],
            "unreachable": list(network.unreachable),
            "area_m2": float(path.sum() * cell * cell),
            "fixed_area_m2": float(fixed.sum() * cell * cell),
        }
