"""The site frame, the one coordinate convention of every fractscape output.

* x grows east, y grows north, in metres, origin at the site's south-west corner.
* Grids hold values at cell centres. Cell (row, col) spans
  x ∈ [col·Δ, (col+1)·Δ] and y ∈ [depth − (row+1)·Δ, depth − row·Δ]:
  row 0 is the north edge, col 0 the west edge (an image as it is viewed).
* glTF meshes use (X, Y, Z) = (east, up, south): X = x, Y = height, Z = −y,
  which is glTF's right-handed, Y-up frame.

docs/site-frame.md shows the same with a picture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SiteGrid"]


@dataclass(frozen=True)
class SiteGrid:
    """A site of ``columns × rows`` square cells of ``cell_size_m`` metres."""

    rows: int
    columns: int
    cell_size_m: float
    origin_m: tuple = (0.0, 0.0)   # world (easting, northing) of the south-west corner

    @classmethod
    def from_site(cls, site) -> "SiteGrid":
        """The grid of a :class:`fractscape.config.SiteConfig`."""
        return cls(rows=site.rows, columns=site.columns, cell_size_m=site.cell_size_m,
                   origin_m=tuple(site.origin_m))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.rows, self.columns)

    @property
    def width_m(self) -> float:
        return self.columns * self.cell_size_m

    @property
    def depth_m(self) -> float:
        return self.rows * self.cell_size_m

    def cell_centre(self, row, col):
        """Site coordinates (x, y) in metres of the centre of cell (row, col)."""
        x = (np.asarray(col) + 0.5) * self.cell_size_m
        y = self.depth_m - (np.asarray(row) + 0.5) * self.cell_size_m
        return x, y

    def cell_of(self, x, y):
        """(row, col) of the cell holding site point (x, y); points on the far
        edges belong to the last row/column. Raises ValueError outside the site."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if np.any((x < 0) | (x > self.width_m) | (y < 0) | (y > self.depth_m)):
            raise ValueError(f"point ({x}, {y}) lies outside the {self.width_m:g} × "
                             f"{self.depth_m:g} m site")
        col = np.minimum(np.floor(x / self.cell_size_m).astype(int), self.columns - 1)
        row = np.minimum(np.floor((self.depth_m - y) / self.cell_size_m).astype(int), self.rows - 1)
        return row, col

    @staticmethod
    def to_gltf(x, y, height):
        """glTF position (X, Y, Z) = (east, up, south) of site point (x, y) at ``height``."""
        return np.stack(np.broadcast_arrays(np.asarray(x, float), np.asarray(height, float),
                                            -np.asarray(y, float)), axis=-1)
