"""Natural shorelines of a target fractal dimension (paper II.D, eq. (12)–(13)).

Displacing an outline's vertices by midpoint displacement cannot reach D ≥ 1.5 without the
curve crossing itself; a construction that is simple by design is a level set. The shoreline is
the outermost loop about the outline of

    F(x, y) = b(s(x, y) − w) + σ · B_H(x, y),      b(t) = sign(t) · max(|t| − w, 0),

s the signed distance to the outline (negative inside), B_H a midpoint field (eq. (12)) with
successive random additions, w narrowed where the outline is narrow. Within the band 0 < s < 2w
outside the outline the loop is a critical contour loop of B_H,
whose dimension is (3 − H)/2 for 0 ≤ H ≤ 1 (Kondev & Henley 1995) and, as B_H tends to white
noise for H < 0, the percolation hull's 7/4 (Sapoval, Rosso & Gouyet 1985); the ramp beyond
holds it near the outline. Without the band (the plain s + σB_H) the ramp picks the loop's side
at every scale above σ and D stays below about 1.5. H is iterated until the measured D (box
counting on the vector shoreline, eq. (13)) is within tolerance; ``fit_shoreline`` widens the
band and tries other realisations when it is not (docs/water.md). The contour of a continuous
field at a regular value is a simple closed curve; ``shapely`` confirms it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BOX_MIN_PX", "SHORELINE_PIXELS", "BOX_RANGE_PX", "DIMENSION_TOLERANCE", "MAX_BAND_SHARE",
           "MIN_OUTLINE_COVER", "CORE_SHARE", "BAND_SIGMA_SHARE", "DEFAULT_ROUGHNESS_SHARE", "ROUGHNESS_STEPS",
           "REALISATIONS", "FINE_DETAIL_ABOVE", "HURST_BRACKET", "FIELD_BLOCK_POINTS", "Shoreline",
           "polygon_area", "shoreline_dimension", "simple_part", "shoreline_detail", "band_profile",
           "fractal_shoreline", "fit_shoreline", "outline_cover", "basin_outline"]

#: lattice levels of the shoreline field: (2^L + 1)² points over the body's square, L chosen so
#: that the spacing is about the detail asked for (``shoreline_detail``), within these
MIN_LEVELS, MAX_LEVELS = 8, 11        # at least 257² points: box sizes 4, 8, 16, 32 px at the least
#: the vector shoreline is rasterised with its longer side over 2^L pixels (one per lattice
#: spacing) and counted in boxes of BOX_MIN_PX … 2^L / 8 pixels (powers of two): from one site
#: cell (half a cell on the finer lattice above D = 1.5) to an eighth of the body
BOX_MIN_PX = 4
SHORELINE_PIXELS = 1024
BOX_RANGE_PX = (4, 128)
DIMENSION_TOLERANCE = 0.05
#: the band's half-width w is at most this share of the outline's inradius, and w(x) of the deepest
#: interior point near x (arms and necks get a band in proportion)
MAX_BAND_SHARE = 0.6
#: ``fit_shoreline`` prefers a shoreline whose water covers at least this share of the outline
MIN_OUTLINE_COVER = 0.8
#: a disc of this share of the inradius about the outline's pole is always water
CORE_SHARE = 0.25
#: σ, the field's amplitude, is this share of w: how far the loop leaks beyond the band
BAND_SIGMA_SHARE = 0.5
#: default roughness_m: this share of the outline's equivalent radius √(area/π)
DEFAULT_ROUGHNESS_SHARE = 0.2
#: with the default roughness, a target not reached is tried again with the band this many times wider
ROUGHNESS_STEPS = (1.0, 1.6, 2.5)
#: then this many realisations of the field at the widest band
REALISATIONS = 3
#: targets above this get a lattice twice as fine (``shoreline_detail``)
FINE_DETAIL_ABOVE = 1.5
#: H is searched in this bracket: below 0 the field is no longer fBm and tends to white noise
HURST_BRACKET = (-3.0, 0.98)
#: the shoreline field is composed in blocks of rows of about this many lattice points, so its
#: temporaries stay a few hundred KiB on any lattice
FIELD_BLOCK_POINTS = 1 << 15


@dataclass
class Shoreline:
    polygon: np.ndarray          # (n, 2) site metres, counter-clockwise, not closed
    hurst: float                 # H of the fBm field that made it
    dimension: float             # measured, eq. (13)
    r2: float
    iterations: int
    history: list = field(default_factory=list)     # [(H, D)] tried
    box_px: tuple = BOX_RANGE_PX
    pixels: int = SHORELINE_PIXELS
    pixel_m: float = 0.0
    half_width_m: float = 0.0    # w, the band's half-width
    sigma_m: float = 0.0         # σ, the field's amplitude
    realisation: int = 0         # which realisation of the field ``fit_shoreline`` kept (0: the first)
    roughness_m: float = 0.0     # the roughness asked for (before the band's clamp)
    outline_cover: float = 1.0   # share of the outline's area under water (``fit_shoreline`` measures it)

    @property
    def area_m2(self) -> float:
        return abs(polygon_area(self.polygon))

    @property
    def perimeter_m(self) -> float:
        closed = np.vstack([self.polygon, self.polygon[:1]])
        return float(np.hypot(*np.diff(closed, axis=0).T).sum())


def _extent(polygon: np.ndarray) -> float:
    """The longer side of the polygon's bounding box: what ``shoreline_dimension`` draws over its pixels."""
    return float(max(np.ptp(polygon[:, 0]), np.ptp(polygon[:, 1]), 1e-12))


