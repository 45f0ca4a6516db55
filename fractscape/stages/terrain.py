"""Terrain stage: Mandelbrot escape time → elevation (eq. (5)) → slope (eq. (6))."""

from __future__ import annotations

import numpy as np

from ..analysis.slope_stats import slope_statistics
from ..kernels.escape_time import elevation_from_counts, escape_time
from ..kernels.slope import slope_deg


class TerrainStage:
    """Adds grids ``height`` (m) and ``slope`` (deg) and the ``terrain`` metrics."""

    name = "terrain"
    #: grids this stage adds, with their units (each becomes an EXR channel)
    channels = {"height": "m", "slope": "deg"}

    def enabled(self, config) -> bool:
        return True

    def run(self, ctx) -> None:
        t = ctx.config.terrain
        counts = escape_time(ctx.grid.shape, centre=t.window.centre, width=t.window.width,
                             n_max=t.n_max, smooth=t.smooth, bailout_radius=t.bailout_radius)
        height = elevation_from_counts(counts, n_max=t.n_max, h_min=t.h_min_m, h_max=t.h_max_m,
                                       coefficient=t.elevation_coefficient, invert=t.invert)
        slope = slope_deg(height, ctx.grid.cell_size_m)
        ctx.grids["height"] = height
        ctx.grids["slope"] = slope
        ctx.metrics["terrain"] = {
            "height_m": {
                "min": float(height.min()),
                "max": float(height.max()),
                "mean": float(height.mean()),
                "range": float(height.max() - height.min()),
            },
            "escape": {
                "inside_share": float(np.count_nonzero(counts >= t.n_max) / counts.size),
                "mean_count": float(counts.mean()),
            },
            "slope_deg": slope_statistics(slope),
        }
