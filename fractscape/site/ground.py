"""The existing ground on the grid (``site.ground``), the site boundary, and the tie-in between them.

* A raster (any format GDAL reads, through rasterio) is sampled bilinearly at the cell centres'
  world positions (transformed into the raster's CRS with ``reproject: true``).
* Survey points (CSV of x, y, z and an optional code, or the ground class of a LAS/LAZ file
  through laspy) are interpolated by a linear TIN: the Delaunay triangulation with scipy's
  ``LinearNDInterpolator`` (what site-survey software builds), or, with breaklines, a constrained
  Delaunay triangulation (pythoncdt) that keeps every breakline segment as an edge, interpolated
  linearly in its triangles (matplotlib's ``LinearTriInterpolator``).

Every cell of the grid needs a height: the grid is the boundary plus a margin of existing
ground. Problems (a missing or unreadable file, a CRS mismatch, nodata or the hull not covering
the grid, survey points too sparse) are one line each, naming the file and where.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, Problem
from .frame import SiteGrid
from .georef import Georef, same_crs
from ..io.report import file_digest

__all__ = ["POINT_SUFFIXES", "TIE_IN_GRADE", "SiteInputs", "load_site_inputs", "tie_in", "boundary_grids"]

POINT_SUFFIXES = (".csv", ".txt", ".las", ".laz")
LAS_GROUND_CLASS = 2
#: the steepest cut or fill slope at the tie-in without a ground section (site.ground.tie_in_grade's default)
TIE_IN_GRADE = 1.0 / 3.0


@dataclass
class SiteInputs:
    """What a project read from other files and derived from its boundary, on the grid."""

    existing: np.ndarray | None = None        # (rows, cols) float64 existing ground height (m); None: none given
    inside: np.ndarray | None = None          # (rows, cols) bool: cell centre inside site.boundary; None: no boundary
    distance_m: np.ndarray | None = None      # (rows, cols) float64: distance inside the boundary to its edge (0 outside)
    files: list = field(default_factory=list)  # [{"role", "file", "sha256", ...}]
    ground: dict = field(default_factory=dict)  # facts about the existing ground for the report


def _problem(shown: str, message: str, key: str = "site.ground.file") -> ConfigError:
    return ConfigError([Problem(key, message, file=shown)])


def _cell_centres_world(grid: SiteGrid, georef: Georef):
    rows, cols = np.meshgrid(np.arange(grid.rows), np.arange(grid.columns), indexing="ij")
    x, y = grid.cell_centre(rows, cols)
    return x, y, *georef.to_world(x, y)


def _where(grid: SiteGrid, georef: Georef, mask: np.ndarray) -> str:
    """A phrase locating the cells of ``mask``: their share and the centre of their bounding box."""
    r, c = np.nonzero(mask)
    x, y = grid.cell_centre((r.min() + r.max()) / 2.0, (c.min() + c.max()) / 2.0)
    e, n = georef.to_world(x, y)
    share = 100.0 * mask.sum() / mask.size
    at = f"around site ({float(x):.1f}, {float(y):.1f}) m"
    if georef.crs:
        at += f", world ({float(e):.1f}, {float(n):.1f})"
    return f"{share:.1f} % of the grid ({int(mask.sum())} cells), {at}"


def _sample_raster(path: Path, shown: str, cfg, grid: SiteGrid, georef: Georef, x, y, e, n):
    from pyproj import CRS, Transformer
    from scipy.ndimage import map_coordinates

    from ..io.geotiff import raster_info, read_raster_window

    try:
        info = raster_info(path)
    except ValueError as exc:
        raise _problem(shown, str(exc)) from None
    site_crs = georef.horizontal_crs()
    raster_crs = CRS.from_wkt(info["crs_wkt"]) if info["crs_wkt"] else None
    wx, wy = e, n
    # a raster without a CRS (an ASCII grid without its .prj) is taken to be in site.crs, as survey
    # points are; the report says so (metrics.ground.crs)
    if site_crs is not None and raster_crs is not None and not same_crs(raster_crs, site_crs):
        if not cfg.reproject:
            raise _problem(shown, f"the raster is in {raster_crs.name}, the site in {georef.crs} "
                           f"({site_crs.name}); set site.ground.reproject: true to sample it through the "
                           "transformation")
        transformer = Transformer.from_crs(site_crs, raster_crs, always_xy=True)
        wx, wy = transformer.transform(e, n)
        wx, wy = np.asarray(wx), np.asarray(wy)
    left, bottom, right, top = info["bounds"]
    outside = (wx < left) | (wx > right) | (wy < bottom) | (wy > top)
    if outside.all():
        raise _problem(shown, f"the raster (x {left:.1f}–{right:.1f}, y {bottom:.1f}–{top:.1f}) does not cover "
                       f"the site's grid (x {float(wx.min()):.1f}–{float(wx.max()):.1f}, "
                       f"y {float(wy.min()):.1f}–{float(wy.max()):.1f})")
    if outside.any():
        raise _problem(shown, f"the site's grid extends beyond the raster: {_where(grid, georef, outside)}")
    try:
        window = read_raster_window(path, cfg.band, (float(wx.min()), float(wy.min()), float(wx.max()),
                                                     float(wy.max())))
    except ValueError as exc:
        raise _problem(shown, str(exc)) from None
    a, b, c, d, e0, f = window.transform
    det = a * e0 - b * d
    # pixel coordinates of the points, 0 at the first pixel's centre (the transform gives corners)
    col = (e0 * (wx - c) - b * (wy - f)) / det - 0.5
    row = (-d * (wx - c) + a * (wy - f)) / det - 0.5
    rows, cols = window.values.shape
    col = np.clip(col, 0.0, cols - 1.0)
    row = np.clip(row, 0.0, rows - 1.0)
    # bilinear (order 1: no spline prefilter), NaN where any of the four pixels is nodata
    values = map_coordinates(window.values, [row, col], order=1, mode="nearest")
    holes = ~np.isfinite(values)
    if holes.any():
        raise _problem(shown, f"the raster has nodata under {_where(grid, georef, holes)}; fill it "
                       "(gdal_fillnodata.py) or move the site")
    return values, {"kind": "raster", "crs": raster_crs.name if raster_crs else "none in the file: taken as site.crs",
                    "pixel_size": [abs(a), abs(e0)], "band": cfg.band}


def _read_csv_points(path: Path, shown: str):
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise _problem(shown, f"cannot read it as UTF-8 text ({exc})") from None
    reader = csv.reader(text.splitlines())
    header = [h.strip().lower() for h in next(reader, [])]
    missing = [k for k in ("x", "y", "z") if k not in header]
    if missing:
        raise _problem(shown, f"line 1: expected a header with columns x, y, z (and optionally code), got "
                       f"{', '.join(header) or 'nothing'}")
    ix, iy, iz = (header.index(k) for k in ("x", "y", "z"))
    icode = header.index("code") if "code" in header else None
    xs, ys, zs, codes = [], [], [], []
    problems = []
    for line, row in enumerate(reader, start=2):
        if not row or all(not v.strip() for v in row):
            continue
        try:
            x, y, z = float(row[ix]), float(row[iy]), float(row[iz])
            if not all(math.isfinite(v) for v in (x, y, z)):
                raise ValueError
        except (ValueError, IndexError):
            problems.append(Problem("site.ground.file", f"line {line}: expected numbers x, y, z, got "
                                    f"{','.join(row)!r}", file=shown))
            if len(problems) >= 10:
                break
            continue
        xs.append(x)
        ys.append(y)
        zs.append(z)
        codes.append(row[icode].strip() if icode is not None and icode < len(row) else "")
    if problems:
        raise ConfigError(problems)
    return np.asarray(xs), np.asarray(ys), np.asarray(zs), codes, None


def _read_las_points(path: Path, shown: str):
    import laspy

    try:
        las = laspy.read(str(path))
    except Exception as exc:   # laspy raises its own and OS errors, and lazrs' for LAZ
        raise _problem(shown, f"laspy cannot read it as LAS/LAZ ({str(exc).splitlines()[0] if str(exc) else exc})") \
            from None
    ground = np.asarray(las.classification) == LAS_GROUND_CLASS
    if not ground.any():
        raise _problem(shown, f"has no ground points (class {LAS_GROUND_CLASS}) among its {len(ground)} points")
    try:
        crs = las.header.parse_crs()
    except Exception:   # noqa: BLE001 - a malformed VLR: treat as no CRS
        crs = None
    return (np.asarray(las.x)[ground], np.asarray(las.y)[ground], np.asarray(las.z)[ground],
            [""] * int(ground.sum()), crs)


def _breakline_segments(cfg, base_dir: Path, georef: Georef, world: bool):
    """Breakline vertices (x, y, z in site metres) and their segments, from a vector file."""
    path = _resolve(base_dir, cfg.breaklines)
    shown = str(path)
    if not path.is_file():
        raise _problem(shown, "no such file", key="site.ground.breaklines")
    lines = []
    if path.suffix.lower() == ".dxf":
        from ..io.dxf import read_dxf

        try:
            entities, _ = read_dxf(path)
        except ValueError as exc:
            raise _problem(shown, str(exc), key="site.ground.breaklines") from None
        lines = [(e.points, e.z) for e in entities if e.kind in ("line", "outline") and e.z is not None]
    else:
        from pyproj import CRS, Transformer

        from ..io.vector import layer_names, read_layer

        try:
            for layer in layer_names(path):
                features, crs_wkt = read_layer(path, layer)
                transformer = None
                layer_crs = CRS.from_user_input(crs_wkt) if crs_wkt and georef.crs and world else None
                if layer_crs is not None and not layer_crs.is_engineering and \
                        not same_crs(layer_crs, georef.horizontal_crs()):
                    if not cfg.reproject:
                        raise _problem(shown, f"layer {layer!r} is in {layer_crs.name}, the site in {georef.crs}; "
                                       "set site.ground.reproject: true to transform it", key="site.ground.breaklines")
                    transformer = Transformer.from_crs(layer_crs, georef.horizontal_crs(), always_xy=True)
                for f in features:
                    g = f.geometry
                    if g is not None and g.geom_type == "LineString" and g.has_z:
                        coords = np.asarray(g.coords)
                        if transformer is not None:
                            coords[:, 0], coords[:, 1] = transformer.transform(coords[:, 0], coords[:, 1])
                        lines.append(([tuple(c[:2]) for c in coords], [float(c[2]) for c in coords]))
        except ValueError as exc:
            raise _problem(shown, str(exc), key="site.ground.breaklines") from None
    if not lines:
        raise _problem(shown, "holds no 3D lines (breaklines need heights at their vertices)",
                       key="site.ground.breaklines")
    xs, ys, zs, segments = [], [], [], []
    for points, heights in lines:
        px = np.asarray([p[0] for p in points], dtype=np.float64)
        py = np.asarray([p[1] for p in points], dtype=np.float64)
        if world:
            px, py = georef.to_site(px, py)
        start = len(xs)
        xs.extend(px)
        ys.extend(py)
        zs.extend(float(h) for h in heights)
        segments.extend((start + k, start + k + 1) for k in range(len(points) - 1))
    return np.asarray(xs), np.asarray(ys), np.asarray(zs), segments


def _interpolate_tin(x, y, z, qx, qy, segments=None):
    """Heights at (qx, qy) on the linear TIN of the points (NaN outside their hull)."""
    if not segments:
        from scipy.interpolate import LinearNDInterpolator
        from scipy.spatial import Delaunay

        tin = Delaunay(np.column_stack([x, y]))
        return LinearNDInterpolator(tin, z, fill_value=np.nan)(qx, qy), len(tin.simplices)
    import pythoncdt
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    t = pythoncdt.Triangulation(pythoncdt.VertexInsertionOrder.AS_PROVIDED,
                                pythoncdt.IntersectingConstraintEdges.TRY_RESOLVE, 0.0)
    t.insert_vertices([pythoncdt.V2d(float(a), float(b)) for a, b in zip(x, y)])
    t.insert_edges([pythoncdt.Edge(int(i), int(j)) for i, j in segments])
    t.erase_super_triangle()
    vertices = t.vertices
    if len(vertices) != len(x):       # intersecting breaklines added vertices: heights interpolated there
        from scipy.interpolate import LinearNDInterpolator

        extra = np.asarray([(v.x, v.y) for v in vertices[len(x):]])
        z = np.concatenate([z, LinearNDInterpolator(np.column_stack([x, y]), z)(extra[:, 0], extra[:, 1])])
        x = np.concatenate([x, extra[:, 0]])
        y = np.concatenate([y, extra[:, 1]])
    triangles = np.asarray([tri.vertices for tri in t.triangles], dtype=np.int64)
    tri = Triangulation(x, y, triangles)
    values = LinearTriInterpolator(tri, z)(qx, qy)
    return np.ma.filled(values.astype(np.float64), np.nan), len(triangles)


def _sample_points(path: Path, shown: str, cfg, grid: SiteGrid, georef: Georef, x, y, base_dir: Path):
    from scipy.spatial import cKDTree

    las = path.suffix.lower() in (".las", ".laz")
    px, py, pz, codes, crs = _read_las_points(path, shown) if las else _read_csv_points(path, shown)
    world = (cfg.coordinates == "world") if cfg.coordinates else bool(georef.crs)
    if crs is not None and georef.crs and world and not same_crs(crs, georef.horizontal_crs()):
        if not cfg.reproject:
            raise _problem(shown, f"the points are in {crs.name}, the site in {georef.crs}; set "
                           "site.ground.reproject: true to transform them")
        from pyproj import Transformer

        px, py = Transformer.from_crs(crs, georef.horizontal_crs(), always_xy=True).transform(px, py)
    if len(px) < 3:
        raise _problem(shown, f"holds {len(px)} point(s); a TIN needs at least 3")
    if world:
        px, py = georef.to_site(px, py)
    segments = None
    if cfg.breaklines:
        bx, by, bz, segments = _breakline_segments(cfg, base_dir, georef, world)
        offset = len(px)
        px, py, pz = np.concatenate([px, bx]), np.concatenate([py, by]), np.concatenate([pz, bz])
        segments = [(i + offset, j + offset) for i, j in segments]
    # a repeated (x, y) has no place in a TIN: keep its first height
    _, first = np.unique(np.column_stack([px, py]), axis=0, return_index=True)
    keep = np.sort(first)
    if segments:
        remap = -np.ones(len(px), dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        order = {tuple(p): k for k, p in zip(keep, np.column_stack([px, py])[keep])}
        fixed = []
        for i, j in segments:
            a = remap[i] if remap[i] >= 0 else remap[order[(px[i], py[i])]]
            b = remap[j] if remap[j] >= 0 else remap[order[(px[j], py[j])]]
            if a != b:
                fixed.append((int(a), int(b)))
        segments = fixed
    px, py, pz = px[keep], py[keep], pz[keep]
    if len(px) < 3 or _collinear(px, py):
        raise _problem(shown, f"holds {len(px)} distinct point(s){' on one line' if len(px) >= 3 else ''}; a TIN "
                       "needs at least 3 points not on one line")
    values, triangles = _interpolate_tin(px, py, pz, x.ravel(), y.ravel(), segments)
    values = values.reshape(grid.shape)
    hull = ~np.isfinite(values)
    if hull.any():
        raise _problem(shown, f"the site's grid extends beyond the survey points' hull: {_where(grid, georef, hull)}; "
                       "survey the margin too, or shrink the grid")
    max_gap = cfg.max_gap_m if cfg.max_gap_m is not None else max(20.0, 20.0 * grid.cell_size_m)
    gap, _ = cKDTree(np.column_stack([px, py])).query(np.column_stack([x.ravel(), y.ravel()]))
    gap = gap.reshape(grid.shape)
    sparse = gap > max_gap
    if sparse.any():
        raise _problem(shown, f"the survey is too sparse for the {grid.cell_size_m:g} m grid: cells up to "
                       f"{gap.max():.1f} m from the nearest point (site.ground.max_gap_m = {max_gap:g} m) over "
                       f"{_where(grid, georef, sparse)}")
    return values, {"kind": "points", "points": int(len(px)), "triangles": int(triangles),
                    "breakline_segments": len(segments or ()), "largest_gap_m": float(gap.max()),
                    "codes": sorted({c for c in codes if c})}


def _collinear(x: np.ndarray, y: np.ndarray) -> bool:
    """Whether the points lie on one line (no triangle of positive area), to a micrometre."""
    # the smaller eigenvalue of the points' 2 × 2 scatter matrix, in closed form (no LAPACK)
    dx, dy = x - x.mean(), y - y.mean()
    sxx, syy, sxy = float((dx * dx).sum()), float((dy * dy).sum()), float((dx * dy).sum())
    half = 0.5 * (sxx + syy)
    smallest = half - np.hypot(0.5 * (sxx - syy), sxy)
    return bool(smallest <= 1e-12 * max(1.0, half))


def _resolve(base_dir: Path, name: str) -> Path:
    path = Path(name)
    return path if path.is_absolute() else Path(base_dir) / path


def boundary_grids(grid: SiteGrid, boundary) -> tuple[np.ndarray, np.ndarray]:
    """The cells inside ``boundary`` (by cell centre, even-odd rule) and each one's distance to
    the boundary's edge (m, 0 outside)."""
    from shapely import distance, points
    from shapely.geometry import Polygon

    from .rasterise import polygon_mask

    inside = polygon_mask(grid, boundary) > 0.5
    rows, cols = np.nonzero(inside)
    x, y = grid.cell_centre(rows, cols)
    edge = Polygon(boundary).exterior
    d = np.zeros(grid.shape)
    d[rows, cols] = distance(edge, points(x, y))
    return inside, d


