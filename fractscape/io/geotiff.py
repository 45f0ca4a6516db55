"""GeoTIFF through rasterio (GDAL): float32 bands written for GIS, and rasters read for sampling.

What GIS tools need, each checked by reading the file back through GDAL (tests/test_gis.py):

* float32, tiled 256 × 256, DEFLATE with the floating-point predictor (predictor 3);
* NaN nodata written as the GDAL_NODATA tag (ArcGIS needs the tag to show NaN as nodata);
* north-up, pixel-is-area, the transform's origin at the raster's outer corner, half a cell
  beyond the first cell centre;
* always a CRS (a projected, compound or local engineering CRS: never none);
* ``cog=True``: a Cloud-Optimized GeoTIFF through GDAL's COG driver (tiles, overviews, the
  header first).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["RasterWindow", "raster_info", "read_raster_window", "write_geotiff"]


def write_geotiff(path: str | Path, bands: list[tuple[str, np.ndarray]], *, transform: tuple, crs_wkt: str,
                  cog: bool = False, tags: dict | None = None) -> None:
    """Write float32 bands (NaN = nodata) as one GeoTIFF.

    Parameters
    ----------
    path : str or Path
        The file (replaced if present).
    bands : list of (str, (rows, cols) array)
        Each band's description (shown by QGIS and ``gdalinfo``) and values; row 0 is the north row.
    transform : tuple of 6 float
        The affine transform (a, b, c, d, e, f) of pixel (col, row) corners to world (x, y):
        x = a·col + b·row + c, y = d·col + e·row + f; north-up: b = d = 0, e < 0.
    crs_wkt : str
        The CRS as WKT.
    cog : bool
        Write a Cloud-Optimized GeoTIFF (GDAL's COG driver) instead of a tiled GeoTIFF.
    tags : dict, optional
        Dataset metadata (GDAL metadata items, e.g. the software and the offset).
    """
    import rasterio
    from affine import Affine
    from rasterio.crs import CRS

    rows, cols = bands[0][1].shape
    common = dict(width=cols, height=rows, count=len(bands), dtype="float32", crs=CRS.from_wkt(crs_wkt),
                  transform=Affine(*transform), nodata=float("nan"), compress="deflate", predictor=3)
    if cog:
        profile = dict(driver="COG", blocksize=256, overview_resampling="average", **common)
    else:
        profile = dict(driver="GTiff", tiled=True, blockxsize=256, blockysize=256, interleave="band", **common)
    with rasterio.Env(GDAL_PAM_ENABLED="NO"):          # no .aux.xml beside the file
        with rasterio.open(path, "w", **profile) as ds:
            for index, (description, values) in enumerate(bands, start=1):
                ds.write(np.ascontiguousarray(values, dtype=np.float32), index)
                ds.set_band_description(index, description)
            ds.update_tags(AREA_OR_POINT="Area", **(tags or {}))


@dataclass
class RasterWindow:
    """Part of a raster read for sampling: its values (NaN at nodata), transform and CRS."""

    values: np.ndarray      # (rows, cols) float64, NaN where the raster has nodata
    transform: tuple        # affine (a, b, c, d, e, f) of the window's pixel corners
    crs_wkt: str | None     # None: the raster has no CRS


def raster_info(path: str | Path) -> dict:
    """The raster's size, band count, transform, bounds and CRS (WKT or None).

    Raises
    ------
    ValueError
        When GDAL cannot open it (the message says why).
    """
    import rasterio
    from rasterio.errors import RasterioIOError

    try:
        with rasterio.open(path) as ds:
            return {"width": ds.width, "height": ds.height, "count": ds.count, "transform": tuple(ds.transform)[:6],
                    "bounds": tuple(ds.bounds), "crs_wkt": ds.crs.to_wkt() if ds.crs else None}
    except RasterioIOError as exc:
        raise ValueError(f"GDAL cannot read it as a raster ({_first_line(exc)})") from None


def read_raster_window(path: str | Path, band: int, bounds: tuple) -> RasterWindow:
    """Read the pixels of ``band`` covering world ``bounds`` (x_min, y_min, x_max, y_max), plus one
    pixel around for bilinear sampling, clipped to the raster.

    Raises
    ------
    ValueError
        When the raster cannot be read, has no such band, or the bounds miss it.
    """
    import rasterio
    from rasterio.errors import RasterioIOError
    from rasterio.windows import Window, from_bounds

    try:
        with rasterio.open(path) as ds:
            if not 1 <= band <= ds.count:
                raise ValueError(f"has {ds.count} band(s), not band {band}")
            window = from_bounds(*bounds, transform=ds.transform)
            col0 = max(0, int(np.floor(window.col_off)) - 1)
            row0 = max(0, int(np.floor(window.row_off)) - 1)
            col1 = min(ds.width, int(np.ceil(window.col_off + window.width)) + 1)
            row1 = min(ds.height, int(np.ceil(window.row_off + window.height)) + 1)
            if col1 <= col0 or row1 <= row0:
                raise ValueError("does not cover the site")
            win = Window(col0, row0, col1 - col0, row1 - row0)
            values = ds.read(band, window=win, masked=True).astype(np.float64).filled(np.nan)
            return RasterWindow(values=values, transform=tuple(ds.window_transform(win))[:6],
                                crs_wkt=ds.crs.to_wkt() if ds.crs else None)
    except RasterioIOError as exc:
        raise ValueError(f"GDAL cannot read it as a raster ({_first_line(exc)})") from None


def _first_line(exc) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