def polygon_area(xy: np.ndarray) -> float:
    """Signed shoelace area (positive counter-clockwise).

    Parameters
    ----------
    xy : (n, 2) float array
        Polygon vertices (x, y), not closed (the last vertex joins the first); site metres.

    Returns
    -------
    float
        Signed area in m² (the square of ``xy``'s unit): positive for a counter-clockwise polygon,
        negative for a clockwise one.

    Notes
    -----
    The shoelace formula, A = ½ Σᵢ (xᵢ·yᵢ₊₁ − yᵢ·xᵢ₊₁) with cyclic indices, summed as element-wise
    products and NumPy's pairwise sum (not ``np.dot``), so the bits do not depend on the CPU.
    """
    x, y = xy[:, 0], xy[:, 1]
    # element-wise products and NumPy's pairwise sum, not np.dot: BLAS's dot kernel (picked by
    # processor) sums in another order on another CPU, and the area steers the shoreline's fit
    return 0.5 * float(np.sum(x * np.roll(y, -1)) - np.sum(y * np.roll(x, -1)))


def shoreline_dimension(polygon: np.ndarray, *, pixels: int = SHORELINE_PIXELS,
                        box_px: tuple[int, int] = BOX_RANGE_PX) -> tuple[float, float]:
    """(D, R²) of a closed polyline by box counting (eq. (13)).

    Parameters
    ----------
    polygon : (n, 2) float array
        Vertices (x, y) of the closed polyline, not closed (the last vertex joins the first); site metres.
    pixels : int, optional
        Side of the square image in pixels; the polyline's longer side spans it.
    box_px : (int, int), optional
        Smallest and largest box edge in pixels; the boxes are the powers of two between them.

    Returns
    -------
    dimension : float
        D, the box-counting dimension.
    r2 : float
        R² of the box-counting fit.

    Notes
    -----
    Eq. (13): the polyline is drawn as 1-pixel lines with its longer side across ``pixels`` and
    counted in boxes of ``box_px[0]`` … ``box_px[1]`` pixels (powers of two), by
    :func:`fractscape.analysis.dimension.segments_box_dimension`.
    """
    from ..analysis.dimension import segments_box_dimension

    closed = np.vstack([polygon, polygon[:1]])
    sizes = [2 ** k for k in range(int(math.log2(box_px[0])), int(math.log2(box_px[1])) + 1)]
    result = segments_box_dimension(closed[:-1, 0], closed[:-1, 1], closed[1:, 0], closed[1:, 1], pixels=pixels,
                                    sizes=sizes)
    return float(result.dimension), float(result.r2)


def _square_frame(outline: np.ndarray, margin_m: float, levels: int):
    """Origin (x0, y0), spacing and point count n of a (2^L + 1)² lattice around the outline."""
    lo = outline.min(axis=0) - margin_m
    hi = outline.max(axis=0) + margin_m
    side = float(max(hi - lo))
    n = (1 << levels) + 1
    centre = 0.5 * (lo + hi)
    spacing = side / n
    return centre - 0.5 * side, spacing, n


def _outer_contour(xs, ys, field_values, inside_point) -> np.ndarray | None:
    """The zero contour of ``field_values`` that encloses ``inside_point`` with the largest area
    (a new array, so the contour's other lines are freed)."""
    import contourpy
    from matplotlib.path import Path

    gen = contourpy.contour_generator(xs, ys, field_values, line_type="ChunkCombinedOffset", chunk_size=0)
    chunk_points, chunk_offsets = gen.lines(0.0)
    del gen                         # and with it the 2-D x and y lattices contourpy made of xs and ys
    points, offsets = chunk_points[0], chunk_offsets[0]
    if points is None or len(offsets) < 2:
        return None
    starts, ends = offsets[:-1], offsets[1:] - 1
    closed = np.all(points[starts] == points[ends], axis=1) & (ends - starts >= 4)
    # shoelace areas of every line at once: Σ x_i·y_{i+1} − x_{i+1}·y_i within each line
    cross = points[:-1, 0] * points[1:, 1] - points[1:, 0] * points[:-1, 1]
    cum = np.concatenate([[0.0], np.cumsum(cross)])
    del cross
    area = 0.5 * (cum[ends] - cum[starts])
    for k in np.argsort(-np.abs(area)):
        if not closed[k]:
            continue
        ring = points[starts[k]:ends[k]]
        if Path(ring).contains_point(inside_point):
            return ring.copy() if area[k] > 0 else ring[::-1].copy()
    return None