def tie_in(proposed: np.ndarray, existing: np.ndarray, distance_m: np.ndarray, *, band_m: float,
           grade: float) -> np.ndarray:
    """The proposed ground tied into the existing one along the boundary.

    With o = proposed − existing the design's offset and d the distance inside the boundary,

        o' = clip(w(d)·o, −g·d, g·d),   w(d) = s(min(d / band, 1)),  s(t) = t²(3 − 2t)

    (smoothstep: the offset fades in over the band with no kink at either end; g the tie-in grade,
    so the cut or fill never rises faster than 1:(1/g) from the boundary). Outside the boundary
    d = 0 and the ground is the existing one exactly.

    Returns
    -------
    (rows, cols) float64 array
        existing + o'.
    """
    offset = proposed - existing
    if band_m > 0:
        t = np.minimum(distance_m / band_m, 1.0)
        offset = offset * (t * t * (3.0 - 2.0 * t))
    else:
        offset = np.where(distance_m > 0, offset, 0.0)
    limit = grade * distance_m
    return existing + np.clip(offset, -limit, limit)


def load_site_inputs(config, base_dir: str | Path) -> SiteInputs | None:
    """Read ``site.ground`` onto the grid and rasterise ``site.boundary``.

    Parameters
    ----------
    config : ProjectConfig
        A validated project.
    base_dir : str or Path
        The folder input paths are relative to.

    Returns
    -------
    SiteInputs or None
        None when the project has neither a ground file, a boundary nor a plan file.

    Raises
    ------
    ConfigError
        One line naming the file and what is wrong (see the module's docstring).
    """
    site = config.site
    if site.ground is None and site.boundary is None and site.plan is None:
        return None
    grid = SiteGrid.from_site(site)
    georef = Georef.from_site(site)
    inputs = SiteInputs()
    base_dir = Path(base_dir)
    if site.plan is not None:
        path = _resolve(base_dir, site.plan.file)
        inputs.files.append({"role": "plan", "file": site.plan.file, "sha256": file_digest(path)[1]})
    if site.boundary is not None:
        inputs.inside, inputs.distance_m = boundary_grids(grid, site.boundary)
    if site.ground is None:
        return inputs
    cfg = site.ground
    path = _resolve(base_dir, cfg.file)
    shown = str(path)
    if not path.is_file():
        raise _problem(shown, "no such file")
    kind = cfg.kind or ("points" if path.suffix.lower() in POINT_SUFFIXES else "raster")
    if kind == "raster" and cfg.breaklines:
        raise _problem(shown, "site.ground.breaklines apply to survey points (a TIN), not to a raster; remove "
                       "them or give the survey", key="site.ground.breaklines")
    x, y, e, n = _cell_centres_world(grid, georef)
    if kind == "raster":
        values, facts = _sample_raster(path, shown, cfg, grid, georef, x, y, e, n)
    else:
        values, facts = _sample_points(path, shown, cfg, grid, georef, x, y, base_dir)
    inputs.existing = np.ascontiguousarray(values, dtype=np.float64)
    inputs.files.append({"role": "ground", "file": cfg.file, "sha256": file_digest(path)[1]})
    if cfg.breaklines:
        inputs.files.append({"role": "breaklines", "file": cfg.breaklines,
                             "sha256": file_digest(_resolve(base_dir, cfg.breaklines))[1]})
    inputs.ground = {**facts, "height_m": {"min": float(values.min()), "max": float(values.max()),
                                           "mean": float(values.mean())}}
    return inputs
