"""The water stage's memory-saving forms give the bits of the whole-grid computations they replace:
the outline's distance from nearest-edge codes, np.std without a copy, level lines traced one at a
time (against contourpy), carving, rasterising and the zone search on blocks of the grid, and ripple
frames from each body's bounding box."""

import math
from types import SimpleNamespace

import contourpy
import numpy as np
import pytest

from fractscape.site.frame import SiteGrid
from fractscape.kernels.contour import level_lines_through_row
from fractscape.kernels.diamond_square import midpoint_fbm
from fractscape.kernels.moments import standard_deviation
from fractscape.kernels.polygon import (edge_code_dtype, polygon_inside_and_distance, polygon_nearest_edges,
                                        polygon_signed_distance)
from fractscape.kernels.ripple import ripple_body_frame, ripple_frame
from fractscape.water.stage import (bounding_box, carve, carve_window, cells_inside, ripple_field,
                                     zone_template_frequency)


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def star(n, seed, centre=(10.0, 10.0)):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * math.pi, n))
    r = rng.uniform(2.0, 9.0, n)
    return np.stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)], axis=1)


@pytest.mark.parametrize("vertices", [3, 8, 127, 129, 300])
def test_nearest_edge_codes_give_the_polygon_kernels_distance_on_any_block(vertices):
    polygon = star(vertices, vertices)
    shape, cell = (83, 97), 0.23
    inside, distance = polygon_inside_and_distance(shape, cell, polygon)
    codes = polygon_nearest_edges(shape, cell, polygon)
    assert codes.dtype == edge_code_dtype(vertices) == (np.uint8 if vertices <= 128 else np.uint16)
    assert np.array_equal(codes & 1 == 1, inside)
    signed = np.where(inside, -distance, distance)
    assert np.array_equal(bits(polygon_signed_distance(codes, cell, polygon, rows_total=shape[0])), bits(signed))
    block = (slice(10, 41), slice(7, 60))
    out = polygon_signed_distance(codes[block], cell, polygon, rows_total=shape[0], origin=(10, 7))
    assert np.array_equal(bits(out), bits(signed[block]))
    assert np.array_equal(polygon_nearest_edges(shape, cell, polygon, tile=(10, 7, 31, 53)), codes[block])


def test_standard_deviation_is_numpys_bit_for_bit_without_a_copy():
    rng = np.random.default_rng(0)
    for n in [1, 2, 7, 8, 9, 15, 16, 17, 127, 128, 129, 136, 255, 256, 257, 1000, 4097, 65537]:
        x = rng.standard_normal(n) * 3.0 + 1e3
        assert standard_deviation(x) == np.std(x), n
    b = midpoint_fbm(9, hurst=-1.0, seed=3, additions=True)
    b -= b.mean()
    assert standard_deviation(b) == b.std()
    assert standard_deviation(b[::2, 1:]) == b[::2, 1:].std()


def contourpy_lines(xs, ys, z):
    points, offsets = contourpy.contour_generator(xs, ys, z, line_type="ChunkCombinedOffset",
                                                  chunk_size=0).lines(0.0)
    if points[0] is None:
        return {}
    points, offsets = points[0], offsets[0]
    return {points[a].tobytes(): points[a:b] for a, b in zip(offsets[:-1], offsets[1:])}


def lattice(seed):
    """Fields with every case: white noise, noise rounded to 0.1 (values exactly 0, saddles whose
    middle is exactly 0), and midpoint fields over a wet disc as the shoreline field has them."""
    rng = np.random.default_rng(seed)
    if seed % 3 == 0:
        z = rng.standard_normal(tuple(rng.integers(4, 50, 2)))
        if seed % 2:
            z = np.round(z, 1)
    else:
        b = midpoint_fbm(6 + seed % 2, hurst=float(rng.uniform(-2.0, 0.8)), seed=seed, additions=True)
        r = np.hypot(*np.meshgrid(np.linspace(-1, 1, b.shape[1]), np.linspace(-1, 1, b.shape[0])))
        z = b / b.std() + 8.0 * (r - 0.5)
    z[0] = z[-1] = z[:, 0] = z[:, -1] = 1.0          # above all round: every line closes
    rows, cols = z.shape
    return 3.0 + (np.arange(cols) + 0.5) * 0.0937, 40.0 - (np.arange(rows) + 0.5) * 0.0937, z


