"""PNG previews: a hillshaded elevation map with a colour bar, and a class map
with a legend, side by side, on axes in site metres (x east, y north)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _elevation_cmap():
    from matplotlib import colormaps
    from matplotlib.colors import LinearSegmentedColormap

    # matplotlib's "terrain" without its blue (water) quarter: dry ground only.
    terrain = colormaps["terrain"]
    return LinearSegmentedColormap.from_list("fractscape_ground", terrain(np.linspace(0.25, 0.95, 256)))


def write_preview(path: str | Path, *, height: np.ndarray, classes: np.ndarray,
                  class_labels: list[str], class_colours: list[str], cell_size_m: float,
                  title: str, subtitle: str = "", vertical_exaggeration: float = 2.0,
                  plants: dict | None = None, water: list | None = None) -> None:
    """Write a two-panel preview PNG.

    Parameters
    ----------
    height : ndarray (rows, cols), metres, row 0 north
    classes : ndarray (rows, cols) of int, index into ``class_labels``
    class_labels, class_colours : one per class; the legend shows each class's share
    plants : dict, optional
        Canopies drawn on the elevation panel: ``x``, ``y``, ``radius`` (metres, arrays),
        ``colour`` (one '#rrggbb' per plant) and ``legend`` ({label: colour}).
    water : list of (n, 2) arrays, optional
        Shorelines in site metres, drawn filled on both panels.
    cell_size_m : float
        Cell edge in metres (sets the axes and the hillshade's true gradients).
    """
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.colors import LightSource, ListedColormap, Normalize
    from matplotlib.patches import Patch

    rows, cols = height.shape
    width_m, depth_m = cols * cell_size_m, rows * cell_size_m
    extent = (0.0, width_m, 0.0, depth_m)
    panel_w = 5.2
    panel_h = max(2.5, min(8.0, panel_w * depth_m / width_m))
    fig, (ax_h, ax_c) = plt.subplots(1, 2, figsize=(2 * panel_w + 2.6, panel_h + 1.4),
                                     layout="constrained", dpi=150)
    fig.suptitle(title + (f"\n{subtitle}" if subtitle else ""), fontsize=11)

    cmap = _elevation_cmap()
    lo, hi = float(height.min()), float(height.max())
    if hi - lo < 1e-9:
        hi = lo + 1.0
    norm = Normalize(vmin=lo, vmax=hi)
    shade = LightSource(azdeg=315, altdeg=45).shade(
        height, cmap=cmap, norm=norm, vert_exag=vertical_exaggeration,
        dx=cell_size_m, dy=cell_size_m, blend_mode="soft")
    ax_h.imshow(shade, extent=extent, origin="upper", interpolation="nearest")
    bar = fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax_h, shrink=0.85)
    bar.set_label("elevation (m)")
    ax_h.set_title(f"Elevation, hillshade ×{vertical_exaggeration:g}", fontsize=10)
    if water:
        from matplotlib.patches import Polygon as PolygonPatch

        for ring in water:
            for ax in (ax_h, ax_c):
                ax.add_patch(PolygonPatch(ring, closed=True, facecolor="#3b7fb0", edgecolor="#1d4766",
                                          linewidth=0.6, alpha=0.85))
    if plants is not None and len(plants["x"]):
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Circle

        circles = [Circle((x, y), r) for x, y, r in zip(plants["x"], plants["y"], plants["radius"])]
        ax_h.add_collection(PatchCollection(circles, facecolors=plants["colour"], edgecolors="0.1",
                                            linewidths=0.3, alpha=0.85))
        ax_h.set_xlim(0.0, width_m)
        ax_h.set_ylim(0.0, depth_m)
        ax_h.legend(handles=[Patch(facecolor=c, edgecolor="0.3", label=label)
                             for label, c in plants["legend"].items()],
                    loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=3, fontsize=7, frameon=False,
                    title="plants (canopy to scale)", title_fontsize=7)

    n = len(class_labels)
    ax_c.imshow(classes, extent=extent, origin="upper", interpolation="nearest",
                cmap=ListedColormap(class_colours), vmin=-0.5, vmax=n - 0.5)
    counts = np.bincount(classes.ravel().astype(np.int64), minlength=n)
    handles = [Patch(facecolor=class_colours[i], edgecolor="0.3",
                     label=f"{class_labels[i]}: {100.0 * counts[i] / classes.size:.1f} %")
               for i in range(n)]
    ax_c.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
                frameon=False, title="slope class (share of site)", title_fontsize=8)
    ax_c.set_title("Slope classes, eq. (6)", fontsize=10)

    for ax in (ax_h, ax_c):
        ax.set_xlabel("x east (m)")
        ax.set_ylabel("y north (m)")
        ax.set_aspect("equal")
    fig.savefig(str(path), format="png", metadata={"Software": None})
    plt.close(fig)


def write_png16(path: str | Path, values: np.ndarray) -> None:
    """16-bit greyscale PNG of uint16 ``values`` (row 0 first), with no gamma or colour chunk:
    it is data, not a picture."""
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint16)
    if values.ndim != 2:
        raise ValueError("a 16-bit heightmap is 2-D")
    Image.fromarray(values).save(str(path), format="PNG")


def write_png8(path: str | Path, values: np.ndarray) -> None:
    """8-bit RGB or RGBA PNG of uint8 ``values`` (rows, cols, 3 | 4), no gamma chunk written."""
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint8)
    if values.ndim != 3 or values.shape[2] not in (3, 4):
        raise ValueError("expected (rows, cols, 3) or (rows, cols, 4)")
    Image.fromarray(values, mode="RGBA" if values.shape[2] == 4 else "RGB").save(str(path), format="PNG")


def quantise_weights_u8(weights: np.ndarray) -> np.ndarray:
    """Weights summing to 1 on the last axis → uint8 summing to exactly 255 (largest remainder)."""
    scaled = np.asarray(weights, dtype=np.float64) * 255.0
    base = np.floor(scaled)
    short = (255 - base.sum(axis=-1)).astype(np.int64)            # 0 … channels − 1
    order = np.argsort(-(scaled - base), axis=-1, kind="stable")   # largest remainders first
    ranks = np.argsort(order, axis=-1, kind="stable")              # each channel's place in that order
    return (base + (ranks < short[..., None])).astype(np.uint8)


def linear_to_srgb_u8(linear: np.ndarray) -> np.ndarray:
    """Linear-light values in [0, 1] → 8-bit sRGB (IEC 61966-2-1)."""
    c = np.clip(linear, 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return np.round(srgb * 255.0).astype(np.uint8)


def srgb_hex_to_linear(colour: str) -> np.ndarray:
    """'#rrggbb' (sRGB) → linear RGB floats (IEC 61966-2-1), the values glTF colours hold."""
    c = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def encode_normals_u8(normals: np.ndarray) -> np.ndarray:
    """Unit normals in [-1, 1] → 8-bit RGB (n + 1)/2 · 255, rounded."""
    return np.round((np.clip(normals, -1.0, 1.0) + 1.0) * 127.5).astype(np.uint8)
