"""A small real site in real formats, built by the tests (and the shipped example, configs/real_site/).

``python -m tests.real_site FOLDER`` writes into FOLDER what a landscape office gets before a
design: the existing ground as a GeoTIFF (``ground.tif``, 1 m DEM in EPSG:25832) and as a survey
(``survey.csv``: jittered 4 m shots with a code), and the site plan as a GeoPackage
(``plan.gpkg``) and as a DXF drawn in CAD (``plan.dxf``, world coordinates, metres). Every file
describes the same ground and the same plan, so tests can compare what each gives.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

CRS = "EPSG:25832"                   # ETRS89 / UTM zone 32N
ORIGIN = (512300.0, 5403200.0)       # the site frame's south-west corner, world metres
WIDTH_M, DEPTH_M = 110.0, 80.0

BOUNDARY = [(8, 8), (70, 6), (102, 14), (104, 60), (80, 72), (30, 74), (6, 62)]
ZONES = [
    {"name": "meadow", "function": "ecological", "group": None,
     "polygon": [(14, 14), (44, 13), (44, 36), (14, 36)]},
    {"name": "play_lawn", "function": "leisure", "group": "children",
     "polygon": [(50, 14), (80, 14), (80, 34), (50, 34)]},
    {"name": "square", "function": "social", "group": None,
     "polygon": [(50, 40), (78, 40), (78, 60), (50, 60)]},
]
BUILDINGS = [
    {"name": "house", "kind": "building", "height_m": 12.0, "polygon": [(16, 44), (36, 44), (36, 60), (16, 60)]},
    {"name": "terrace", "kind": "hard", "height_m": 9.0, "polygon": [(84, 30), (96, 30), (96, 44), (84, 44)]},
]
ENTRANCES = [{"name": "south_gate", "point": (39.0, 7.0)}, {"name": "east_gate", "point": (92.0, 66.0)}]
PATHS = [{"name": "gate_walk", "width_m": 2.0, "points": [(39.0, 8.0), (47.0, 12.0), (47.0, 38.0)]}]
WATER = [{"name": "pond", "outline": [(22, 20), (30, 19), (34, 24), (31, 30), (24, 31), (20, 26)]}]


def existing_height(x, y):
    """The existing ground at site (x, y) metres: a 3.5 % fall to the west, a swell and a hollow."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    return 231.0 + 0.035 * x - 0.02 * y + 0.6 * np.sin(x / 17.0) * np.cos(y / 13.0)


def world(points):
    return [(ORIGIN[0] + float(x), ORIGIN[1] + float(y)) for x, y in points]


def write_ground_tif(path: Path, *, crs: str = CRS, pixel_m: float = 1.0, nodata_box=None) -> Path:
    """The existing ground as a 1 m float32 DEM covering the grid and 5 m beyond, in ``crs``."""
    import rasterio
    from rasterio.transform import from_origin

    west, north = ORIGIN[0] - 5.0, ORIGIN[1] + DEPTH_M + 5.0
    cols, rows = int((WIDTH_M + 10) / pixel_m), int((DEPTH_M + 10) / pixel_m)
    cx = west + (np.arange(cols) + 0.5) * pixel_m - ORIGIN[0]
    cy = north - (np.arange(rows) + 0.5) * pixel_m - ORIGIN[1]
    z = existing_height(cx[None, :], cy[:, None]).astype(np.float32)
    if nodata_box is not None:        # (x0, y0, x1, y1) site metres of nodata
        x0, y0, x1, y1 = nodata_box
        z[np.ix_((cy >= y0) & (cy <= y1), (cx >= x0) & (cx <= x1))] = -9999.0
    with rasterio.open(path, "w", driver="GTiff", width=cols, height=rows, count=1, dtype="float32", crs=crs,
                       transform=from_origin(west, north, pixel_m, pixel_m), nodata=-9999.0) as ds:
        ds.write(z, 1)
    return path


