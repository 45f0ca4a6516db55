"""preview.png: a site plan (or, without zones, a hillshaded elevation map) with a colour bar, and
the slope classes with their shares, side by side on axes in site metres (x east, y north).

Drawn with Pillow and NumPy, not Matplotlib: the figure has a fixed geometry (every box's size is
known from the site's size and the fonts' metrics), so nothing needs a layout engine or a trial
draw. Vector layers (zones, hatches, water, buildings, canopies, outlines, the boundary) are
drawn on the map at twice its pixel size and reduced by a 2 × 2 box filter, which antialiases
them; text is FreeType's (DejaVu Sans, the font Matplotlib ships). Community C's preview took
2.4 s in Matplotlib (constrained layout, legend placement, two measuring draws) and takes
about 0.15 s here (docs/performance.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..blocks import BLOCK_CELLS, row_slices

__all__ = ["ZONE_COLOURS", "GROUP_HATCHES", "PREVIEW_DETAIL", "PATH_COLOUR", "ZONE_FILL_ALPHA", "Preview",
           "render_preview", "write_preview"]

# Zone fills by function: Okabe–Ito orange, bluish green and reddish purple, told apart with
# every common colour-vision deficiency and away from the water blue.
ZONE_COLOURS = {"leisure": "#e69f00", "ecological": "#009e73", "social": "#cc79a7"}
# Hatches by population group (no hatch: everyone): dots, diagonals, crossed diagonals.
GROUP_HATCHES = {"children": "..", "elderly": "////", "youth": "xx"}
WATER_COLOUR, WATER_EDGE = "#3b7fb0", "#1d4766"
#: shorelines are drawn simplified to this share of the site's longer side (about a screen pixel):
#: a D = 1.7 shoreline's 86,000 vertices would otherwise draw its edge as a dark smudge
PREVIEW_DETAIL = 0.002
BUILDING_COLOUR, BUILDING_EDGE = "#8c8c8c", "#262626"
PATH_COLOUR = "#b9894a"
HARD_COLOUR, HARD_EDGE = "#e3ddd0", "#6b6358"
BOUNDARY_COLOUR = "#c0392b"             # the site boundary: dashed, as a red line on a plan
ZONE_FILL_ALPHA = 0.42
_LIGHTEN = 0.55          # share of white blended into the hillshade under a site plan
_NICE_LENGTHS = (1, 2, 2.5, 5)

#: pixels per typographic point (the figure is drawn at 150 dpi)
PT = 150.0 / 72.0
#: vector layers are drawn at this many times the map's pixel size, then box-filtered down
SUPERSAMPLE = 2
#: the map's largest size in pixels (width, height)
MAP_MAX_PX = (720, 960)
_HATCH_PITCH = 7.0 * PT   # pixels between hatch lines (and dots)


def _elevation_cmap(lighten: float = 0.0):
    from matplotlib import colormaps
    from matplotlib.colors import LinearSegmentedColormap

    # matplotlib's "terrain" without its blue (water) quarter: dry ground only.
    colours = colormaps["terrain"](np.linspace(0.25, 0.95, 256))
    colours[:, :3] = colours[:, :3] * (1.0 - lighten) + lighten
    return LinearSegmentedColormap.from_list("fractscape_ground", colours)


def _scale_length(width_m: float) -> float:
    """A round length (1, 2, 2.5, 5 × 10^k m) nearest a fifth of the site width."""
    target = width_m / 5.0
    candidates = [m * 10.0 ** k for k in range(-2, 7) for m in _NICE_LENGTHS]
    return min(candidates, key=lambda c: abs(np.log(c / target)))


def _tick_step(span: float, most: int = 9) -> float:
    """The smallest round step (1, 2, 2.5, 5 × 10^k) that puts at most ``most`` ticks on ``span``."""
    candidates = sorted(m * 10.0 ** k for k in range(-3, 7) for m in _NICE_LENGTHS)
    return next(c for c in candidates if span / c <= most - 1)


def _ticks(lo: float, hi: float, most: int = 9) -> list[float]:
    step = _tick_step(hi - lo, most)
    first = math.ceil(lo / step - 1e-9)
    return [k * step for k in range(first, int(math.floor(hi / step + 1e-9)) + 1)]


def _metres(value: float) -> str:
    return f"{value:g}"


def _zone_label(zone: dict) -> str:
    kind = zone["function"] + (f" · {zone['group']}" if zone.get("group") else "")
    return f"{zone['name']}\n({kind})"


#: the scale box's size and an entrance label's, as shares of the map (for choosing the box's corner)
_SCALE_BOX = (0.40, 0.17)
_ENTRANCE_LABEL = (0.20, 0.06)


def _scale_corner(width_m: float, depth_m: float, entrances) -> tuple[str, tuple[float, float]]:
    """The map corner for the scale box: the first of lower right, lower left, upper right, upper
    left whose box would cover no entrance or its label."""
    corners = [("lower right", (1.0, 0.0)), ("lower left", (0.0, 0.0)), ("upper right", (1.0, 1.0)),
               ("upper left", (0.0, 1.0))]

    def covered(corner) -> int:
        (cx, cy), (bw, bh) = corner[1], _SCALE_BOX
        x0, y0 = cx - bw if cx else 0.0, cy - bh if cy else 0.0
        hits = 0
        for _, x, y in entrances:
            px, py = x / width_m, y / depth_m
            lw, lh = _ENTRANCE_LABEL
            if px < x0 + bw and px + lw > x0 and py - 0.02 < y0 + bh and py + lh > y0:
                hits += 1
        return hits

    return min(corners, key=covered)


def _drawn_at(ring, tolerance: float):
    """``ring`` simplified (Douglas–Peucker, shapely) to ``tolerance`` for drawing.

    As a line, without topology preservation: 7× faster on a fractal shoreline than the polygon's
    topology-preserving simplification, and a drawing may cross itself by a pixel where a valid
    polygon could not."""
    import shapely

    ring = np.asarray(ring, dtype=float)
    closed = np.vstack([ring, ring[:1]])
    simple = shapely.LineString(closed).simplify(tolerance, preserve_topology=False)
    points = np.asarray(simple.coords)
    return points if len(points) >= 4 else ring


def _rgba_bytes(rgba) -> np.ndarray:
    """Float RGBA in [0, 1] as 8-bit, quantised as matplotlib quantises float images (v·255, truncated)."""
    return (np.asarray(rgba) * 255).astype(np.uint8)


def _shaded_relief_u8(height: np.ndarray, *, norm, vert_exag: float, cell_size_m: float, lighten: float,
                      block_cells: int = BLOCK_CELLS) -> np.ndarray:
    """The map's hillshaded elevation as (rows, cols, 4) uint8, lightened towards white by ``lighten``:
    the bytes of ``_rgba_bytes`` of matplotlib's ``LightSource(315, 45).shade(height, cmap, norm,
    vert_exag, dx, dy, blend_mode="soft")`` with its RGB lightened, made a block of rows at a time.

    The same operations as LightSource.hillshade, shade_normals and shade, on blocks of about
    ``block_cells`` cells: the gradient of each block with one halo row either side (np.gradient's
    central differences inside, its one-sided ones on the grid's edges), the normals' dot product per
    cell, then the contrast stretch over the whole grid's intensity (one float64 grid, kept), and the
    colour map, soft-light blend and lightening per block. Whole-grid float64 RGBA and normals are
    what made the preview's peak (tests/test_raster_blocks.py holds the bytes to matplotlib's).
    """
    from matplotlib.colors import LightSource

    light = LightSource(azdeg=315, altdeg=45)
    cmap = _elevation_cmap()
    direction = light.direction
    rows, cols = height.shape
    intensity = np.empty((rows, cols))
    for block in row_slices(rows, cols, block_cells):
        r0, r1 = block.start, block.stop
        h0, h1 = max(r0 - 1, 0), min(r1 + 1, rows)
        e_dy, e_dx = np.gradient(vert_exag * height[h0:h1], -cell_size_m, cell_size_m)
        normal = np.empty((r1 - r0, cols, 3))
        normal[..., 0] = -e_dx[r0 - h0:r1 - h0]
        normal[..., 1] = -e_dy[r0 - h0:r1 - h0]
        normal[..., 2] = 1
        magnitude = normal[..., 0, np.newaxis] ** 2          # as matplotlib's _vector_magnitude sums
        magnitude += normal[..., 1, np.newaxis] ** 2
        magnitude += normal[..., 2, np.newaxis] ** 2
        normal /= np.sqrt(magnitude, out=magnitude)
        intensity[r0:r1] = normal.dot(direction)            # 3-D · 1-D: one dot product per cell
    imin, imax = intensity.min(), intensity.max()
    if (imax - imin) > 1e-6:
        intensity -= imin
        intensity /= (imax - imin)
    np.clip(intensity, 0, 1, out=intensity)
    out = np.empty((rows, cols, 4), dtype=np.uint8)
    for block in row_slices(rows, cols, block_cells):
        rgba = cmap(norm(height[block]))
        rgba[..., :3] = light.blend_soft_light(rgba, intensity[block, :, np.newaxis])[..., :3]
        rgba[..., :3] = rgba[..., :3] * (1.0 - lighten) + lighten
        out[block] = _rgba_bytes(rgba)
    return out


# --------------------------------------------------------------------------------------------------
# drawing helpers


@lru_cache(maxsize=None)
def _font(size_pt: float, bold: bool = False):
    """DejaVu Sans (Matplotlib's copy) at ``size_pt`` points of the 150 dpi figure."""
    from importlib.resources import files

    from PIL import ImageFont

    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    path = files("matplotlib") / "mpl-data" / "fonts" / "ttf" / name
    return ImageFont.truetype(str(path), size=round(size_pt * PT))


def _rgb(colour) -> tuple[int, int, int]:
    from PIL import ImageColor

    return ImageColor.getrgb(colour)[:3]


def _rgba(colour, alpha: float = 1.0) -> tuple[int, int, int, int]:
    return (*_rgb(colour), int(round(255 * alpha)))


def _text_size(draw, text: str, font, spacing: int = 2) -> tuple[int, int]:
    x0, y0, x1, y1 = draw.multiline_textbbox((0, 0), text, font=font, spacing=spacing)
    return x1 - x0, y1 - y0


def _rotated_text(text: str, font, colour=(0, 0, 0)):
    """``text`` turned 90° anticlockwise (a y-axis label), as an RGBA image."""
    from PIL import Image, ImageDraw

    probe = ImageDraw.Draw(Image.new("L", (1, 1)))
    x0, y0, x1, y1 = probe.textbbox((0, 0), text, font=font)
    image = Image.new("RGBA", (x1 - x0 + 2, y1 - y0 + 2), (255, 255, 255, 0))
    ImageDraw.Draw(image).text((1 - x0, 1 - y0), text, font=font, fill=(*colour, 255))
    return image.transpose(Image.Transpose.ROTATE_90)


def _hatch_mask(kind: str, size: tuple[int, int], pitch: int, width: float):
    """A mask (L) of the hatch pattern ``kind`` ('..', '////' or 'xx') over an image of ``size``: one
    tile of ``pitch`` pixels (the pattern's period along both axes), repeated."""
    from PIL import Image

    y, x = np.mgrid[0:pitch, 0:pitch].astype(np.float32) + 0.5
    if kind == "..":
        u, v = x - pitch / 2, y - pitch / 2
        tile = u * u + v * v <= (0.9 * width) ** 2
    else:
        def lines(t):                   # distance to the nearest line x ± y = k·pitch, across the line
            d = np.abs(((t + pitch / 2) % pitch) - pitch / 2) / math.sqrt(2.0)
            return d <= width / 2
        tile = lines(x + y)
        if kind == "xx":
            tile |= lines(x - y)
    w, h = size
    mask = np.tile(tile, (-(-h // pitch), -(-w // pitch)))[:h, :w]
    return Image.fromarray(mask.astype(np.uint8) * 255, mode="L")


def _dashed(draw, points, colour, width: int, on: float, off: float, closed: bool = True) -> None:
    """A polyline (closed by default) drawn dashed (``on`` pixels drawn, ``off`` left), continuing
    across vertices."""
    pts = np.vstack([points, points[:1]]) if closed else np.asarray(points)
    phase, drawing = 0.0, True
    for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:]):
        length = math.hypot(x1 - x0, y1 - y0)
        at = 0.0
        while at < length:
            run = (on if drawing else off) - phase
            end = min(length, at + run)
            if drawing:
                t0, t1 = at / length, end / length
                draw.line([(x0 + (x1 - x0) * t0, y0 + (y1 - y0) * t0), (x0 + (x1 - x0) * t1, y0 + (y1 - y0) * t1)],
                          fill=colour, width=width)
            phase += end - at
            at = end
            if phase >= (on if drawing else off) - 1e-9:
                phase, drawing = 0.0, not drawing


@dataclass(frozen=True)
class Preview:
    """A drawn preview: the image and where its map panel lies.

    Attributes
    ----------
    image : PIL.Image.Image
        RGB, 150 dpi.
    map_box : (int, int, int, int)
        The left map's pixel box (left, top, right, bottom), right and bottom exclusive.
    px_per_m : float
        Pixels per site metre on both maps.
    depth_m : float
        The site's north-south extent, metres.
    slope_box : (int, int, int, int)
        The slope-class map's pixel box.
    """

    image: object
    map_box: tuple
    px_per_m: float
    depth_m: float
    slope_box: tuple

    def pixels(self, xy, panel: str = "map") -> np.ndarray:
        """(col, row) pixel centres of site points ``xy`` ((n, 2) metres) on the map (or ``slope``) panel."""
        box = self.map_box if panel == "map" else self.slope_box
        xy = np.asarray(xy, dtype=float)
        return np.column_stack([box[0] + xy[:, 0] * self.px_per_m, box[1] + (self.depth_m - xy[:, 1]) * self.px_per_m])


class _MapLayer:
    """The vector layers of one map, drawn at SUPERSAMPLE times its pixel size on its raster base."""

    def __init__(self, base_rgb: np.ndarray, size: tuple[int, int], px_per_m: float, depth_m: float):
        from PIL import Image, ImageDraw

        self.k = px_per_m * SUPERSAMPLE
        self.depth_m = depth_m
        self.size = (size[0] * SUPERSAMPLE, size[1] * SUPERSAMPLE)
        self.image = Image.fromarray(base_rgb).convert("RGB").resize(self.size, Image.Resampling.NEAREST)
        self.draw = ImageDraw.Draw(self.image, "RGBA")

    def xy(self, ring) -> list[tuple[float, float]]:
        ring = np.asarray(ring, dtype=float)
        return [(float(x * self.k), float((self.depth_m - y) * self.k)) for x, y in ring]

    def polygon(self, ring, fill=None, outline=None, width: float = 0.0) -> None:
        pts = self.xy(ring)
        if len(pts) < 3:
            return
        if fill is not None:
            self.draw.polygon(pts, fill=fill)
        if outline is not None and width > 0:
            self.draw.line(pts + pts[:1], fill=outline, width=max(1, round(width * PT * SUPERSAMPLE)), joint="curve")

    def mask(self, ring):
        """An L mask of the polygon (255 inside) at the layer's size."""
        from PIL import Image, ImageDraw

        mask = Image.new("L", self.size, 0)
        ImageDraw.Draw(mask).polygon(self.xy(ring), fill=255)
        return mask

    def _composite(self, over) -> None:
        """``over`` (RGBA, the layer's size) alpha-composited onto the layer."""
        from PIL import ImageDraw

        rgba = self.image.convert("RGBA")
        rgba.alpha_composite(over)
        self.image = rgba.convert("RGB")
        self.draw = ImageDraw.Draw(self.image, "RGBA")

    def paint(self, colour_rgba, mask) -> None:
        """``colour_rgba`` blended over the layer where ``mask`` is set (its alpha times the mask)."""
        from PIL import Image

        overlay = Image.new("RGBA", self.size, colour_rgba)
        overlay.putalpha(Image.eval(mask, lambda v, a=colour_rgba[3]: v * a // 255))
        self._composite(overlay)

    def raster(self, rgba: np.ndarray) -> None:
        """An RGBA grid (rows, cols, 4), one pixel a cell, composited over the whole map."""
        from PIL import Image

        self._composite(Image.fromarray(rgba, mode="RGBA").resize(self.size, Image.Resampling.NEAREST))

    def circles(self, x, y, r, colours, edge, alpha: float) -> None:
        a = int(round(255 * alpha))
        line = max(1, round(0.3 * PT * SUPERSAMPLE))
        for cx, cy, cr, colour in zip(x, y, r, colours):
            px, py, pr = cx * self.k, (self.depth_m - cy) * self.k, max(cr * self.k, 1.0)
            self.draw.ellipse((px - pr, py - pr, px + pr, py + pr), fill=(*_rgb(colour), a), outline=(*edge, a),
                              width=line)

    def reduced(self):
        return self.image.reduce(SUPERSAMPLE)


def _legend_entry(canvas, draw, x: int, y: int, entry: dict, font, swatch: tuple[int, int]) -> None:
    """One legend row: its swatch (a patch, a marker or a line) and its label."""
    sw, sh = swatch
    kind = entry.get("kind", "patch")
    if kind == "patch":
        draw.rectangle((x, y, x + sw, y + sh), fill=entry.get("fill"), outline=entry.get("edge"),
                       width=max(1, round(entry.get("edge_width", 0.8) * PT)))
        hatch = entry.get("hatch")
        if hatch:
            from PIL import Image

            mask = _hatch_mask(hatch, (sw - 1, sh - 1), round(_HATCH_PITCH * 0.75), 0.9 * PT)
            canvas.paste(Image.new("RGB", mask.size, (60, 60, 60)), (x + 1, y + 1), mask)
            draw.rectangle((x, y, x + sw, y + sh), outline=entry.get("edge"), width=1)
    elif kind == "marker":
        cx, cy, r = x + sw / 2, y + sh / 2, sh * 0.55
        draw.polygon([(cx, cy - r), (cx - r, cy + r * 0.8), (cx + r, cy + r * 0.8)], fill=(0, 0, 0))
    elif kind == "line":
        _dashed(draw, np.array([(x, y + sh / 2), (x + sw, y + sh / 2)]), entry["edge"], round(1.4 * PT), 5 * PT,
                2 * PT, closed=False)
    draw.text((x + sw + round(4 * PT), y + sh / 2), entry["label"], font=font, fill=(0, 0, 0), anchor="lm")


def _legend_size(draw, entries, title, font, swatch, ncol) -> tuple[int, int, list[int]]:
    """Width, height and column widths of a legend of ``entries`` in ``ncol`` columns."""
    rows = -(-len(entries) // ncol)
    gap = round(4 * PT)
    widths = []
    for c in range(ncol):
        column = entries[c * rows:(c + 1) * rows]
        widths.append(max((swatch[0] + gap + round(draw.textlength(e["label"], font=font)) for e in column), default=0))
    line = round(swatch[1] * 1.55)
    title_h = line if title else 0
    width = sum(widths) + round(1.4 * 7 * PT) * (ncol - 1)
    if title:
        width = max(width, round(draw.textlength(title, font=font)))
    return width, title_h + rows * line, widths


def _draw_legend(canvas, draw, x: int, y: int, entries, title, font, swatch, ncol) -> None:
    _, _, widths = _legend_size(draw, entries, title, font, swatch, ncol)
    rows = -(-len(entries) // ncol)
    line = round(swatch[1] * 1.55)
    if title:
        draw.text((x, y + line / 2), title, font=font, fill=(0, 0, 0), anchor="lm")
        y += line
    cx = x
    for c in range(ncol):
        for r, entry in enumerate(entries[c * rows:(c + 1) * rows]):
            _legend_entry(canvas, draw, cx, y + r * line + (line - swatch[1]) // 2, entry, font, swatch)
        cx += widths[c] + round(1.4 * 7 * PT)


def _axes(draw, box, width_m: float, depth_m: float, px_per_m: float, font, canvas, label_font) -> None:
    """Frame, outward ticks, tick labels and axis labels of a map panel."""
    x0, y0, x1, y1 = box
    draw.rectangle((x0 - 1, y0 - 1, x1, y1), outline=(0, 0, 0), width=1)
    tick = round(3.5 * PT)
    for t in _ticks(0.0, width_m):
        px = x0 + t * px_per_m
        draw.line([(px, y1), (px, y1 + tick)], fill=(0, 0, 0), width=1)
        draw.text((px, y1 + tick + 3), _metres(t), font=font, fill=(0, 0, 0), anchor="mt")
    for t in _ticks(0.0, depth_m):
        py = y1 - t * px_per_m
        draw.line([(x0 - tick, py), (x0 - 1, py)], fill=(0, 0, 0), width=1)
        draw.text((x0 - tick - 4, py), _metres(t), font=font, fill=(0, 0, 0), anchor="rm")
    draw.text(((x0 + x1) / 2, y1 + tick + 3 + round(14 * PT)), "x east (m)", font=label_font, fill=(0, 0, 0),
              anchor="mt")
    widest = max(draw.textlength(_metres(t), font=font) for t in _ticks(0.0, depth_m))
    label = _rotated_text("y north (m)", label_font)
    canvas.paste(label, (int(x0 - tick - 4 - widest - 8 - label.width), int((y0 + y1) / 2 - label.height / 2)), label)


# --------------------------------------------------------------------------------------------------


def render_preview(*, height: np.ndarray, classes: np.ndarray, class_labels: list[str],
                   class_colours: list[str], cell_size_m: float, title: str, subtitle: str = "",
                   vertical_exaggeration: float = 2.0, plants: dict | None = None, water: list | None = None,
                   zones: list | None = None, buildings: list | None = None, paths: np.ndarray | None = None,
                   entrances: list | None = None, hard_areas: list | None = None, boundary=None) -> Preview:
    """The preview, drawn (the arguments are :func:`write_preview`'s)."""
    from matplotlib.colors import Normalize
    from PIL import Image, ImageDraw

    rows, cols = height.shape
    width_m, depth_m = cols * cell_size_m, rows * cell_size_m
    zones, buildings, entrances, water = zones or [], buildings or [], entrances or [], water or []
    hard_areas = hard_areas or []
    for zone in zones:
        if zone["function"] not in ZONE_COLOURS:
            raise ValueError(f"zone {zone['name']!r}: function must be one of {sorted(ZONE_COLOURS)}, "
                             f"got {zone['function']!r}")
        if zone.get("group") is not None and zone["group"] not in GROUP_HATCHES:
            raise ValueError(f"zone {zone['name']!r}: group must be None or one of {sorted(GROUP_HATCHES)}, "
                             f"got {zone['group']!r}")
    if paths is not None and np.shape(paths) != height.shape:
        raise ValueError(f"paths grid {np.shape(paths)} does not match the height grid {height.shape}")
    has_paths = paths is not None and bool(np.any(paths))
    has_plants = plants is not None and len(plants["x"]) > 0
    site_plan = bool(zones)

    # ---- the legend's entries (everything the map draws)
    functions = [f for f in ZONE_COLOURS if any(z["function"] == f for z in zones)]
    groups = [g for g in GROUP_HATCHES if any(z.get("group") == g for z in zones)]
    entries = [{"label": f"{f} zone", "fill": _rgb(_blend(ZONE_COLOURS[f], ZONE_FILL_ALPHA)),
                "edge": _rgb(ZONE_COLOURS[f]), "edge_width": 1.4} for f in functions]
    entries += [{"label": f"for {g}", "fill": (255, 255, 255), "edge": (64, 64, 64), "hatch": GROUP_HATCHES[g]}
                for g in groups]
    if water:
        entries.append({"label": "water", "fill": _rgb(_blend(WATER_COLOUR, 0.85)), "edge": _rgb(WATER_EDGE)})
    if buildings:
        entries.append({"label": "building", "fill": _rgb(BUILDING_COLOUR), "edge": _rgb(BUILDING_EDGE)})
    if hard_areas:
        entries.append({"label": "paving (hard area)", "fill": _rgb(HARD_COLOUR), "edge": _rgb(HARD_EDGE)})
    if has_paths:
        entries.append({"label": "paved path", "fill": _rgb(PATH_COLOUR), "edge": (115, 115, 115), "edge_width": 0.5})
    if entrances:
        entries.append({"label": "entrance", "kind": "marker"})
    if boundary is not None:
        entries.append({"label": "site boundary", "kind": "line", "edge": _rgb(BOUNDARY_COLOUR)})
    if has_plants:
        entries += [{"label": label, "fill": _rgb(c), "edge": (77, 77, 77)} for label, c in plants["legend"].items()]
    n_classes = len(class_labels)
    counts = np.bincount(classes.ravel().astype(np.int64), minlength=n_classes)
    class_entries = [{"label": f"{class_labels[i]}: {100.0 * counts[i] / classes.size:.1f} %",
                      "fill": _rgb(class_colours[i]), "edge": (77, 77, 77)} for i in range(n_classes)]

    # ---- geometry (pixels)
    px_per_m = min(MAP_MAX_PX[0] / width_m, MAP_MAX_PX[1] / depth_m)
    map_w, map_h = max(1, round(width_m * px_per_m)), max(1, round(depth_m * px_per_m))
    px_per_m = map_w / width_m
    tick_font, label_font, small = _font(10), _font(10), _font(7)
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    swatch = (round(2.0 * 7 * PT), round(7 * PT))
    legend_title = "Legend" + (" (plant canopies to scale)" if has_plants else "")
    room = round(map_w * 1.25)
    ncol = 1
    for n in (4, 3, 2):
        if entries and _legend_size(probe, entries, legend_title, small, swatch, n)[0] <= room:
            ncol = n
            break
    legend_w, legend_h, _ = _legend_size(probe, entries, legend_title, small, swatch, ncol) if entries else (0, 0, [])
    class_font = _font(8)
    class_swatch = (round(2.0 * 8 * PT), round(8 * PT))
    class_w, class_h, _ = _legend_size(probe, class_entries, "slope class (share of site)", class_font, class_swatch, 1)

    margin = round(10 * PT)
    heading = _font(11)
    title_lines = title + (f"\n{subtitle}" if subtitle else "")
    title_h = _text_size(probe, title_lines, heading, spacing=round(3 * PT))[1]
    depth_ticks = _ticks(0.0, depth_m)
    y_axis_w = round(3.5 * PT) + 4 + max(round(probe.textlength(_metres(t), font=tick_font)) for t in depth_ticks) \
        + 8 + round(12 * PT)
    panel_title_h = round(16 * PT)
    below_axis_h = round(3.5 * PT) + 3 + round(28 * PT)
    bar_w = round(10 * PT)
    # the colour bar stands clear of the labels of entrances on the east edge
    overhang = max((x * px_per_m + 6 * PT + probe.textlength(name, font=_font(7, bold=True)) - map_w
                    for name, x, _ in entrances), default=0.0)
    bar_gap = round(max(14 * PT, overhang + 8 * PT))
    bar_ticks_w = round(probe.textlength("00.0", font=tick_font)) + round(6 * PT)
    bar_label_w = round(14 * PT)

    left_x = margin + y_axis_w
    top = margin + title_h + round(12 * PT) + panel_title_h
    bar_x = left_x + map_w + bar_gap
    right_x = bar_x + bar_w + bar_ticks_w + bar_label_w + round(12 * PT) + y_axis_w
    width = right_x + map_w + round(8 * PT) + class_w + margin
    width = max(width, left_x + legend_w + margin)
    below = top + map_h + below_axis_h
    height_px = below + (legend_h + round(6 * PT) if entries else 0) + margin
    height_px = max(height_px, top + class_h + margin)

    canvas = Image.new("RGB", (int(width), int(height_px)), (255, 255, 255))
    draw = ImageDraw.Draw(canvas, "RGBA")
    draw.multiline_text((width / 2, margin), title_lines, font=heading, fill=(0, 0, 0), anchor="ma", align="center",
                        spacing=round(3 * PT))

    # ---- the map: hillshade, zones, hatches, water, paving, buildings, canopies, paths, outlines
    lighten = _LIGHTEN if site_plan else 0.0
    lo, hi = float(height.min()), float(height.max())
    if hi - lo < 1e-9:
        hi = lo + 1.0
    norm = Normalize(vmin=lo, vmax=hi)
    relief = _shaded_relief_u8(height, norm=norm, vert_exag=vertical_exaggeration, cell_size_m=cell_size_m,
                               lighten=lighten)
    layer = _MapLayer(relief[..., :3], (map_w, map_h), px_per_m, depth_m)
    slope_rgb = np.array([_rgb(c) for c in class_colours], dtype=np.uint8)[np.clip(classes, 0, n_classes - 1)]
    slope_layer = _MapLayer(slope_rgb, (map_w, map_h), px_per_m, depth_m)
    for zone in zones:
        layer.polygon(zone["polygon"], fill=_rgba(ZONE_COLOURS[zone["function"]], ZONE_FILL_ALPHA))
    hatch_cache = {}
    for zone in zones:
        hatch = GROUP_HATCHES.get(zone.get("group"))
        if hatch:
            if hatch not in hatch_cache:
                hatch_cache[hatch] = _hatch_mask(hatch, layer.size, round(_HATCH_PITCH * SUPERSAMPLE),
                                                 0.9 * PT * SUPERSAMPLE)
            from PIL import ImageChops

            layer.paint((38, 38, 38, 140), ImageChops.multiply(hatch_cache[hatch], layer.mask(zone["polygon"])))
    for ring in water:
        ring = _drawn_at(ring, PREVIEW_DETAIL * max(width_m, depth_m))
        for target in (layer, slope_layer):
            target.polygon(ring, fill=_rgba(WATER_COLOUR, 0.85), outline=_rgba(WATER_EDGE, 0.85), width=0.4)
    for footprint in hard_areas:
        for target in (layer, slope_layer):
            target.polygon(footprint, fill=_rgba(HARD_COLOUR), outline=_rgba(HARD_EDGE), width=0.7)
    for footprint in buildings:
        for target in (layer, slope_layer):
            target.polygon(footprint, fill=_rgba(BUILDING_COLOUR), outline=_rgba(BUILDING_EDGE), width=0.9)
    if has_plants:
        layer.circles(plants["x"], plants["y"], plants["radius"], plants["colour"], (26, 26, 26), 0.85)
    if has_paths:      # above the canopies: the network must stay readable under the trees
        overlay = np.zeros((rows, cols, 4), np.uint8)
        overlay[np.asarray(paths, dtype=bool)] = _rgba(PATH_COLOUR, 0.9)
        layer.raster(overlay)
    for zone in zones:
        colour = _rgba(ZONE_COLOURS[zone["function"]])
        layer.polygon(zone["polygon"], outline=colour, width=1.6)
        slope_layer.polygon(zone["polygon"], outline=(26, 26, 26, 255), width=3.2)
        slope_layer.polygon(zone["polygon"], outline=colour, width=1.5)
    if boundary is not None:
        ring = np.asarray(boundary, dtype=float)
        veil = layer.mask(ring).point(lambda v: 255 - v)
        layer.paint((255, 255, 255, 115), veil)
        for target in (layer, slope_layer):
            _dashed(target.draw, np.array(target.xy(ring)), _rgba(BOUNDARY_COLOUR), round(1.4 * PT * SUPERSAMPLE),
                    5 * PT * SUPERSAMPLE, 2 * PT * SUPERSAMPLE)
    map_box = (left_x, top, left_x + map_w, top + map_h)
    slope_box = (right_x, top, right_x + map_w, top + map_h)
    canvas.paste(layer.reduced(), map_box[:2])
    canvas.paste(slope_layer.reduced(), slope_box[:2])
    draw = ImageDraw.Draw(canvas, "RGBA")

    def to_px(x, y, box=map_box):
        return box[0] + x * px_per_m, box[1] + (depth_m - y) * px_per_m

    # ---- labels: zones (kept inside the map and off the entrance labels), entrances
    placed = []
    entrance_font = _font(7, bold=True)
    for name, x, y in entrances:
        px, py = to_px(x, y)
        r = 4.5 * PT
        draw.polygon([(px, py - r), (px - r, py + 0.8 * r), (px + r, py + 0.8 * r)], fill=(0, 0, 0),
                     outline=(255, 255, 255), width=max(1, round(PT)))
        north = y >= depth_m - 1e-6        # on the north edge the label goes below the marker
        anchor_xy = (px + 6 * PT, py + 11 * PT) if north else (px + 6 * PT, py - 4 * PT)
        draw.text(anchor_xy, name, font=entrance_font, fill=(0, 0, 0), anchor="ls" if not north else "lt",
                  stroke_width=max(1, round(1.1 * PT)), stroke_fill=(255, 255, 255))
        placed.append(draw.textbbox(anchor_xy, name, font=entrance_font, anchor="ls" if not north else "lt"))
    if zones:
        import shapely

        zone_font = _font(7.5)
        for zone in zones:
            ring = np.asarray(zone["polygon"], dtype=float)
            area = shapely.Polygon(ring).buffer(0)
            point = area.representative_point() if not area.is_empty else shapely.Point(ring.mean(axis=0))
            text = _zone_label(zone)
            cx, cy = to_px(point.x, point.y)
            box = draw.multiline_textbbox((cx, cy), text, font=zone_font, anchor="mm", align="center", spacing=2)
            dx = max(0.0, map_box[0] + 2 - box[0]) - max(0.0, box[2] - (map_box[2] - 2))
            dy = max(0.0, map_box[1] + 2 - box[1]) - max(0.0, box[3] - (map_box[3] - 2))

            def inside(shift, box=box):
                return map_box[1] + 2 <= box[1] + shift and box[3] + shift <= map_box[3] - 2

            for other in placed:
                moved = (box[0] + dx, box[1] + dy, box[2] + dx, box[3] + dy)
                if moved[0] < other[2] and other[0] < moved[2] and moved[1] < other[3] and other[1] < moved[3]:
                    down, up = other[3] + 2 - box[1], other[1] - 2 - box[3]
                    dy = down if inside(down) or not inside(up) else up
            draw.multiline_text((cx + dx, cy + dy), text, font=zone_font, fill=(13, 13, 13), anchor="mm",
                                align="center", spacing=2, stroke_width=max(1, round(1.1 * PT)),
                                stroke_fill=(255, 255, 255))
            placed.append((box[0] + dx, box[1] + dy, box[2] + dx, box[3] + dy))

    # ---- scale bar and north arrow, in a white box in the corner that hides no entrance
    corner, (fx, fy) = _scale_corner(width_m, depth_m, entrances)
    length = _scale_length(width_m)
    bar_px = length * px_per_m
    pad = round(4 * PT)
    box_w, box_h = round(bar_px + 40 * PT), round(30 * PT)
    bx = map_box[0] + pad if fx == 0.0 else map_box[2] - pad - box_w
    by = map_box[3] - pad - box_h if fy == 0.0 else map_box[1] + pad
    draw.rectangle((bx, by, bx + box_w, by + box_h), fill=(255, 255, 255, 230), outline=(128, 128, 128),
                   width=1)
    ax_, ay_ = bx + 10 * PT, by + 5 * PT
    draw.text((ax_, ay_), "N", font=_font(8, bold=True), fill=(0, 0, 0), anchor="mt")
    shaft_top, shaft_bottom = ay_ + 10 * PT, by + box_h - 4 * PT
    draw.polygon([(ax_, shaft_top), (ax_ - 4.5 * PT, shaft_top + 8 * PT), (ax_ + 4.5 * PT, shaft_top + 8 * PT)],
                 fill=(0, 0, 0))
    draw.rectangle((ax_ - 1.1 * PT, shaft_top + 7 * PT, ax_ + 1.1 * PT, shaft_bottom), fill=(0, 0, 0))
    sx, sy = bx + 26 * PT, by + 11 * PT
    quarter = bar_px / 4
    for i in range(4):
        draw.rectangle((sx + i * quarter, sy, sx + (i + 1) * quarter, sy + 4 * PT),
                       fill=(0, 0, 0) if i % 2 == 0 else (255, 255, 255), outline=(0, 0, 0), width=1)
    for x, text in ((sx, "0"), (sx + bar_px, f"{_metres(length)} m")):
        draw.text((x, sy + 6 * PT), text, font=small, fill=(0, 0, 0), anchor="mt")

    # ---- axes, panel titles, colour bar, legends
    _axes(draw, map_box, width_m, depth_m, px_per_m, tick_font, canvas, label_font)
    _axes(draw, slope_box, width_m, depth_m, px_per_m, tick_font, canvas, label_font)
    panel_font = _font(10)
    draw.text(((map_box[0] + map_box[2]) / 2, top - round(5 * PT)),
              "Site plan" if site_plan else f"Elevation, hillshade ×{vertical_exaggeration:g}", font=panel_font,
              fill=(0, 0, 0), anchor="md")
    draw.text(((slope_box[0] + slope_box[2]) / 2, top - round(5 * PT)),
              "Slope classes, eq. (6)" + (", zone outlines" if zones else ""), font=panel_font, fill=(0, 0, 0),
              anchor="md")
    bar_top, bar_bottom = top + round(0.075 * map_h), top + map_h - round(0.075 * map_h)
    ramp = _elevation_cmap(lighten)(np.linspace(1.0, 0.0, max(2, bar_bottom - bar_top)))
    ramp_img = Image.fromarray(np.repeat(_rgba_bytes(ramp)[:, None, :3], bar_w, axis=1), mode="RGB")
    canvas.paste(ramp_img, (bar_x, bar_top))
    draw.rectangle((bar_x - 1, bar_top - 1, bar_x + bar_w, bar_top + ramp_img.height), outline=(0, 0, 0), width=1)
    for t in _ticks(lo, hi, most=8):
        py = bar_top + (hi - t) / (hi - lo) * (ramp_img.height - 1)
        draw.line([(bar_x + bar_w, py), (bar_x + bar_w + round(3.5 * PT), py)], fill=(0, 0, 0), width=1)
        draw.text((bar_x + bar_w + round(5 * PT), py), f"{t:g}", font=tick_font, fill=(0, 0, 0), anchor="lm")
    bar_label = _rotated_text("elevation (m)", label_font)
    canvas.paste(bar_label, (bar_x + bar_w + bar_ticks_w, int((bar_top + bar_bottom) / 2 - bar_label.height / 2)),
                 bar_label)
    _draw_legend(canvas, draw, slope_box[2] + round(8 * PT), top, class_entries, "slope class (share of site)", class_font,
                 class_swatch, 1)
    if entries:
        _draw_legend(canvas, draw, map_box[0], below + round(2 * PT), entries, legend_title, small, swatch, ncol)
    return Preview(image=canvas, map_box=map_box, px_per_m=px_per_m, depth_m=depth_m, slope_box=slope_box)


def _blend(colour: str, alpha: float) -> str:
    """``colour`` at ``alpha`` over white, as hex (a legend swatch of a translucent fill)."""
    r, g, b = _rgb(colour)
    mix = [round(alpha * v + (1 - alpha) * 255) for v in (r, g, b)]
    return "#" + "".join(f"{v:02x}" for v in mix)


def write_preview(path: str | Path, *, height: np.ndarray, classes: np.ndarray,
                  class_labels: list[str], class_colours: list[str], cell_size_m: float,
                  title: str, subtitle: str = "", vertical_exaggeration: float = 2.0,
                  plants: dict | None = None, water: list | None = None, zones: list | None = None,
                  buildings: list | None = None, paths: np.ndarray | None = None,
                  entrances: list | None = None, hard_areas: list | None = None, boundary=None) -> Preview:
    """Write a two-panel preview PNG: the left panel a map (a site plan when zones are given),
    the right one the slope classes.

    Parameters
    ----------
    height : ndarray (rows, cols), metres, row 0 north
    classes : ndarray (rows, cols) of int, index into ``class_labels``
    class_labels, class_colours : one per class; the legend shows each class's share
    cell_size_m : float
        Cell edge in metres (sets the axes and the hillshade's true gradients).
    plants : dict, optional
        Canopies drawn on the map: ``x``, ``y``, ``radius`` (metres, arrays),
        ``colour`` (one '#rrggbb' per plant) and ``legend`` ({label: colour}).
    water : list of (n, 2) arrays, optional
        Shorelines in site metres, drawn filled on both panels.
    zones : list of dict, optional
        ``name``, ``function`` ('leisure' | 'ecological' | 'social'), ``group`` (None |
        'children' | 'elderly' | 'youth') and ``polygon`` ((n, 2) site metres). Drawn as
        translucent fills coloured by function (``ZONE_COLOURS``), hatched by group
        (``GROUP_HATCHES``), outlined and labelled on the map; outlined on the slope panel.
        With zones the map is titled "Site plan" over a hillshade lightened towards white.
    buildings : list of (n, 2) arrays, optional
        Footprints in site metres, grey with a dark edge on both panels.
    paths : bool ndarray (rows, cols), optional
        Paved path cells (row 0 north), a tan overlay on the map above the plants.
    entrances : list of (name, x, y), optional
        Marked with a black triangle and the name on the map.
    hard_areas : list of (n, 2) arrays, optional
        Paving (plazas, courts) in site metres, light stone with a thin edge on both panels.
    boundary : (n, 2) array, optional
        The site boundary in site metres: a dashed red line on both panels, the ground beyond it
        veiled on the map.

    Returns
    -------
    Preview
        The image written and where its maps lie (site metres to pixels).

    The map always carries a scale bar in metres and a north arrow, and one legend below it
    of everything drawn (zones, groups, water, buildings, paths, entrances, plant species).
    """
    preview = render_preview(height=height, classes=classes, class_labels=class_labels,
                             class_colours=class_colours, cell_size_m=cell_size_m, title=title, subtitle=subtitle,
                             vertical_exaggeration=vertical_exaggeration, plants=plants, water=water, zones=zones,
                             buildings=buildings, paths=paths, entrances=entrances, hard_areas=hard_areas,
                             boundary=boundary)
    preview.image.save(str(path), format="PNG", compress_level=3)
    return preview
