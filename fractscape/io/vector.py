"""GeoPackage and GeoJSON through pyogrio (GDAL/OGR): layers of features read and written.

Geometries travel as shapely objects; attributes as plain Python values. Every layer written
carries a CRS (a projected, compound or local engineering one). GeoJSON is written only as
RFC 7946: WGS 84 longitude/latitude, which the caller transforms to (site metres in a GeoJSON
are read as degrees by every tool).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["REPRODUCIBLE_DATE", "Feature", "VectorLayer", "layer_names", "read_layer", "write_layers"]

#: the change date a GeoPackage records (gpkg_contents.last_change): fixed, for byte-identical files
REPRODUCIBLE_DATE = "2000-01-01T00:00:00.000Z"


@dataclass
class Feature:
    """One feature read: its id in the file, geometry (shapely) and attributes."""

    fid: int
    geometry: object
    attributes: dict


@dataclass
class VectorLayer:
    """One layer to write: name, geometry type, shapely geometries and attribute columns."""

    name: str
    geometry_type: str                    # "Point", "LineString", "Polygon" (or "MultiPolygon")
    geometries: list
    fields: dict = field(default_factory=dict)     # name -> list of values (str, int, float)


def layer_names(path: str | Path) -> list[str]:
    """The layer names of a vector file.

    Raises
    ------
    ValueError
        When GDAL cannot open it as vector data.
    """
    import pyogrio
    from pyogrio.errors import DataSourceError

    try:
        return [str(name) for name, _ in pyogrio.list_layers(path)]
    except DataSourceError as exc:
        raise ValueError(f"GDAL cannot read it as vector data ({str(exc).splitlines()[0]})") from None


def read_layer(path: str | Path, layer: str) -> tuple[list[Feature], str | None]:
    """The features of one layer and the layer's CRS (WKT; None when it has none).

    Raises
    ------
    ValueError
        When the file or layer cannot be read.
    """
    import pyogrio
    import shapely
    from pyogrio.errors import DataLayerError, DataSourceError

    try:
        meta, fids, geometry, columns = pyogrio.raw.read(path, layer=layer, return_fids=True)
    except (DataSourceError, DataLayerError) as exc:
        raise ValueError(f"layer {layer!r} cannot be read ({str(exc).splitlines()[0]})") from None
    names = list(meta["fields"])
    # a geometry GEOS cannot build (a ring of fewer than 4 points) comes back None, for the caller to name
    geoms = shapely.from_wkb(geometry, on_invalid="ignore") if geometry is not None else [None] * len(fids)
    features = []
    for k, fid in enumerate(fids):
        attributes = {}
        for name, column in zip(names, columns):
            value = column[k]
            if isinstance(value, np.generic):
                value = value.item()
            if isinstance(value, float) and value != value:       # NaN: a null
                value = None
            attributes[name] = value
        features.append(Feature(fid=int(fid), geometry=geoms[k], attributes=attributes))
    return features, meta.get("crs")


def _column(values: list) -> np.ndarray:
    if values and all(isinstance(v, (bool, np.bool_)) for v in values):
        return np.asarray(values, dtype=np.int32)
    if values and all(isinstance(v, (int, np.integer)) for v in values):
        return np.asarray(values, dtype=np.int64)
    if values and all(isinstance(v, (int, float, np.number)) for v in values):
        return np.asarray(values, dtype=np.float64)
    return np.asarray(["" if v is None else str(v) for v in values], dtype=object)


def write_layers(path: str | Path, layers: list[VectorLayer], *, crs_wkt: str, driver: str = "GPKG") -> None:
    """Write layers into one GeoPackage (or, with ``driver="GeoJSON"``, one layer into a GeoJSON).

    Parameters
    ----------
    path : str or Path
        The file (a new one: the caller writes into a staging folder).
    layers : list of VectorLayer
        The layers, in order; an empty layer is still written (with its fields), so a reader finds
        every layer the format promises.
    crs_wkt : str
        The CRS of every layer, as WKT.
    driver : {"GPKG", "GeoJSON"}
        GeoJSON: RFC 7946 (``RFC7946=YES``; the coordinates must be WGS 84 longitude/latitude).
    """
    import pyogrio
    import shapely

    # GeoJSON: 9 decimals of a degree (0.1 mm): GDAL's RFC 7946 default of 7 (1 cm) pinches a
    # shoreline's narrow necks into separate polygons
    options = {"RFC7946": "YES", "WRITE_NAME": "NO", "COORDINATE_PRECISION": "9"} if driver == "GeoJSON" else {}
    # a GeoPackage records when each layer changed: a fixed date, so the same layers give the same bytes
    pyogrio.set_gdal_config_options({"OGR_CURRENT_DATE": REPRODUCIBLE_DATE})
    for index, layer in enumerate(layers):
        geometry = np.asarray([shapely.to_wkb(g) for g in layer.geometries], dtype=object)
        names = list(layer.fields)
        columns = [_column(list(layer.fields[n])) for n in names]
        pyogrio.raw.write(path, geometry, columns, names, layer=layer.name, driver=driver,
                          crs=crs_wkt, geometry_type=layer.geometry_type, append=index > 0,
                          layer_options=options or None, promote_to_multi=False)