def _outer_loop(xs, ys, field_values, inside_point) -> np.ndarray | None:
    """What ``_outer_contour`` gives for the lattice ``field_values`` (point (i, j) at (xs[j], ys[i])),
    traced line by line (``kernels.contour``).

    If the quads about ``inside_point`` have every corner below 0, no line passes them, so a loop
    that encloses the point encloses the north-west corner (row, col) of the quad holding it, and
    it meets the row east of there, the border being above, where it crosses an edge of the row (no
    point of the row being exactly 0, the line meets the row nowhere else). Of the lines crossing
    there the largest enclosing the point is the answer, as ``_outer_contour`` picks it among all.
    Only those lines are traced, on the lattice itself; otherwise (or if none encloses the point)
    the whole level set is contoured, as ``_outer_contour`` does, on ``_wet_window``.
    """
    from matplotlib.path import Path

    from ..kernels.contour import level_lines_through_row

    spacing = xs[1] - xs[0]
    col = min(max(int(math.floor((inside_point[0] - xs[0]) / spacing)), 0), xs.size - 2)
    row = min(max(int(math.floor((ys[0] - inside_point[1]) / spacing)), 0), ys.size - 2)
    about = field_values[max(row - 1, 0):row + 3, max(col - 1, 0):col + 3]
    if np.all(about < 0.0) and not np.any(field_values[row, col:] == 0.0):
        try:
            lines = list(level_lines_through_row(field_values, xs, ys, row, col))
        except ValueError:                           # a border not dry: cannot happen with _compose_field
            lines = []
        for k in sorted(range(len(lines)), key=lambda k: -abs(lines[k][1])):
            line, area = lines[k]
            ring = line[:-1]                          # a view: only this line's array lives on
            if len(ring) >= 4 and Path(ring).contains_point(inside_point):
                return ring if area > 0 else ring[::-1].copy()
    window = _wet_window(field_values)
    if window is None:
        return None
    rows, cols = window
    return _outer_contour(xs[cols], ys[rows], field_values[rows, cols], inside_point)


def _wet_window(field_values: np.ndarray) -> tuple[slice, slice] | None:
    """(rows, cols): the smallest window of the lattice holding every point with F ≤ 0 and one
    point more on each side, or None if there is none.

    Outside it F > 0, so no quad there has a contour; contourpy visits quads row by row and traces
    each line from its first quad, so contouring the window gives the same lines, point for point
    and in the same order, as contouring the lattice (tested), on a smaller lattice.
    """
    wet = field_values <= 0.0
    rows = np.flatnonzero(wet.any(axis=1))
    cols = np.flatnonzero(wet.any(axis=0))
    if rows.size == 0:
        return None
    n_rows, n_cols = field_values.shape
    return (slice(max(int(rows[0]) - 1, 0), min(int(rows[-1]) + 2, n_rows)),
            slice(max(int(cols[0]) - 1, 0), min(int(cols[-1]) + 2, n_cols)))


def simple_part(ring: np.ndarray) -> np.ndarray | None:
    """The exterior of the largest valid polygon in ``ring`` (counter-clockwise), or None.

    Parameters
    ----------
    ring : (n, 2) float array
        Vertices (x, y) of a ring, not closed, that may touch or cross itself; site metres.

    Returns
    -------
    (m, 2) float64 array or None
        The exterior, not closed and counter-clockwise, of the largest-area polygon that
        ``shapely.make_valid`` makes of ``ring``; None if it makes no polygon of positive area or
        that exterior is not simple.
    """
    import shapely

    fixed = shapely.make_valid(shapely.Polygon(ring))
    parts = [g for g in getattr(fixed, "geoms", [fixed]) if isinstance(g, shapely.Polygon) and g.area > 0]
    if not parts:
        return None
    exterior = np.asarray(max(parts, key=lambda g: g.area).exterior.coords)[:-1]
    if not shapely.LinearRing(exterior).is_simple:
        return None
    return exterior if polygon_area(exterior) > 0 else exterior[::-1]


def shoreline_detail(dimension: float, cell_size_m: float) -> float:
    """The lattice spacing asked of the shoreline field.

    Parameters
    ----------
    dimension : float
        Target box dimension D of the shoreline.
    cell_size_m : float
        Cell edge of the site grid in metres.

    Returns
    -------
    float
        Spacing in metres: a quarter of the site's cell, an eighth for targets above
        ``FINE_DETAIL_ABOVE`` (1.5).

    Notes
    -----
    A critical loop needs more scales below the band to show D near 7/4, hence the finer lattice
    above 1.5.
    """
    return cell_size_m / (8.0 if dimension > FINE_DETAIL_ABOVE else 4.0)


