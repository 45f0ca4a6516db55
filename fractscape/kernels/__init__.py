"""Numba kernels: arrays and scalars in, arrays out. Nothing here does I/O.

Heightmaps are indexed (row, col): row 0 is the north edge, col 0 the west
edge (docs/site-frame.md).
"""

__all__ = ["box_counting", "contour", "diamond_square", "escape_time", "grid_paths", "lsystem", "moments",
           "noise", "placement", "polygon", "raster", "relax", "rescaled_range", "ripple", "slope", "surface",
           "turtle", "variogram"]
