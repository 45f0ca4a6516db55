"""Paths stage: a walkable network from the entrances to every zone (paper V.C), and accessibility.

Routes are least-cost paths over the finished terrain (:mod:`fractscape.design.routing`): the cost per
metre rises steeply with the running grade, grades above ``design.ramp_grade`` (ADA 2010 §405.2,
1:12) are not walkable, buildings and water are blocked, and fixed paths and hard areas are
preferred, so routes share a network. The centre lines are rasterised at the path width into the
``path`` channel; paths are kept free of plants (``exclusion``).

A cell is *accessible* when it lies within ``design.reach_m`` walking distance of a path over
open ground no steeper than ``design.reach_grade`` (:func:`fractscape.design.routing.reach_distance`).
"""

from __future__ import annotations

import numpy as np

from ..stage_spec import StageSpec
from .network import build_network, design_layer_bytes, entrance_cell

__all__ = ["PathsStage"]


class PathsStage:
    """Adds the grid ``path`` (1 on paths), ``ctx.objects['paths']`` and the ``paths`` metrics."""

    name = "paths"
    channels = {"path": "1 on a path, 0 off"}
    spec = StageSpec(config=("design", "entrances", "paths"),
                     reads=("height", "water_mask", "exclusion", "boundary_distance"), writes=("path", "exclusion"),
                     reads_objects=("layout",),
                     writes_objects=("paths",), writes_metrics=("paths",), kind="non-local")

    def enabled(self, config) -> bool:
        return bool(config.entrances)

    def peak_bytes(self, config) -> int:
        return design_layer_bytes(config)

    def run(self, ctx) -> None:
        from ..site.layout import excluded

        config = ctx.config
        design = config.design
        grid = ctx.grid
        cell = grid.cell_size_m
        water = ctx.grids.get("water_mask", np.zeros(grid.shape)) > 0.5
        boundary = ctx.grids.get("boundary_distance")
        net = build_network(ctx.grids["height"], grid, config, ctx.objects.get("layout"), water,
                            outside=None if boundary is None else boundary <= 0.0)
        ctx.grids["path"] = net.path.view(np.uint8)          # 0/1, sharing the mask's bytes
        ctx.grids["exclusion"] = excluded(ctx.grids.get("exclusion"), net.path)
        ctx.objects["paths"] = {"network": net, "mask": net.path, "reach_m": net.reach, "blocked": net.blocked}
        names = [e.name or f"entrance_{i + 1}" for i, e in enumerate(config.entrances)]
        for i in net.moved_entrances:
            # an entrance on the boundary's edge whose cell lies just beyond it is where it should be
            if water[entrance_cell(grid, config.entrances[i].point)]:
                ctx.warnings.append(f"entrances[{i}] ({names[i]}): its cell is under water; paths start at the "
                                    "nearest open cell")
        for name in net.unreachable:
            ctx.warnings.append(f"paths: no walkable route (grades ≤ {design.ramp_grade:.2%}) reaches zone {name!r} "
                                "from any entrance")
        ctx.metrics["paths"] = {
            "entrances": [{"name": n, "point_m": list(e.point)} for n, e in zip(names, config.entrances)],
            "cost_function": "cost per metre c(g) = 1 + (g/g_walk)² on walks (g ≤ g_walk); on ramps "
                             "(g_walk < g ≤ g_ramp) c = 2 + a·t + b·t², t = (g − g_walk)/(g_ramp − g_walk), "
                             "reaching 20 at g_ramp; not walkable above (docs/design-layer.md)",
            "walk_grade": design.walk_grade, "ramp_grade": design.ramp_grade, "reach_grade": design.reach_grade,
            "width_m": design.path_width_m, "reach_m": design.reach_m,
            "routes": [{"zone": zone, "spur": spur, "from": names[r.source] if r.source >= 0 else "network",
                        "length_m": r.length_m, "cost": r.cost,
                        "max_grade": r.max_grade, "ramp_length_m": r.ramp_length_m} for zone, spur, r in net.routes],
            "unreachable": list(net.unreachable),
            "area_m2": float(net.path.sum() * cell * cell),
            "fixed_area_m2": float(net.fixed.sum() * cell * cell),
        }