def band_profile(signed: np.ndarray, half_width_m: float | np.ndarray, *,
                 out: np.ndarray | None = None) -> np.ndarray:
    """b(t) = sign(t)·max(|t| − w, 0): zero within ``half_width_m`` of t = 0, a slope of 1 beyond it.

    Parameters
    ----------
    signed : float or integer array
        t in metres (in the shoreline field, t = s − w); integer input works too.
    half_width_m : float or float array
        w in metres: a number, or a grid of ``signed``'s shape.
    out : float64 array, optional
        Where the result is written (``signed`` itself may be).

    Returns
    -------
    float64 array of ``signed``'s shape
        b(t) in metres; ``out`` when given.

    Notes
    -----
    b is the ramp of the shoreline field F = b(s − w) + σ·B_H (module docstring): flat across the
    critical band, so there F is the fBm field alone.
    """
    magnitude = np.abs(signed, dtype=np.float64)      # a new array: integer input works too
    magnitude -= half_width_m
    np.maximum(magnitude, 0.0, out=magnitude)
    return np.multiply(np.sign(signed, out=out), magnitude, out=out)


@dataclass(frozen=True)
class _FieldFrame:
    """What the shoreline field F needs besides B_H: the lattice (point (i, j) at x = xs[j],
    y = ys[i], row 0 north), the outline in lattice metres (origin at the lattice's south-west
    corner), the band, the wet core and the edges."""
    origin: tuple                    # (x0, y0), the lattice's south-west corner, site metres
    outline_local: list              # [(x, y)] metres from (x0, y0)
    spacing: float
    xs: np.ndarray                   # (n,) site metres
    ys: np.ndarray                   # (n,) site metres, falling
    half_width_m: float              # w before it narrows
    reach_m: float                   # how far from x the deepest interior point is looked for
    pole: np.ndarray                 # (2,) the wet core's centre
    core_radius_m: float
    site_size_m: tuple
    edge_margin_m: float


def _nearest_edges(frame: _FieldFrame) -> np.ndarray:
    """s on the lattice, packed: the outline's nearest edge and the inside test per point
    (``kernels.polygon.polygon_nearest_edges``, a byte a point for outlines of up to 128 vertices),
    from which ``_signed_block`` recomputes s with the same bits on any block."""
    from ..kernels.polygon import polygon_nearest_edges

    n = frame.xs.size
    return polygon_nearest_edges((n, n), frame.spacing, frame.outline_local)


def _signed_block(edges: np.ndarray, frame: _FieldFrame, rows: slice, cols: slice, out: np.ndarray) -> np.ndarray:
    """s, the distance to the outline (negative inside), on the block (rows, cols) of the lattice."""
    from ..kernels.polygon import polygon_signed_distance

    return polygon_signed_distance(edges[rows, cols], frame.spacing, frame.outline_local, rows_total=frame.xs.size,
                                   origin=(rows.start or 0, cols.start or 0), out=out)


