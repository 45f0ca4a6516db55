"""Numba kernels: arrays and scalars in, arrays out. Nothing here does I/O.

Heightmaps are indexed (row, col): row 0 is the north edge, col 0 the west
edge (docs/site-frame.md).
"""
