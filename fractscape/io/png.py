"""PNG previews: a hillshaded elevation map (or, with zones, a site plan over a lightened
hillshade) with a colour bar, and a class map with a legend, side by side, on axes in site
metres (x east, y north)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..blocks import BLOCK_CELLS, row_slices

__all__ = ["ZONE_COLOURS", "GROUP_HATCHES", "PREVIEW_DETAIL", "PATH_COLOUR", "ZONE_FILL_ALPHA", "write_preview",
           "write_png16", "write_png8"]

# Zone fills by function: Okabe–Ito orange, bluish green and reddish purple, told apart with
# every common colour-vision deficiency and away from the water blue.
ZONE_COLOURS = {"leisure": "#e69f00", "ecological": "#009e73", "social": "#cc79a7"}
# Hatches by population group (no hatch: everyone).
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


def _metres(value: float) -> str:
    return f"{value:g}"


def _zone_label(zone: dict) -> str:
    kind = zone["function"] + (f" · {zone['group']}" if zone.get("group") else "")
    return f"{zone['name']}\n({kind})"


def _halo(width: float = 2.2, colour: str = "white"):
    from matplotlib import patheffects

    return [patheffects.withStroke(linewidth=width, foreground=colour)]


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


def _add_scale_and_north(ax, width_m: float, anchor_transform, corner=("lower right", (1.0, 0.0))):
    """A north arrow and a scale bar in metres (black/white quarters, labelled 0 and its length) in a
    white box in a corner of the map (``anchor_transform``: the map's axes; ``corner``: where), as on a
    drawn site plan. The bar is drawn in data units, so it is true to scale."""
    from matplotlib.offsetbox import (AnchoredOffsetbox, AuxTransformBox, DrawingArea, HPacker, TextArea,
                                      VPacker)
    from matplotlib.patches import FancyArrow, Rectangle
    from matplotlib.text import Text

    length = _scale_length(width_m)
    bar_h = length / 14.0
    bar = AuxTransformBox(ax.transData)
    for i in range(4):
        bar.add_artist(Rectangle((i * length / 4, 0.0), length / 4, bar_h, linewidth=0.6,
                                 facecolor="black" if i % 2 == 0 else "white", edgecolor="black"))
    for x, text in ((0.0, "0"), (length, f"{_metres(length)} m")):
        bar.add_artist(Text(x, -0.45 * bar_h, text, ha="center", va="top", fontsize=7))
    north = DrawingArea(14, 18)
    north.add_artist(FancyArrow(7, 0, 0, 18, width=2.2, head_width=9, head_length=8, length_includes_head=True,
                                facecolor="black", edgecolor="black"))
    compass = VPacker(children=[TextArea("N", textprops={"fontsize": 8, "fontweight": "bold"}), north],
                      align="center", pad=0, sep=1)
    packed = HPacker(children=[compass, bar], align="center", pad=0, sep=10)
    box = AnchoredOffsetbox(loc=corner[0], child=packed, pad=0.4, borderpad=0.4, frameon=True,
                            bbox_to_anchor=corner[1], bbox_transform=anchor_transform)
    box.patch.set(facecolor="white", alpha=0.9, edgecolor="0.5", linewidth=0.5)
    box.set_clip_on(False)
    box.set_zorder(9)              # above the plan's paths and canopies
    ax.add_artist(box)
    return box


def _place_legend(fig, ax, handles, title, anchor_transform) -> None:
    """The map legend below the map, in as many columns (4 at most) as fit its width."""
    def add(ncol):
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        return ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, 0.0), bbox_transform=anchor_transform,
                         ncol=ncol, fontsize=7, frameon=False, borderaxespad=0.0, handlelength=2.0, handleheight=1.0,
                         columnspacing=1.4, title=title, title_fontsize=7, alignment="left")

    add(4)
    fig.draw_without_rendering()                 # settle the layout once, then measure
    renderer = fig.canvas.get_renderer()
    room = ax.get_window_extent(renderer).width * 1.25
    for ncol in (4, 3, 2):
        if add(ncol).get_window_extent(renderer).width <= room:
            return
    add(1)


def _keep_labels_inside(fig, ax, labels, fixed=()) -> None:
    """Shift zone labels that would cross the map frame back inside it, and a label that would
    cover an earlier one (or one of the ``fixed`` texts, e.g. the entrances') to just below it
    (above it where below would leave the map)."""
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    placed = [t.get_window_extent(renderer) for t in fixed]
    for text in labels:
        box = text.get_window_extent(renderer)

        def inside(dy):
            return frame.y0 + 2 <= box.y0 + dy and box.y1 + dy <= frame.y1 - 2

        dx = max(0.0, frame.x0 + 2 - box.x0) - max(0.0, box.x1 - (frame.x1 - 2))
        dy = max(0.0, frame.y0 + 2 - box.y0) - max(0.0, box.y1 - (frame.y1 - 2))
        for other in placed:
            if box.translated(dx, dy).overlaps(other):
                down, up = other.y0 - 2 - box.y1, other.y1 + 2 - box.y0
                dy = down if inside(down) or not inside(up) else up
        if dx or dy:
            x, y = ax.transData.transform(text.get_position())
            text.set_position(ax.transData.inverted().transform((x + dx, y + dy)))
        placed.append(box.translated(dx, dy))


def _drawn_at(ring, tolerance: float):
    """``ring`` simplified (Douglas–Peucker, shapely) to ``tolerance`` for drawing."""
    import shapely

    simple = shapely.Polygon(ring).simplify(tolerance, preserve_topology=True)
    if simple.is_empty or not isinstance(simple, shapely.Polygon):
        return np.asarray(ring)
    return np.asarray(simple.exterior.coords)


def _rgba_bytes(rgba) -> np.ndarray:
    """Float RGBA in [0, 1] as 8-bit, quantised as matplotlib quantises float images (v·255,
    truncated), so an image handed to imshow this way draws the same pixels; each draw then
    resamples bytes at display size instead of float64 (C's preview writer: 75 -> 56 MiB,
    ``python bench/memory_stages.py configs/community_c.yaml``)."""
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


def _preview_figure(*, height: np.ndarray, classes: np.ndarray, class_labels: list[str],
                    class_colours: list[str], cell_size_m: float, title: str, subtitle: str = "",
                    vertical_exaggeration: float = 2.0, plants: dict | None = None, water: list | None = None,
                    zones: list | None = None, buildings: list | None = None, paths: np.ndarray | None = None,
                    entrances: list | None = None, hard_areas: list | None = None, boundary=None):
    """The preview as a matplotlib Figure (Agg): what write_preview saves, open for inspection."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, Normalize, to_rgba
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.patches import Polygon as PolygonPatch
    from matplotlib.transforms import offset_copy

    rows, cols = height.shape
    width_m, depth_m = cols * cell_size_m, rows * cell_size_m
    extent = (0.0, width_m, 0.0, depth_m)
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

    # The legend below the left map: count its rows to give the figure room for it.
    functions = [f for f in ZONE_COLOURS if any(z["function"] == f for z in zones)]
    groups = [g for g in GROUP_HATCHES if any(z.get("group") == g for z in zones)]
    handles = [Patch(facecolor=to_rgba(ZONE_COLOURS[f], ZONE_FILL_ALPHA), edgecolor=ZONE_COLOURS[f], linewidth=1.4,
                     label=f"{f} zone") for f in functions]
    handles += [Patch(facecolor="white", edgecolor="0.25", hatch=GROUP_HATCHES[g], linewidth=0.6,
                      label=f"for {g}") for g in groups]
    if water:
        handles.append(Patch(facecolor=WATER_COLOUR, edgecolor=WATER_EDGE, alpha=0.85, label="water"))
    if buildings:
        handles.append(Patch(facecolor=BUILDING_COLOUR, edgecolor=BUILDING_EDGE, label="building"))
    if hard_areas:
        handles.append(Patch(facecolor=HARD_COLOUR, edgecolor=HARD_EDGE, label="paving (hard area)"))
    if has_paths:
        handles.append(Patch(facecolor=PATH_COLOUR, edgecolor="0.45", linewidth=0.5, label="paved path"))
    if entrances:
        handles.append(Line2D([], [], linestyle="none", marker="^", markersize=7, markerfacecolor="black",
                              markeredgecolor="white", label="entrance"))
    if boundary is not None:
        handles.append(Line2D([], [], color=BOUNDARY_COLOUR, linestyle=(0, (5, 2)), linewidth=1.4,
                              label="site boundary"))
    if has_plants:
        handles += [Patch(facecolor=c, edgecolor="0.3", label=label) for label, c in plants["legend"].items()]
    legend_rows = -(-len(handles) // 3)

    # Each map gets about 4.4 in of the 13 in width (the rest: colour bar, class legend, labels);
    # the height holds the map at that width, the titles, and the legend or scale box below.
    panel_w = 5.2
    map_h = max(2.5, min(8.0, 4.4 * depth_m / width_m))
    below_h = max(1.0, 0.3 + 0.155 * legend_rows)
    fig_h = map_h + (0.6 if subtitle else 0.4) + 0.25 + 0.5 + below_h
    fig, (ax_h, ax_c) = plt.subplots(1, 2, figsize=(2 * panel_w + 2.6, fig_h), layout="constrained", dpi=150)
    fig.suptitle(title + (f"\n{subtitle}" if subtitle else ""), fontsize=11)

    site_plan = bool(zones)
    lighten = _LIGHTEN if site_plan else 0.0
    cmap = _elevation_cmap(lighten)
    lo, hi = float(height.min()), float(height.max())
    if hi - lo < 1e-9:
        hi = lo + 1.0
    norm = Normalize(vmin=lo, vmax=hi)
    # imshow keeps a copy of each image it is given (with a mask as large), so the images made here
    # are not kept beside them: a grid of RGBA bytes less at every draw
    ax_h.imshow(_shaded_relief_u8(height, norm=norm, vert_exag=vertical_exaggeration, cell_size_m=cell_size_m,
                                  lighten=lighten), extent=extent, origin="upper", interpolation="nearest", zorder=0)
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax_h, shrink=0.85)
    bar.set_label("elevation (m)")
    ax_h.set_title("Site plan" if site_plan else f"Elevation, hillshade ×{vertical_exaggeration:g}", fontsize=10)

    # Left panel, bottom to top: hillshade, zone fills, paths, water, buildings, canopies,
    # zone outlines and labels, entrances, scale bar and north arrow.
    for zone in zones:
        colour = ZONE_COLOURS[zone["function"]]
        hatch = GROUP_HATCHES.get(zone.get("group"))
        ax_h.add_patch(PolygonPatch(zone["polygon"], closed=True, facecolor=to_rgba(colour, ZONE_FILL_ALPHA),
                                    edgecolor=to_rgba("0.15", 0.55) if hatch else "none", linewidth=0.0,
                                    hatch=hatch, zorder=1))
    if has_paths:      # above the canopies: the network must stay readable under the trees
        overlay = np.zeros((rows, cols, 4), np.uint8)
        overlay[np.asarray(paths, dtype=bool)] = _rgba_bytes(to_rgba(PATH_COLOUR, 0.9))
        ax_h.imshow(overlay, extent=extent, origin="upper", interpolation="nearest", zorder=5.5)
        del overlay
    for ring in water:
        ring = _drawn_at(ring, PREVIEW_DETAIL * max(extent[1] - extent[0], extent[3] - extent[2]))
        for ax in (ax_h, ax_c):
            ax.add_patch(PolygonPatch(ring, closed=True, facecolor=WATER_COLOUR, edgecolor=WATER_EDGE,
                                      linewidth=0.4, alpha=0.85, zorder=3))
    for footprint in hard_areas:
        for ax in (ax_h, ax_c):
            ax.add_patch(PolygonPatch(footprint, closed=True, facecolor=HARD_COLOUR, edgecolor=HARD_EDGE,
                                      linewidth=0.7, zorder=4))
    for footprint in buildings:
        for ax in (ax_h, ax_c):
            ax.add_patch(PolygonPatch(footprint, closed=True, facecolor=BUILDING_COLOUR, edgecolor=BUILDING_EDGE,
                                      linewidth=0.9, zorder=4))
    if has_plants:
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Circle

        circles = [Circle((x, y), r) for x, y, r in zip(plants["x"], plants["y"], plants["radius"])]
        ax_h.add_collection(PatchCollection(circles, facecolors=plants["colour"], edgecolors="0.1",
                                            linewidths=0.3, alpha=0.85, zorder=5))

    labels = []
    if zones:
        import shapely

        for zone in zones:
            colour = ZONE_COLOURS[zone["function"]]
            ring = np.asarray(zone["polygon"], dtype=float)
            ax_h.add_patch(PolygonPatch(ring, closed=True, fill=False, edgecolor=colour, linewidth=1.6, zorder=6))
            ax_c.add_patch(PolygonPatch(ring, closed=True, fill=False, edgecolor=colour, linewidth=1.5, zorder=6,
                                        path_effects=_halo(3.2, "0.1")))
            area = shapely.Polygon(ring).buffer(0)
            point = area.representative_point() if not area.is_empty else shapely.Point(ring.mean(axis=0))
            labels.append(ax_h.text(point.x, point.y, _zone_label(zone), ha="center", va="center", fontsize=7.5,
                                    linespacing=1.1, color="0.05", zorder=7, path_effects=_halo()))
    if boundary is not None:
        from matplotlib.path import Path as MplPath
        from matplotlib.patches import PathPatch

        ring = np.asarray(boundary, dtype=float)
        frame = np.array([(0.0, 0.0), (width_m, 0.0), (width_m, depth_m), (0.0, depth_m)])

        def closed(points, clockwise: bool):
            # matplotlib's closed path ignores its last vertex: repeat the first, and orient the
            # hole against the frame so the even-odd and non-zero rules both leave it open
            area = 0.5 * float(np.sum(points[:, 0] * np.roll(points[:, 1], -1) - np.roll(points[:, 0], -1) * points[:, 1]))
            points = points[::-1] if (area < 0) != clockwise else points
            return MplPath(np.vstack([points, points[:1]]), closed=True)

        # the existing ground beyond the boundary, veiled: the frame with the boundary as its hole
        veil = MplPath.make_compound_path(closed(frame, False), closed(ring, True))
        ax_h.add_patch(PathPatch(veil, facecolor=to_rgba("white", 0.45), edgecolor="none", zorder=5.8))
        for ax in (ax_h, ax_c):
            ax.add_patch(PolygonPatch(ring, closed=True, fill=False, edgecolor=BOUNDARY_COLOUR, linewidth=1.4,
                                      linestyle=(0, (5, 2)), zorder=6.5))
    entrance_labels = []
    for name, x, y in entrances:
        ax_h.plot([x], [y], marker="^", markersize=9, markerfacecolor="black", markeredgecolor="white",
                  markeredgewidth=1.0, linestyle="none", zorder=8, clip_on=False)
        # on the north edge the label goes below the marker (above it is the panel title)
        offset = (6, -11) if y >= depth_m - 1e-6 else (6, 4)
        entrance_labels.append(ax_h.annotate(name, (x, y), xytext=offset, textcoords="offset points", fontsize=7,
                                             fontweight="bold", zorder=8, path_effects=_halo()))

    for ax in (ax_h, ax_c):
        ax.set_xlim(0.0, width_m)
        ax.set_ylim(0.0, depth_m)
    # Below the map, clear of its tick labels and x label: the legend on the left, the scale bar
    # and north arrow on the right, so that neither hides any of the plan.
    below = offset_copy(ax_h.transAxes, fig=fig, y=-34, units="points")
    _add_scale_and_north(ax_h, width_m, ax_h.transAxes, _scale_corner(width_m, depth_m, entrances))
    legend_title = "Legend" + (" (plant canopies to scale)" if has_plants else "")

    n = len(class_labels)
    ax_c.imshow(ListedColormap(class_colours)(Normalize(vmin=-0.5, vmax=n - 0.5)(classes), bytes=True),
                extent=extent, origin="upper", interpolation="nearest", zorder=0)
    counts = np.bincount(classes.ravel().astype(np.int64), minlength=n)
    class_handles = [Patch(facecolor=class_colours[i], edgecolor="0.3",
                           label=f"{class_labels[i]}: {100.0 * counts[i] / classes.size:.1f} %")
                     for i in range(n)]
    ax_c.legend(handles=class_handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
                frameon=False, title="slope class (share of site)", title_fontsize=8)
    ax_c.set_title("Slope classes, eq. (6)" + (", zone outlines" if zones else ""), fontsize=10)

    for ax in (ax_h, ax_c):
        ax.set_xlabel("x east (m)")
        ax.set_ylabel("y north (m)")
        ax.set_aspect("equal")
    if handles:
        _place_legend(fig, ax_h, handles, legend_title, below)
    if labels:
        fig.draw_without_rendering()          # settle the layout, then keep labels inside the map
        _keep_labels_inside(fig, ax_h, labels, entrance_labels)
    return fig


def write_preview(path: str | Path, *, height: np.ndarray, classes: np.ndarray,
                  class_labels: list[str], class_colours: list[str], cell_size_m: float,
                  title: str, subtitle: str = "", vertical_exaggeration: float = 2.0,
                  plants: dict | None = None, water: list | None = None, zones: list | None = None,
                  buildings: list | None = None, paths: np.ndarray | None = None,
                  entrances: list | None = None, hard_areas: list | None = None, boundary=None) -> None:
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

    The map always carries a scale bar in metres and a north arrow, and one legend below it
    of everything drawn (zones, groups, water, buildings, paths, entrances, plant species).
    """
    import matplotlib.pyplot as plt

    fig = _preview_figure(height=height, classes=classes, class_labels=class_labels,
                          class_colours=class_colours, cell_size_m=cell_size_m, title=title, subtitle=subtitle,
                          vertical_exaggeration=vertical_exaggeration, plants=plants, water=water, zones=zones,
                          buildings=buildings, paths=paths, entrances=entrances, hard_areas=hard_areas,
                          boundary=boundary)
    try:
        fig.savefig(str(path), format="png", metadata={"Software": None})
    finally:
        plt.close(fig)


def write_png16(path: str | Path, values: np.ndarray) -> None:
    """16-bit greyscale PNG of uint16 ``values`` (row 0 first), with no gamma or colour chunk:
    it is data, not a picture.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG file to write.
    values : (rows, cols) uint16 array
        Sample values, row 0 the first (top) line; other dtypes are cast to uint16.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D.
    """
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint16)
    if values.ndim != 2:
        raise ValueError("a 16-bit heightmap is 2-D")
    Image.fromarray(values).save(str(path), format="PNG")


def write_png8(path: str | Path, values: np.ndarray) -> None:
    """8-bit RGB or RGBA PNG of uint8 ``values`` (rows, cols, 3 | 4), no gamma chunk written.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG file to write.
    values : (rows, cols, 3) or (rows, cols, 4) uint8 array
        RGB or RGBA pixels, row 0 the top line; other dtypes are cast to uint8. Four
        channels give an RGBA PNG, three an RGB one.

    Raises
    ------
    ValueError
        If ``values`` is not (rows, cols, 3) or (rows, cols, 4).
    """
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint8)
    if values.ndim != 3 or values.shape[2] not in (3, 4):
        raise ValueError("expected (rows, cols, 3) or (rows, cols, 4)")
    Image.fromarray(values, mode="RGBA" if values.shape[2] == 4 else "RGB").save(str(path), format="PNG")