def _deepest_by_column(edges: np.ndarray, frame: _FieldFrame) -> tuple[int, np.ndarray] | None:
    """(c0, M): the first pass of the deepest interior point within ``reach_m`` of x, the largest
    depth max(−s, 0) over ±reach_m along each column, on the columns c0 … that hold the outline
    (zero elsewhere); None if no point lies inside.

    scipy's maximum filter, one axis at a time as its separable ``maximum_filter`` runs it;
    ``_band_rows`` takes the second pass a block of rows at a time. Both passes are maxima, so any
    split gives the whole lattice's bits.
    """
    from scipy.ndimage import maximum_filter1d

    cols = np.flatnonzero(np.bitwise_or.reduce(edges & 1, axis=0))
    if cols.size == 0:
        return None
    c0, c1 = int(cols[0]), int(cols[-1]) + 1
    depth = np.empty((edges.shape[0], c1 - c0))
    rows = max(1, FIELD_BLOCK_POINTS // depth.shape[1])
    for r0 in range(0, depth.shape[0], rows):
        s = _signed_block(edges, frame, slice(r0, r0 + rows), slice(c0, c1), depth[r0:r0 + rows])
        np.negative(s, out=s)
        np.copyto(s, 0.0, where=s <= 0.0)           # the depth inside the outline, +0 elsewhere
    size = 2 * int(math.ceil(frame.reach_m / frame.spacing)) + 1
    # each 1-D pass reads a line before writing it, so filtering onto itself is safe (no copy)
    maximum_filter1d(depth, size, axis=0, output=depth, mode="constant", cval=0.0)
    return c0, depth


def _band_rows(deepest: tuple[int, np.ndarray] | None, rows: slice, frame: _FieldFrame, out: np.ndarray) -> np.ndarray:
    """w(x) on a block of rows of the lattice, float64: w(x) = min(w, 0.6 · the deepest interior point
    within ``reach_m`` of x), so the band narrows where the outline does and stays in proportion to
    an arm or a neck. ``deepest`` is ``_deepest_by_column``'s."""
    from scipy.ndimage import maximum_filter1d

    out[:] = 0.0
    if deepest is not None:
        c0, columns = deepest
        out[:, c0:c0 + columns.shape[1]] = columns[rows]
        size = 2 * int(math.ceil(frame.reach_m / frame.spacing)) + 1
        maximum_filter1d(out, size, axis=1, output=out, mode="constant", cval=0.0)
    out *= MAX_BAND_SHARE
    np.minimum(out, frame.half_width_m, out=out)
    return out


def _compose_field(field_values: np.ndarray, edges: np.ndarray, frame: _FieldFrame, deepest=None) -> None:
    """F = b(s − w(x)) + σ(x)·B_H over ``field_values`` (B_H of unit deviation, in place; s from the
    nearest-edge codes ``edges``), then F ≤ |x − pole| − the core's radius (a wet core, so some loop
    always encloses the pole) and F ≥ −(the distance to the site's edge less ``edge_margin_m``, or to
    the lattice's border less one spacing): dry there, so the shoreline stays on the site and is
    always a closed loop. Composed a block of rows at a time, s and w(x) included, so no lattice but
    B_H's, and the column pass of w(x) over the outline's columns (``deepest``, made here if not
    given), is held.

    The band lies outside the outline, s in [0, 2w(x)]: at the critical level half of a band is
    dry, so a band about the outline dried arms and necks (docs/water.md); outside, the outline is
    the water's least extent.

    Every point gets the bits the formula has on the whole lattice at once (tested): the edges'
    distance is min(a column's term, a row's term), each rounded as in the whole, since rounding is
    monotone; and hypot, the costliest step, is taken only on rows where some F exceeds
    max(|Δx|, |Δy|) − the core's radius − one spacing, below which the core cannot bind.
    """
    if deepest is None:
        deepest = _deepest_by_column(edges, frame)
    (x0, y0), spacing, pole = frame.origin, frame.spacing, frame.pole
    n = frame.xs.size
    side_m = n * spacing
    width, depth = frame.site_size_m
    gx, gy = frame.xs[None, :], frame.ys[:, None]
    core_x, core_y = gx - pole[0], gy - pole[1]
    core_floor_x, core_floor_y = np.abs(core_x), np.abs(core_y)
    core_reach = frame.core_radius_m + spacing
    dry_x = -np.minimum(np.minimum(gx, width - gx) - frame.edge_margin_m,
                        np.minimum(gx - x0, x0 + side_m - gx) - spacing)
    dry_y = -np.minimum(np.minimum(gy, depth - gy) - frame.edge_margin_m,
                        np.minimum(gy - y0, y0 + side_m - gy) - spacing)
    rows = max(1, FIELD_BLOCK_POINTS // n)
    t, s_rows, w_rows = np.empty((rows, n)), np.empty((rows, n)), np.empty((rows, n))
    for r0 in range(0, n, rows):
        block = slice(r0, r0 + rows)
        f = field_values[block]
        t_ = t[:f.shape[0]]
        s = _signed_block(edges, frame, block, slice(0, n), s_rows[:f.shape[0]])
        w = _band_rows(deepest, block, frame, w_rows[:f.shape[0]])
        f *= np.multiply(w, BAND_SIGMA_SHARE, out=t_)                 # σ(x) = w(x)/2
        f += band_profile(np.subtract(s, w, out=t_), w, out=t_)       # the ramp b(s − w)
        np.maximum(core_floor_x, core_floor_y[block], out=t_)
        t_ -= core_reach
        near = np.flatnonzero((f > t_).any(axis=1))
        if near.size:
            core = np.hypot(core_x, core_y[block][near]) - frame.core_radius_m
            f[near] = np.minimum(f[near], core)
        np.maximum(f, dry_x, out=f)
        np.maximum(f, dry_y[block], out=f)


def fractal_shoreline(outline, *, dimension: float, roughness_m: float, seed: int, stream: int,
                      site_size_m: tuple[float, float], detail_m: float, edge_margin_m: float = 0.0,
                      form: str = "standard",
                      tolerance: float = DIMENSION_TOLERANCE, max_iterations: int = 12) -> Shoreline:
    """A simple closed shoreline around ``outline`` (site metres) with box dimension ≈ ``dimension``.

    Parameters
    ----------
    outline : (n, 2) array_like of float
        Vertices (x, y) of the outline in site metres, not closed.
    dimension : float
        Target box dimension D of the shoreline (eq. (13)).
    roughness_m : float
        w, the band's half-width in metres, clamped to ``MAX_BAND_SHARE`` (0.6) of the outline's
        inradius.
    seed, stream : int
        Seed and stream of the midpoint field B_H (:func:`fractscape.kernels.diamond_square.midpoint_fbm`).
    site_size_m : (float, float)
        (width, depth) of the site in metres.
    detail_m : float
        Lattice spacing asked for in metres (:func:`shoreline_detail`): the field's lattice has
        (2^L + 1)² points over the body's square, L chosen so that the spacing is about ``detail_m``,
        within ``MIN_LEVELS`` … ``MAX_LEVELS`` (8 … 11).
    edge_margin_m : float, optional
        The shoreline stays this far (and at least one lattice spacing) inside the site, in metres.
    form : {"standard", "paper"}, optional
        Midpoint displacement of B_H (``midpoint_fbm``'s ``form``).
    tolerance : float, optional
        How close the measured D should come to ``dimension`` (``DIMENSION_TOLERANCE``, 0.05).
    max_iterations : int, optional
        Most fields tried (values of H).

    Returns
    -------
    Shoreline
        The attempt whose D came closest to ``dimension``: its ``polygon`` ((n, 2) float64 array,
        site metres, counter-clockwise, not closed), the field's ``hurst``, the measured ``dimension``
        and ``r2``, ``iterations`` (attempts that gave a loop), ``history`` [(H, D)], the box range
        ``box_px`` and image size ``pixels`` of the measure, ``pixel_m``, the band's ``half_width_m``
        (w), ``sigma_m`` (σ) and the ``roughness_m`` asked for.

    Raises
    ------
    ValueError
        If no closed shoreline around the outline exists (an outline too small for its roughness).

    Notes
    -----
    The shoreline is the outermost loop around the outline of {F = 0},

        F(x, y) = b(s(x, y) − w(x)) + σ(x) · B_H(x, y),   b(t) = sign(t)·max(|t| − w(x), 0),

    s the signed distance to the outline (negative inside), w = ``roughness_m``: F is the fBm
    field alone in the band 0 < s < 2w(x) outside the outline, w(x) narrowed where the outline is
    narrow (at most 0.6 of the deepest interior point within the band's reach, so an arm or a neck
    gets a band in proportion), σ(x) = w(x)/2, and B_H a midpoint field (eq. (12)) with successive
    random additions, unit standard deviation. Inside the band the loop is a critical contour loop
    of B_H: D = (3 − H)/2 for 0 ≤ H ≤ 1 (Kondev & Henley 1995), and for H < 0, as B_H tends to
    white noise, the hull of critical percolation, D → 7/4 (Sapoval, Rosso & Gouyet 1985); inside
    the outline and beyond the band the ramp holds it, so the water covers the outline and the
    shoreline lies within about 2w + 2σ of it. H is iterated (from H = 3 − 2D, secant steps inside a
    bracket [−3, 0.98]) until the measured D (eq. (13), box counting on the vector shoreline drawn
    over 2^L pixels) is within ``tolerance`` (the search stops at 0.4 · ``tolerance``), or stops
    rising (docs/water.md). A loop that touches itself at a lattice saddle is replaced by its
    largest simple part (:func:`simple_part`).

    The shoreline stays ``edge_margin_m`` (and at least one lattice spacing) inside the site
    (``site_size_m`` = width, depth).
    """
    import shapely

    from ..kernels.diamond_square import midpoint_fbm
    from ..kernels.moments import standard_deviation

    outline = np.asarray(outline, dtype=np.float64)
    shape_outline = shapely.Polygon(outline)
    pole, inradius = _pole(shape_outline)
    half_width = min(float(roughness_m), MAX_BAND_SHARE * inradius)
    sigma = BAND_SIGMA_SHARE * half_width
    margin = 2.0 * half_width + 3.0 * sigma + 1e-9         # the band lies outside, 2w wide
    side = float(max(outline.max(axis=0) - outline.min(axis=0))) + 2 * margin
    # the field resolves ``detail_m``: the shoreline's detail is what the lattice sees
    levels = int(min(MAX_LEVELS, max(MIN_LEVELS, math.ceil(math.log2(side / detail_m)))))
    (x0, y0), spacing, n = _square_frame(outline, margin, levels)
    pixels = 1 << levels
    box_px = (BOX_MIN_PX, max(2 * BOX_MIN_PX, pixels // 8))
    xs = x0 + (np.arange(n) + 0.5) * spacing
    ys = y0 + n * spacing - (np.arange(n) + 0.5) * spacing           # row 0 north
    frame = _FieldFrame(origin=(x0, y0), outline_local=[tuple(p) for p in outline - [x0, y0]], spacing=spacing,
                        xs=xs, ys=ys, half_width_m=half_width, reach_m=2.0 * half_width + 3.0 * sigma, pole=pole,
                        core_radius_m=CORE_SHARE * inradius, site_size_m=site_size_m, edge_margin_m=edge_margin_m)

    # s is found once for every H, packed as each point's nearest edge and inside bit (a byte a
    # point, where s itself takes 8; the polygon kernel again would cost a sixth of each attempt),
    # and so is the first pass of w(x) over the outline's columns: each field then recomputes s,
    # and w(x), a block of rows at a time
    edges = _nearest_edges(frame)
    deepest = _deepest_by_column(edges, frame)

    def attempt(hurst: float):
        b = midpoint_fbm(levels, hurst=hurst, seed=seed, stream=stream, form=form, additions=True)
        b -= b.mean()
        b *= 1.0 / (standard_deviation(b) or 1.0)         # np.std's bits, without its copy of b
        _compose_field(b, edges, frame, deepest)
        ring = _outer_loop(xs, ys, b, pole)
        del b
        if ring is None:
            return None, float("nan"), float("nan")
        if not shapely.Polygon(ring).is_valid:
            # the loop touches itself where the contour passes a lattice saddle: keep the largest
            # simple part (shapely's make_valid splits it at the touching points)
            ring = simple_part(ring)
            if ring is None:
                return None, float("nan"), float("nan")
        d, r2 = shoreline_dimension(ring, pixels=pixels, box_px=box_px)
        return ring, d, r2

    history = []
    best = None
    lo_h, hi_h = HURST_BRACKET                 # D(H) falls as H rises
    h = min(hi_h, max(lo_h, 3.0 - 2.0 * dimension))     # a critical contour loop: D = (3 − H)/2
    prev = None
    for _ in range(max_iterations):
        ring, d, r2 = attempt(h)
        if ring is None:
            h = 0.5 * (h + hi_h)             # no usable loop at this H: try a smoother field
            continue
        history.append((h, d))
        if best is None or abs(d - dimension) < abs(best[2] - dimension):
            best = (ring, h, d, r2)
        del ring                              # not held through the next attempt unless it is the best
        if abs(d - dimension) <= 0.4 * tolerance:
            break
        if len(history) >= 3 and max(x[1] for x in history[-3:]) - min(x[1] for x in history[-3:]) < 0.01:
            break                     # saturated: the construction reaches no further (docs/water.md)
        if d > dimension:
            lo_h = max(lo_h, h)
        else:
            hi_h = min(hi_h, h)
        step = None
        if prev is not None and prev[1] != d:
            step = h - (d - dimension) * (h - prev[0]) / (d - prev[1])       # secant
        prev = (h, d)
        h_next = step if step is not None and lo_h < step < hi_h else 0.5 * (lo_h + hi_h)
        if abs(h_next - h) < 1e-4:
            break
        h = h_next
    if best is None:
        raise ValueError("no closed shoreline encloses the outline; lower roughness_m or enlarge the outline")
    ring, h, d, r2 = best
    return Shoreline(polygon=ring, hurst=h, dimension=d, r2=r2, iterations=len(history), history=history,
                     box_px=box_px, pixels=pixels, pixel_m=_extent(ring) / (pixels - 1),
                     half_width_m=half_width, sigma_m=sigma, roughness_m=float(roughness_m))


def fit_shoreline(outline, *, dimension: float, roughness_m: float | None, seed: int, stream: int,
                  site_size_m: tuple[float, float], cell_size_m: float, edge_margin_m: float = 0.0,
                  form: str = "standard", tolerance: float = DIMENSION_TOLERANCE) -> Shoreline:
    """``fractal_shoreline`` on a lattice of ``shoreline_detail`` for a site cell, as the water stage uses it.

    Parameters
    ----------
    outline : (n, 2) array_like of float
        Vertices (x, y) of the outline in site metres, not closed.
    dimension : float
        Target box dimension D of the shoreline (eq. (13)).
    roughness_m : float or None
        w, the band's half-width in metres; None: chosen and widened as described below.
    seed, stream : int
        Seed and stream of the field; realisation k > 0 uses ``derive_seed(seed, k)``.
    site_size_m : (float, float)
        (width, depth) of the site in metres.
    cell_size_m : float
        Cell edge of the site grid in metres; the lattice spacing is
        ``shoreline_detail(dimension, cell_size_m)``.
    edge_margin_m : float, optional
        The shoreline stays this far (and at least one lattice spacing) inside the site, in metres.
    form : {"standard", "paper"}, optional
        Midpoint displacement of the field.
    tolerance : float, optional
        How close the measured D should come to ``dimension``.

    Returns
    -------
    Shoreline
        The best shoreline found, with its ``realisation`` and ``outline_cover`` set: one whose water
        covers ``MIN_OUTLINE_COVER`` of the outline beats one that does not, then the nearer D wins.

    Raises
    ------
    ValueError
        As :func:`fractal_shoreline`, if no closed shoreline around the outline exists.

    Notes
    -----
    With ``roughness_m`` None the band starts at DEFAULT_ROUGHNESS_SHARE of the outline's equivalent
    radius √(area/π); a target not met is tried again with the band widened (ROUGHNESS_STEPS; widths
    that the inradius cap makes equal are tried once), then with other realisations of the field at
    the widest (REALISATIONS: D scatters by about ±0.03 between them), keeping the closest. A given
    ``roughness_m`` is used as it is, once. The tries stop at the first shoreline that covers
    ``MIN_OUTLINE_COVER`` of the outline and whose D is within ``tolerance`` of the target or above it.
    """
    from .._rng import derive_seed

    import shapely

    outline = np.asarray(outline, dtype=np.float64)
    if roughness_m is None:
        base = DEFAULT_ROUGHNESS_SHARE * math.sqrt(abs(polygon_area(outline)) / math.pi)
        # widths the inradius cap makes equal are tried once
        cap = MAX_BAND_SHARE * _pole(shapely.Polygon(outline))[1]
        widths = sorted({min(base * f, cap) for f in ROUGHNESS_STEPS})
        steps = [(w / base, 0) for w in widths] + [(widths[-1] / base, k) for k in range(1, REALISATIONS)]
    else:
        base, steps = float(roughness_m), [(1.0, 0)]
    best = None
    for factor, realisation in steps:
        shore = fractal_shoreline(outline, dimension=dimension, roughness_m=base * factor,
                                  seed=seed if realisation == 0 else derive_seed(seed, realisation), stream=stream,
                                  site_size_m=site_size_m, detail_m=shoreline_detail(dimension, cell_size_m),
                                  edge_margin_m=edge_margin_m, form=form, tolerance=tolerance)
        shore.realisation = realisation
        shore.outline_cover = outline_cover(shore.polygon, outline)
        if best is None or _closer(shore, best, dimension):
            best = shore
        if shore.outline_cover >= MIN_OUTLINE_COVER and (abs(shore.dimension - dimension) <= tolerance
                                                         or shore.dimension > dimension):
            break
    return best


def _closer(a: Shoreline, b: Shoreline, dimension: float) -> bool:
    """Whether shoreline ``a`` is a better answer than ``b``: one that keeps MIN_OUTLINE_COVER of the
    outline beats one that does not, then the nearer dimension wins."""
    a_ok, b_ok = a.outline_cover >= MIN_OUTLINE_COVER, b.outline_cover >= MIN_OUTLINE_COVER
    if a_ok != b_ok:
        return a_ok
    return abs(a.dimension - dimension) < abs(b.dimension - dimension)


def outline_cover(ring: np.ndarray, outline: np.ndarray) -> float:
    """The share of the outline's area that the shoreline's water covers.

    Parameters
    ----------
    ring : (n, 2) float array
        Vertices (x, y) of the shoreline in site metres, not closed.
    outline : (m, 2) float array
        Vertices (x, y) of the outline in site metres, not closed; made valid
        (``shapely.make_valid``) if it is not.

    Returns
    -------
    float
        Area(shoreline ∩ outline) / area(outline), in [0, 1].
    """
    import shapely

    o = shapely.Polygon(outline)
    if not o.is_valid:
        o = shapely.make_valid(o)
    return float(shapely.Polygon(ring).intersection(o).area / max(o.area, 1e-12))


def _pole(polygon) -> tuple[np.ndarray, float]:
    """The centre and radius of the largest disc inside ``polygon`` (shapely's pole of inaccessibility)."""
    from shapely.ops import polylabel

    pole = polylabel(polygon, tolerance=max(1e-3, 0.01 * math.sqrt(polygon.area)))
    return np.asarray(pole.coords[0]), float(polygon.exterior.distance(pole))


def basin_outline(height: np.ndarray, cell_size_m: float, area_m2: float, *, margin_m: float,
                  avoid: np.ndarray | None = None, vertices: int = 48) -> np.ndarray:
    """A round outline of ``area_m2`` at the lowest ground.

    Parameters
    ----------
    height : (rows, cols) float array
        Terrain height in metres at cell centres, row 0 north.
    cell_size_m : float
        Cell edge in metres.
    area_m2 : float
        Area of the outline in m²; its radius is √(area_m2/π).
    margin_m : float
        The outline is kept this far (m) plus its radius from the site's edges and from ``avoid``.
    avoid : (rows, cols) bool array, optional
        Cells to keep away from (other water).
    vertices : int, optional
        Vertices of the outline.

    Returns
    -------
    (vertices, 2) float64 array
        The outline's vertices (x, y) in site metres, counter-clockwise, not closed: a circle about
        the centre of the chosen cell.

    Notes
    -----
    The centre is the minimum of the terrain smoothed over the basin's radius (a Gaussian filter of
    σ = max(1, ½ · radius / cell) cells), among the cells kept ``margin_m`` plus the radius from the
    site's edges and from the cells of ``avoid`` where it fits; on flat ground ties go to the cell
    nearest the middle of the site. A site too small for that distance gets its centre cell.
    """
    from scipy.ndimage import distance_transform_edt, gaussian_filter

    rows, cols = height.shape
    radius = math.sqrt(area_m2 / math.pi)
    smooth = gaussian_filter(height, sigma=max(1.0, 0.5 * radius / cell_size_m), mode="nearest")
    keep = (radius + margin_m) / cell_size_m
    if avoid is not None and avoid.any():
        smooth = np.where(distance_transform_edt(~avoid) <= keep, np.inf, smooth)
    r0, r1 = int(math.ceil(keep)), rows - int(math.ceil(keep))
    c0, c1 = int(math.ceil(keep)), cols - int(math.ceil(keep))
    if r0 >= r1 or c0 >= c1:                    # the site is too small: centre it
        r, c = rows // 2, cols // 2
    else:
        window = smooth[r0:r1, c0:c1]
        wr, wc = np.mgrid[0:window.shape[0], 0:window.shape[1]]
        # on flat ground, ties go to the middle of the site rather than its north-west corner
        off_centre = np.hypot(wr + r0 - rows / 2, wc + c0 - cols / 2)
        key = np.where(np.isfinite(window), window, np.inf)
        best = np.flatnonzero(key <= key.min() + 1e-9)
        pick = best[np.argmin(off_centre.ravel()[best])]
        r, c = np.unravel_index(int(pick), window.shape)
        r, c = r + r0, c + c0
    x = (c + 0.5) * cell_size_m
    y = (rows - r - 0.5) * cell_size_m
    t = np.linspace(0.0, 2.0 * math.pi, vertices, endpoint=False)
    return np.stack([x + radius * np.cos(t), y + radius * np.sin(t)], axis=1)
