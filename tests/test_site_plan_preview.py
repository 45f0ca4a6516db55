"""The preview as a site plan: zones, buildings, paths, entrances, scale bar and north arrow on
the map panel, drawn so that a designer can read them (fractscape.io.preview.write_preview)."""

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from PIL import Image

from fractscape.io import preview as png

CELL = 0.5
ROWS, COLS = 80, 120                     # 40 m north-south × 60 m east-west
CLASS_LABELS = ["flat", "gentle", "moderate", "steep", "very steep"]
CLASS_COLOURS = ["#2b8a3e", "#8ccf6f", "#f2e394", "#e8913a", "#b0302a"]
ZONES = [
    {"name": "Lawn", "function": "leisure", "group": "children",
     "polygon": np.array([[4.0, 24.0], [24.0, 24.0], [24.0, 37.0], [4.0, 37.0]])},
    {"name": "Meadow", "function": "ecological", "group": None,
     "polygon": np.array([[34.0, 3.0], [57.0, 3.0], [57.0, 17.0], [34.0, 17.0]])},
]


def _site():
    y, x = np.mgrid[0:ROWS, 0:COLS] * CELL
    height = 2.0 + 0.8 * np.sin(x / 6.0) * np.cos(y / 5.0) + 0.03 * x          # bumpy, rising east
    slope = np.degrees(np.arctan(np.hypot(*np.gradient(height, CELL))))
    paths = np.zeros((ROWS, COLS), bool)
    paths[38:42, :] = True                                                     # y 19–21 m, east to west
    plants = {"x": np.array([40.0, 52.0, 30.0]), "y": np.array([30.0, 28.0, 5.0]),
              "radius": np.array([2.0, 1.5, 1.0]), "colour": ["#3f6e2c", "#8fb04a", "#3f6e2c"],
              "legend": {"Ginkgo biloba (2)": "#3f6e2c", "Buxus (1)": "#8fb04a"}}
    return dict(height=height, classes=np.digitize(slope, [3, 8, 15, 25]), class_labels=CLASS_LABELS,
                class_colours=CLASS_COLOURS, cell_size_m=CELL, title="test site — 60 × 40 m", subtitle="synthetic",
                plants=plants, water=[np.array([[44.0, 26.0], [54.0, 27.0], [55.0, 35.0], [46.0, 36.0]])]), paths


def _pixels(drawn, image, xy):
    """RGB (0–1) of the PNG at site points xy, through the map panel's site-to-pixel mapping."""
    px = np.floor(drawn.pixels(xy)).astype(int)
    return image[px[:, 1], px[:, 0], :3] / 255.0


def test_site_plan_shows_zones_in_their_function_colours(tmp_path):
    kwargs, paths = _site()
    out = tmp_path / "preview.png"
    fig = png.write_preview(out, **kwargs, zones=ZONES, paths=paths, entrances=[("Main gate", 30.0, 0.0)],
                            buildings=[np.array([[30.0, 26.0], [38.0, 26.0], [38.0, 36.0], [30.0, 36.0]])])
    with Image.open(out) as im:
        assert im.format == "PNG" and im.width >= 1200 and 500 <= im.height <= 2000
        image = np.asarray(im.convert("RGB"))
    assert np.array_equal(image, np.asarray(fig.image))                 # the file is the picture drawn

    # Sample each zone on a grid, away from its label (at the representative point) and edges;
    # the ground outside the zones, paths and water gives the background they are blended over.
    gx, gy = np.meshgrid(np.arange(1.0, 60.0, 1.0), np.arange(1.0, 40.0, 1.0))
    grid = np.column_stack([gx.ravel(), gy.ravel()])

    def inside(ring, pts, margin):
        x0, y0 = ring.min(axis=0) + margin
        x1, y1 = ring.max(axis=0) - margin
        return (pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)

    in_any = np.zeros(len(grid), bool)
    for zone in ZONES:
        in_any |= inside(zone["polygon"], grid, -1.5)
    ground = grid[~in_any & ((grid[:, 1] < 17) | (grid[:, 1] > 23)) & (grid[:, 0] < 40)]
    background = np.median(_pixels(fig, image, ground), axis=0)
    assert background.min() > 0.5                                       # hillshade lightened under a plan

    expected = {f: png.ZONE_FILL_ALPHA * np.array(to_rgb(c)) + (1 - png.ZONE_FILL_ALPHA) * background
                for f, c in png.ZONE_COLOURS.items()}
    for zone in ZONES:
        centre = zone["polygon"].mean(axis=0)
        pts = grid[inside(zone["polygon"], grid, 1.5) & (np.abs(grid[:, 1] - centre[1]) > 3.5)]
        seen = np.median(_pixels(fig, image, pts), axis=0)
        nearest = min(expected, key=lambda f: np.linalg.norm(seen - expected[f]))
        assert nearest == zone["function"], (zone["name"], seen, expected)
        assert np.linalg.norm(seen - expected[zone["function"]]) < 0.15

    # The path band is drawn in the path colour, opaque enough to read.
    band = _pixels(fig, image, np.column_stack([np.arange(27.0, 33.0), np.full(6, 20.0)]))
    assert np.abs(np.median(band, axis=0) - to_rgb(png.PATH_COLOUR)).max() < 0.06


def test_preview_without_site_plan_arguments_still_works(tmp_path):
    kwargs, _ = _site()
    out = tmp_path / "preview.png"
    png.write_preview(out, **kwargs)
    with Image.open(out) as im:
        assert im.format == "PNG" and im.width >= 1200 and im.height >= 400


@pytest.mark.parametrize(("width_m", "length_m"), [(30, 5), (60, 10), (100, 20), (125, 25), (250, 50), (480, 100)])
def test_scale_bar_is_a_round_fifth_of_the_site(width_m, length_m):
    assert png._scale_length(width_m) == length_m


def test_unknown_zone_function_is_refused():
    kwargs, _ = _site()
    with pytest.raises(ValueError, match="function must be one of"):
        png.write_preview("unused.png", **kwargs, zones=[{**ZONES[0], "function": "parking"}])


def test_the_same_site_draws_the_same_bytes(tmp_path):
    kwargs, paths = _site()
    for name in ("a.png", "b.png"):
        png.write_preview(tmp_path / name, **kwargs, zones=ZONES, paths=paths, entrances=[("Gate", 60.0, 20.0)])
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