def write_survey_csv(path: Path, *, spacing_m: float = 4.0, frame: str = "world", skip_box=None) -> Path:
    """Survey shots on a jittered ``spacing_m`` grid over the grid and 6 m beyond: x, y, z, code."""
    xs = np.arange(-6.0, WIDTH_M + 6.0 + 1e-9, spacing_m)
    ys = np.arange(-6.0, DEPTH_M + 6.0 + 1e-9, spacing_m)
    gx, gy = np.meshgrid(xs, ys)
    # a fixed jitter from a hash of the shot's position (no random stream)
    jitter = np.sin(gx * 12.9898 + gy * 78.233) * 43758.5453
    jx = 0.8 * ((jitter - np.floor(jitter)) - 0.5)
    jitter2 = np.sin(gx * 39.346 + gy * 11.135) * 24634.6345
    jy = 0.8 * ((jitter2 - np.floor(jitter2)) - 0.5)
    x, y = (gx + jx).ravel(), (gy + jy).ravel()
    if skip_box is not None:
        x0, y0, x1, y1 = skip_box
        keep = ~((x >= x0) & (x <= x1) & (y >= y0) & (y <= y1))
        x, y = x[keep], y[keep]
    z = existing_height(x, y)
    if frame == "world":
        x, y = x + ORIGIN[0], y + ORIGIN[1]
    lines = ["x,y,z,code"] + [f"{a:.3f},{b:.3f},{c:.3f},GS" for a, b, c in zip(x, y, z)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_plan_gpkg(path: Path, *, frame: str = "world", zones=None) -> Path:
    """The site plan as GeoPackage layers (boundary, zones, buildings, entrances, paths, water)."""
    import pyogrio
    import shapely
    from shapely.geometry import LineString, Point, Polygon

    from fractscape.io.vector import REPRODUCIBLE_DATE

    pyogrio.set_gdal_config_options({"OGR_CURRENT_DATE": REPRODUCIBLE_DATE})     # the same file every time
    Path(path).unlink(missing_ok=True)         # a GeoPackage is appended to, layer by layer: start afresh
    place = world if frame == "world" else (lambda pts: [(float(x), float(y)) for x, y in pts])
    zones = ZONES if zones is None else zones

    def write(layer, geoms, fields, kind, first=False):
        pyogrio.raw.write(path, np.array([shapely.to_wkb(g) for g in geoms], dtype=object),
                          [np.asarray(v, dtype=object if isinstance(v[0], str) else None) for v in fields.values()],
                          list(fields), layer=layer, driver="GPKG", crs=CRS if frame == "world" else None,
                          geometry_type=kind, append=not first)

    write("boundary", [Polygon(place(BOUNDARY))], {"name": ["site"]}, "Polygon", first=True)
    write("zones", [Polygon(place(z["polygon"])) for z in zones],
          {"name": [z["name"] for z in zones], "function": [z["function"] for z in zones],
           "group": [z["group"] or "" for z in zones]}, "Polygon")
    write("buildings", [Polygon(place(b["polygon"])) for b in BUILDINGS],
          {"name": [b["name"] for b in BUILDINGS], "kind": [b["kind"] for b in BUILDINGS],
           "height_m": [b["height_m"] for b in BUILDINGS]}, "Polygon")
    write("entrances", [Point(place([e["point"]])[0]) for e in ENTRANCES],
          {"name": [e["name"] for e in ENTRANCES]}, "Point")
    write("paths", [LineString(place(p["points"])) for p in PATHS],
          {"name": [p["name"] for p in PATHS], "width_m": [p["width_m"] for p in PATHS]}, "LineString")
    write("water", [Polygon(place(w["outline"])) for w in WATER], {"name": [w["name"] for w in WATER]}, "Polygon")
    return path


def write_plan_dxf(path: Path, *, units: int = 6, scale: float = 1.0, open_zone: bool = False) -> Path:
    """The site plan as a CAD user draws it: closed LWPOLYLINEs on one layer per zone function
    (L-ZONE-LEIS-CHLD …) with the name as TEXT inside, footprints, entrances as POINTs with labels,
    the path centre line, the water outline and the boundary; world coordinates in ``units``
    ($INSUNITS; 0: none) at ``scale`` drawing units per metre."""
    import ezdxf
    from shapely.geometry import Polygon

    from fractscape.site.plan import zone_layer

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = units
    msp = doc.modelspace()

    def pts(points):
        return [(x * scale, y * scale) for x, y in world(points)]

    def label(layer, polygon, text):
        p = Polygon(polygon).representative_point()
        (x, y), = pts([(p.x, p.y)])
        msp.add_text(text, height=1.0 * scale, dxfattribs={"layer": layer}).set_placement((x, y))

    msp.add_lwpolyline(pts(BOUNDARY), close=True, dxfattribs={"layer": "L-SITE-BNDY"})
    for i, z in enumerate(ZONES):
        layer = zone_layer("L-ZONE", z["function"], z["group"])
        msp.add_lwpolyline(pts(z["polygon"]), close=not (open_zone and i == 0), dxfattribs={"layer": layer})
        label(layer, z["polygon"], z["name"])
    for b in BUILDINGS:
        layer = "A-BLDG-OTLN" if b["kind"] == "building" else "L-PAVE-OTLN"
        msp.add_lwpolyline(pts(b["polygon"]), close=True, dxfattribs={"layer": layer})
        label(layer, b["polygon"], b["name"])
    for e in ENTRANCES:
        (x, y), = pts([e["point"]])
        msp.add_point((x, y), dxfattribs={"layer": "L-SITE-ENTR"})
        msp.add_text(e["name"], height=1.0 * scale, dxfattribs={"layer": "L-SITE-ENTR"}).set_placement((x, y))
    for p in PATHS:
        msp.add_lwpolyline(pts(p["points"]), close=False, dxfattribs={"layer": "L-WALK-CNTR"})
        (x, y), = pts([p["points"][0]])
        msp.add_text(p["name"], height=1.0 * scale, dxfattribs={"layer": "L-WALK-CNTR"}).set_placement((x, y))
    for w in WATER:
        msp.add_lwpolyline(pts(w["outline"]), close=True, dxfattribs={"layer": "L-WATR-OTLN"})
        label("L-WATR-OTLN", w["outline"], w["name"])
    from fractscape.io.dxf import save_reproducibly

    save_reproducibly(doc, path)            # the same file every time
    return path


def write_all(folder: Path) -> list[Path]:
    """Every input of the shipped example into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    return [write_ground_tif(folder / "ground.tif"), write_survey_csv(folder / "survey.csv"),
            write_plan_gpkg(folder / "plan.gpkg"), write_plan_dxf(folder / "plan.dxf")]


if __name__ == "__main__":
    for written in write_all(Path(sys.argv[1] if len(sys.argv) > 1 else "configs/real_site")):
        print(written)