def test_level_lines_traced_one_at_a_time_are_contourpys_point_for_point():
    traced = saddles = zeros = 0
    for seed in range(40):
        xs, ys, z = lattice(seed)
        whole = contourpy_lines(xs, ys, z)
        a, b, c, d = z[:-1, :-1] > 0, z[:-1, 1:] > 0, z[1:, :-1] > 0, z[1:, 1:] > 0
        saddles += int(((a == d) & (b == c) & (a != b)).sum())
        zeros += int((z == 0).sum())
        for row in range(1, z.shape[0] - 1, 3):
            for line, area in level_lines_through_row(z, xs, ys, row, 0):
                reference = whole[line[0].tobytes()]
                assert np.array_equal(bits(line), bits(reference))
                assert area == pytest.approx(0.5 * float(np.sum(line[:-1, 0] * line[1:, 1]
                                                                - line[1:, 0] * line[:-1, 1])), rel=1e-9, abs=1e-12)
                traced += 1
    assert traced > 1000 and saddles > 100 and zeros > 20
    with pytest.raises(ValueError, match="border must lie above"):
        list(level_lines_through_row(-np.ones((4, 4)), np.arange(4.0), np.arange(4.0), 1, 1))


def test_the_outer_loop_is_the_contour_of_the_wet_window_and_falls_back_when_the_pole_is_not_wet(monkeypatch):
    from fractscape.water import shoreline

    contoured = []
    whole_contour = shoreline._outer_contour
    monkeypatch.setattr(shoreline, "_outer_contour", lambda *a: contoured.append(1) or whole_contour(*a))

    def compare(xs, ys, z, pole):
        rows, cols = shoreline._wet_window(z)
        expected = whole_contour(xs[cols], ys[rows], z[rows, cols], pole)
        contoured.clear()
        ring = shoreline._outer_loop(xs, ys, z, pole)
        assert (ring is None) == (expected is None)
        assert ring is None or np.array_equal(bits(ring), bits(expected))
        return bool(contoured)

    fell_back = []
    for seed in range(1, 16):
        xs, ys, z = lattice(3 * seed + seed % 2)
        if seed % 2 == 0:                               # noise rounded to 0.1 over a wet disc: exact zeros
            r = np.hypot(*np.meshgrid(np.linspace(-1, 1, z.shape[1]), np.linspace(-1, 1, z.shape[0])))
            z = np.round(z + 6.0 * (r - 0.4), 1)
            z[0] = z[-1] = z[:, 0] = z[:, -1] = 1.0
        pole = np.array([xs[len(xs) // 2] + 0.01, ys[len(ys) // 2] - 0.02])
        fell_back.append(compare(xs, ys, z, pole))
    # a dry point at the pole: the whole level set is contoured
    xs, ys, z = lattice(4)
    i, j = len(ys) // 2, len(xs) // 2
    z[i - 1:i + 2, j - 1:j + 2] = 0.5
    fell_back.append(compare(xs, ys, z, np.array([xs[j], ys[i]])))
    assert fell_back[-1] and fell_back.count(False) >= 8           # most were traced line by line
    assert shoreline._outer_loop(xs, ys, np.ones_like(z), np.array([xs[j], ys[i]])) is None


def terrain(rows=90, cols=110, seed=2):
    rng = np.random.default_rng(seed)
    r, c = np.mgrid[0:rows, 0:cols]
    wave = 0.4 * np.sin(0.3 * c) * np.cos(0.2 * r)
    return 2.0 + 0.03 * c - 0.02 * r + wave + 0.05 * rng.standard_normal((rows, cols))


def test_carving_the_carve_window_gives_the_whole_grids_bits():
    height = terrain()
    rows, cols = height.shape
    r, c = np.mgrid[0:rows, 0:cols]
    first = (r - 30) ** 2 + (c - 35) ** 2 < 9 ** 2
    second = ((r - 60) / 12.0) ** 2 + ((c - 85) / 20.0) ** 2 < 1.0
    for cell in (0.5, 0.25):
        kwargs = dict(level_m=2.1, bank_m=(0.3, 0.8), depth_m=1.2, shelf_m=2.0)
        whole, whole_depth = carve(height, first, cell, **kwargs)
        whole2, whole_depth2 = carve(whole, second, cell, protected=first, **kwargs)
        block = carve_window(first, cell)
        assert block[0].start > 0 and block[1].start > 0 and block[0].stop < rows    # a real block
        ground, depth = carve(height[block], first[block], cell, **kwargs)
        carved = height.copy()
        carved[block] = ground
        assert np.array_equal(bits(carved), bits(whole))
        assert np.array_equal(bits(depth), bits(whole_depth[block])) and not whole_depth[~first].any()
        block2 = carve_window(second, cell)                      # reaches the grid's east edge
        ground2, _ = carve(carved[block2], second[block2], cell, protected=first[block2], **kwargs)
        carved[block2] = ground2
        assert np.array_equal(bits(carved), bits(whole2))
    assert bounding_box(np.zeros((3, 4), bool)) is None


def test_cells_inside_are_found_on_the_polygons_bounding_box():
    import shapely

    grid = SiteGrid(rows=64, columns=80, cell_size_m=0.5)
    r, c = np.mgrid[0:grid.rows, 0:grid.columns]
    x, y = (c + 0.5) * grid.cell_size_m, grid.depth_m - (r + 0.5) * grid.cell_size_m
    for polygon in (star(40, 1, centre=(18.0, 15.0)), star(9, 2, centre=(37.0, 29.0)),      # one leaves the site
                    np.array([[-5.0, -5.0], [-1.0, -5.0], [-1.0, -1.0]])):                 # one beside it
        expected = shapely.contains_xy(shapely.Polygon(polygon), x, y)
        assert np.array_equal(cells_inside(polygon, grid), expected)


def test_the_zone_search_on_a_block_picks_the_whole_grids_zone():
    """The zone holding most of the water, then the nearest within reach (on a block of the grid
    around the water only)."""
    from scipy.ndimage import distance_transform_edt

    def whole_grid(layout, water, reach_m, cell):          # the search as it was, on the whole grid
        distance = distance_transform_edt(~water) * cell
        best = None
        for i, z in enumerate(layout.zones):
            inside = layout.inside[i]
            if z.ripple_frequency_hz is None or not inside.any():
                continue
            key = (-int((inside & water).sum()), float(distance[inside].min()), i)
            if key[1] <= reach_m and (best is None or key < best[0]):
                best = (key, z)
        return None if best is None else (best[1].name, float(best[1].ripple_frequency_hz),
                                          best[1].sources["ripple_frequency_hz"])

    rows, cols = 120, 150
    r, c = np.mgrid[0:rows, 0:cols]
    water = (r - 60) ** 2 + (c - 70) ** 2 < 10 ** 2
    boxes = {"overlapping": (50, 70, 75, 95), "near": (40, 48, 40, 60), "far": (0, 10, 0, 12),
             "edge": (100, 120, 130, 150), "empty": (0, 0, 0, 0)}
    zones, inside = [], []
    for k, (name, (r0, r1, c0, c1)) in enumerate(boxes.items()):
        zones.append(SimpleNamespace(name=name, ripple_frequency_hz=0.5 + 0.1 * k,
                                     sources={"ripple_frequency_hz": f"template {name}"}))
        inside.append((r >= r0) & (r < r1) & (c >= c0) & (c < c1))
    for keep in (list(boxes), ["near", "far", "edge"], ["far", "edge"], ["edge", "empty"]):
        layout = SimpleNamespace(zones=[z for z in zones if z.name in keep],
                                 inside=[m for z, m in zip(zones, inside) if z.name in keep])
        for reach in (1.0, 4.0, 9.5, 30.0):
            assert zone_template_frequency(layout, water, reach, 0.5) == whole_grid(layout, water, reach, 0.5)


def test_ripple_frames_from_each_bodys_box_are_the_grid_frames_bits():
    rng = np.random.default_rng(5)
    shape = (60, 75)
    r, c = np.mgrid[0:shape[0], 0:shape[1]]
    field = midpoint_fbm(7, hurst=0.7, seed=2)[:shape[0], :shape[1]]
    phase = rng.uniform(0, 2 * math.pi, shape)
    bodies = [((r - 20) ** 2 + (c - 20) ** 2 < 12 ** 2, 0.03, 1.4),
              ((r - 35) ** 2 + (c - 50) ** 2 < 14 ** 2, 0.0, 0.8),           # boxes overlap; no amplitude
              ((r - 50) ** 2 + (c - 16) ** 2 < 6 ** 2, 0.05, 0.5)]
    bodies[1] = (bodies[1][0] & ~bodies[0][0], 0.0, 0.8)
    b_h, amplitude, frequency = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    for water, a, f in bodies:                          # the grids as the stage kept them before
        values = field[water]
        mean = values.mean()
        peak = float(np.abs(values - mean).max())
        b_h[water] = ((field - mean) / (peak or 1.0))[water]
        amplitude[water], frequency[water] = a, f
    for t in (0.0, 0.37, 2.5):
        expected = np.empty(shape)
        ripple_frame(b_h, phase, amplitude, frequency, t, expected)
        frame = np.zeros(shape)
        for water, a, f in bodies:
            box = bounding_box(water)
            body_b_h = ripple_field(field[box], water[box])
            assert np.array_equal(bits(body_b_h), bits(np.where(water, b_h, 0.0)[box]))
            ripple_body_frame(body_b_h, phase[box], water[box], a, f, t, frame[box])
        assert np.array_equal(bits(frame), bits(expected))
