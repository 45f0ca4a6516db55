"""Water bodies (paper II.D, III.B.2): shoreline dimension (eq. (13)) by construction, simple
shorelines, banks within 0.3–0.8 m, ripple frames (eq. (11)), the fBm field (eq. (12)), outputs."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest
import shapely
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import parse_project
from fractscape.site.frame import SiteGrid
from fractscape.kernels.diamond_square import midpoint_fbm
from fractscape.kernels.ripple import ripple_frame
from fractscape.vegetation.lsystem import PLANAR, LSystem, interpret_many
from fractscape.pipeline import Context
from fractscape.water.shoreline import fit_shoreline, fractal_shoreline, outline_cover, shoreline_detail, shoreline_dimension
from fractscape.water.stage import WaterStage, carve, shore_ring
from tests.conftest import generate_once, gltf_validator, run_declared

OUTLINE = np.array([[10.0, 8.0], [30.0, 7.0], [34.0, 18.0], [24.0, 25.0], [9.0, 20.0]])


def test_box_counting_reads_one_on_a_line_and_log4_log3_on_the_koch_curve():
    d, _ = shoreline_dimension(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]))
    assert d == pytest.approx(1.0, abs=0.05)
    koch = interpret_many(LSystem("F", ["F -> F+F--F+F"]).derive(6), step=1.0, angle_deg=60.0, frame=PLANAR)
    curve = np.vstack([koch.seg_start[:, :2], koch.seg_end[-1:, :2]])
    d, _ = shoreline_dimension(curve, pixels=2048, box_px=(4, 64))
    assert d == pytest.approx(math.log(4) / math.log(3), abs=0.05)


@pytest.mark.parametrize("target", [1.2, 1.3, 1.5])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_shorelines_meet_their_target_dimension_and_are_simple(target, seed):
    s = fractal_shoreline(OUTLINE, dimension=target, roughness_m=1.5, seed=seed, stream=0,
                          site_size_m=(40, 30), detail_m=shoreline_detail(target, 0.5), edge_margin_m=0.75)
    assert abs(s.dimension - target) <= 0.05 and s.r2 > 0.99
    assert_simple_and_on_site(s)


def test_the_papers_1_7_is_reached_for_every_seed_by_the_stages_policy():
    """1.7 is the critical-percolation end of the construction (7/4 asymptotically; fields scatter by
    about ±0.03 about 1.67): ``fit_shoreline`` widens the band and tries realisations until one is
    within ±0.05, on a lattice of an eighth of a cell."""
    runs = [fit_shoreline(OUTLINE, dimension=1.7, roughness_m=None, seed=seed, stream=0, site_size_m=(40, 30),
                          cell_size_m=0.5, edge_margin_m=0.75) for seed in (1, 2, 3, 4)]
    assert all(abs(s.dimension - 1.7) <= 0.05 and s.r2 > 0.99 for s in runs)
    assert all(s.pixels >= 512 for s in runs)
    for s in runs:
        assert_simple_and_on_site(s)


@pytest.mark.parametrize("target", [1.3, 1.7])
def test_concave_and_necked_outlines_keep_every_part_under_water(target):
    """The band lies outside the outline and narrows with it, so a U's arms and a dumbbell's far
    disc stay water (a band about the outline left whole arms dry)."""
    u = np.array([[5, 5], [35, 5], [35, 25], [29, 25], [29, 10], [11, 10], [11, 25], [5, 25]], dtype=float)
    t = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    dumbbell = shapely.unary_union([shapely.Polygon(np.stack([12 + 6 * np.cos(t), 15 + 6 * np.sin(t)], 1)),
                                    shapely.Polygon(np.stack([44 + 6 * np.cos(t), 15 + 6 * np.sin(t)], 1)),
                                    shapely.box(17, 14, 39, 16)])
    cases = ((u, (40, 30), [shapely.box(5, 10, 11, 25), shapely.box(29, 10, 35, 25)]),          # the arms
             (np.asarray(dumbbell.exterior.coords)[:-1], (56, 30), [shapely.Point(12, 15).buffer(6),
                                                                    shapely.Point(44, 15).buffer(6)]))
    for outline, site, parts in cases:
        s = fit_shoreline(outline, dimension=target, roughness_m=None, seed=2, stream=0, site_size_m=site,
                          cell_size_m=0.5, edge_margin_m=0.75)
        assert abs(s.dimension - target) <= 0.05
        assert s.outline_cover > 0.8 and shapely.LinearRing(s.polygon).is_simple
        water = shapely.Polygon(s.polygon)
        assert all(water.intersection(part).area > 0.6 * part.area for part in parts)


def assert_simple_and_on_site(s):
    ring = shapely.Polygon(s.polygon)
    assert ring.is_valid and shapely.LinearRing(s.polygon).is_simple
    lo, hi = s.polygon.min(axis=0), s.polygon.max(axis=0)
    assert lo.min() >= 0.75 - 1e-9 and hi[0] <= 40 - 0.75 + 1e-9 and hi[1] <= 30 - 0.75 + 1e-9
    # the shoreline wanders within the band outside the outline (2w) plus the field's reach beyond
    # it, and the water keeps most of the outline
    assert ring.hausdorff_distance(shapely.Polygon(OUTLINE)) < 2 * s.half_width_m + 4 * s.sigma_m
    assert outline_cover(s.polygon, OUTLINE) > 0.8


def test_the_field_composed_by_blocks_of_rows_is_the_formula_on_the_whole_lattice(monkeypatch):
    """F = b(s − w(x)) + σ(x)·B_H, at most the wet core's |x − pole| − radius and at least minus the
    distance to the edges, is composed a few rows at a time (its temporaries stay small): every
    point gets the bits of the formula evaluated on the whole lattice at once."""
    from scipy.ndimage import maximum_filter

    from fractscape.water import shoreline
    from fractscape.kernels.polygon import polygon_inside_and_distance

    n, spacing, (x0, y0) = 129, 0.25, (4.0, 0.5)
    xs, ys = x0 + (np.arange(n) + 0.5) * spacing, y0 + n * spacing - (np.arange(n) + 0.5) * spacing
    pole, w, core_radius, margin = np.array([12.5, 10.5]), 1.5, 3.0, 0.75     # a core near the outline
    frame = shoreline._FieldFrame(origin=(x0, y0), outline_local=[tuple(p) for p in OUTLINE - [x0, y0]],
                                  spacing=spacing, xs=xs, ys=ys, half_width_m=w, reach_m=3.5 * w, pole=pole,
                                  core_radius_m=core_radius, site_size_m=(40, 30), edge_margin_m=margin)
    b = midpoint_fbm(7, hurst=-1.0, seed=3, additions=True)
    b = (b - b.mean()) / b.std()
    monkeypatch.setattr(shoreline, "FIELD_BLOCK_POINTS", 7 * n)     # 19 blocks, the last of 3 rows
    composed = b.copy()
    shoreline._compose_field(composed, shoreline._nearest_edges(frame), frame)

    inside, distance = polygon_inside_and_distance((n, n), spacing, frame.outline_local)
    deepest = maximum_filter(np.where(inside, distance, 0.0), size=2 * math.ceil(3.5 * w / spacing) + 1,
                             mode="constant")
    band = np.minimum(0.6 * deepest, w)
    t = np.where(inside, -distance, distance) - band
    gx, gy = xs[None, :], ys[:, None]
    field = b * (0.5 * band) + np.sign(t) * np.maximum(np.abs(t) - band, 0.0)
    core = np.hypot(gx - pole[0], gy - pole[1]) - core_radius
    to_site = np.minimum(np.minimum(gx, 40 - gx), np.minimum(gy, 30 - gy)) - margin
    to_lattice = np.minimum(np.minimum(gx - x0, x0 + n * spacing - gx),
                            np.minimum(gy - y0, y0 + n * spacing - gy)) - spacing
    expected = np.maximum(np.minimum(field, core), -np.minimum(to_site, to_lattice))
    # every part acts somewhere: w(x) narrows away from the outline, the core and both edges bind
    assert band.max() == w and ((band > 0) & (band < w)).any() and (core < field).any()
    assert (-to_site > field).any() and (-to_lattice > field).any()
    assert np.array_equal(composed.view(np.int64), expected.view(np.int64))


def test_contouring_the_wet_window_gives_the_lattices_lines_point_for_point():
    """Beyond the smallest window that holds every point with F ≤ 0 (and one more on each side)
    F > 0 and no line passes; contourpy traces the window's lines from the same quads in the same
    order, so the shoreline comes out the same bits from a smaller lattice."""
    import contourpy

    from fractscape.water.shoreline import _wet_window

    n = 257
    b = midpoint_fbm(8, hurst=-1.0, seed=5, additions=True)
    r = np.hypot(*np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n)))
    f = b / b.std() + 12.0 * (r - 0.5)          # a wet disc with islands, pools beyond, dry at the border
    xs, ys = 3.0 + 0.1 * np.arange(n), 40.0 - 0.1 * np.arange(n)
    rows, cols = _wet_window(f)
    assert f[rows, cols].size < 0.6 * f.size
    (full, full_offsets), (window, window_offsets) = (
        (p[0], o[0]) for p, o in (contourpy.contour_generator(x, y, z, line_type="ChunkCombinedOffset",
                                                               chunk_size=0).lines(0.0)
                                  for x, y, z in ((xs, ys, f), (xs[cols], ys[rows], f[rows, cols]))))
    assert len(full_offsets) > 10
    assert np.array_equal(full, window) and np.array_equal(full_offsets, window_offsets)
    assert _wet_window(np.ones((5, 5))) is None


def test_shoreline_dimension_rises_as_the_field_roughens_towards_white_noise():
    """D(H) falls as H rises: (3 − H)/2 for a critical loop of fBm, towards the percolation hull's
    7/4 below H = 0; the iteration relies on it."""
    radius = math.sqrt(shapely.Polygon(OUTLINE).area / math.pi)
    reached = [fractal_shoreline(OUTLINE, dimension=d, roughness_m=0.5 * radius, seed=4, stream=0,
                                 site_size_m=(40, 30), detail_m=0.125).dimension for d in (1.2, 1.4, 1.6)]
    assert reached == sorted(reached)
    assert midpoint_fbm(5, hurst=-3.0, seed=1, additions=True).std() > 0
    with pytest.raises(ValueError, match="hurst"):
        midpoint_fbm(5, hurst=-3.5, seed=1)


def test_a_target_the_given_roughness_cannot_reach_warns_and_the_default_retries():
    """A band too narrow for 1.7 (an explicit roughness_m is not retried) misses and says so; with
    the default roughness the stage widens the band until 1.7 is met."""
    outline = "[[10, 8], [30, 7], [34, 18], [24, 25], [9, 20]]"
    ctx = water_stage_on(flat_height(), f"    - {{outline: {outline}, dimension: 1.7, roughness_m: 0.3}}\n")
    body = ctx.metrics["water"]["bodies"][0]
    assert not body["shoreline"]["met"] and body["shoreline"]["dimension"] < 1.65
    assert any("misses the target 1.7" in w and "roughness_m" in w for w in ctx.warnings)
    ctx = water_stage_on(flat_height(), f"    - {{outline: {outline}, dimension: 1.7}}\n")
    body = ctx.metrics["water"]["bodies"][0]
    assert body["shoreline"]["met"] and body["shoreline"]["image_px"] >= 512
    assert not any("misses the target" in w for w in ctx.warnings)


def flat_height(rows=60, cols=80):
    r, c = np.mgrid[0:rows, 0:cols]
    return 1.0 + 0.01 * c + 0.005 * r


def water_stage_on(height, bodies_yaml, site=None):
    project = parse_project((site or SITE) + "water:\n  bodies:\n" + bodies_yaml)
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    ctx.grids["height"] = height
    ctx.grids["slope"] = np.zeros(grid.shape)
    run_declared(WaterStage(), ctx)
    return ctx


def test_two_bodies_keep_each_others_beds_and_overlaps_are_refused():
    from fractscape.errors import ConfigError

    bodies = ("    - {outline: [[4, 4], [15, 4], [15, 26], [4, 26]], dimension: 1.2, roughness_m: 0.6}\n"
              "    - {outline: [[21, 4], [34, 4], [34, 26], [21, 26]], dimension: 1.2, roughness_m: 0.6}\n")
    ctx = water_stage_on(flat_height(), bodies)
    mask, depth, height = ctx.grids["water_mask"] > 0, ctx.grids["water_depth"], ctx.grids["height"]
    levels = [b["level_m"] for b in ctx.metrics["water"]["bodies"]]
    assert np.all(height[mask] < max(levels)) and np.all(depth[mask] > 0)
    overlap = "    - {outline: [[4, 4], [20, 4], [20, 26], [4, 26]]}\n    - {outline: [[12, 4], [34, 4], [34, 26], [12, 26]]}\n"
    with pytest.raises(ConfigError, match=r"water.bodies\[1\]: water_2: its shoreline overlaps an earlier"):
        water_stage_on(flat_height(), overlap)


def test_a_body_at_the_edge_keeps_a_bank_and_an_empty_body_is_an_error():
    from fractscape.errors import ConfigError

    ctx = water_stage_on(flat_height(), "    - {outline: [[0.2, 0.2], [15, 0.2], [15, 12], [0.2, 12]]}\n")
    mask = ctx.grids["water_mask"] > 0
    assert mask.any() and not (mask[-1].any() or mask[:, 0].any())          # south and west edges stay dry
    with pytest.raises(ConfigError, match="encloses no cell centre|no closed shoreline"):
        water_stage_on(flat_height(15, 20), "    - {outline: [[3.1, 3.1], [3.3, 3.1], [3.2, 3.3]], roughness_m: 0.01}\n",
                       site="name: w\nsite: {width_m: 40, depth_m: 30, cell_size_m: 2}\n")


def test_a_level_far_from_the_ground_warns_and_a_tiny_site_still_runs():
    ctx = water_stage_on(flat_height(), "    - {outline: [[10, 8], [30, 7], [34, 18], [24, 25], [9, 20]], "
                                        "level_m: 20}\n")
    assert any("lies far from the ground" in w for w in ctx.warnings)
    small = water_stage_on(flat_height(20, 24), "    - {area_m2: 20}\n",
                           site="name: w\nsite: {width_m: 12, depth_m: 10, cell_size_m: 0.5}\n")
    ripple = small.metrics["water"]["bodies"][0]["ripple"]
    assert ripple["hurst_estimated"] is None and ripple["hurst_method"].startswith("R/S skipped")


def test_midpoint_fbm_recovers_its_hurst_exponent_and_offers_the_papers_form():
    from fractscape.analysis.dimension import hurst_from_variogram

    for h in (0.3, 0.5, 0.8):
        assert hurst_from_variogram(midpoint_fbm(9, hurst=h, seed=1)).hurst == pytest.approx(h, abs=0.1)
    standard, paper = midpoint_fbm(6, hurst=0.5, seed=1), midpoint_fbm(6, hurst=0.5, seed=1, form="paper")
    assert standard[0, 0] == paper[0, 0] and not np.allclose(standard, paper)
    # one level by hand: eq. (12) as printed, (1/√2)(pair) + ε·2^(−H)
    from fractscape._rng import gaussian

    g = np.array([[gaussian(7, 0, i, j) for j in range(3)] for i in range(3)])
    lattice = midpoint_fbm(1, hurst=0.5, seed=7, form="paper")
    k = 2 ** -0.5
    expected_centre = k * (g[0, 0] + g[2, 2]) + k * g[1, 1]
    assert lattice[1, 1] == pytest.approx(expected_centre, abs=1e-12)
    assert lattice[0, 1] == pytest.approx(k * (g[0, 0] + g[0, 2]) + k * g[0, 1], abs=1e-12)
    assert lattice[1, 0] == pytest.approx(k * (g[0, 0] + g[2, 0]) + k * g[1, 0], abs=1e-12)
    std = midpoint_fbm(1, hurst=0.5, seed=7)
    assert std[1, 1] == pytest.approx(0.25 * (g[0, 0] + g[0, 2] + g[2, 0] + g[2, 2]) + k * g[1, 1], abs=1e-12)
    with pytest.raises(ValueError, match="form must be"):
        midpoint_fbm(4, hurst=0.5, seed=1, form="other")


def test_banks_are_shaped_into_their_range_on_a_synthetic_slope():
    rows, cols = 60, 80
    r, c = np.mgrid[0:rows, 0:cols]
    height = 0.05 * c + 0.02 * r                      # a tilted plane, 0 … 5 m
    water = (r - 30) ** 2 + (c - 40) ** 2 < 15 ** 2
    new, depth = carve(height, water, 0.5, level_m=2.0, bank_m=(0.3, 0.8), depth_m=1.0, shelf_m=2.0)
    bank = new[shore_ring(water)] - 2.0
    assert bank.min() >= 0.3 - 1e-12 and bank.max() <= 0.8 + 1e-12
    assert np.all(depth[water] > 0) and depth[water].max() <= 1.0 + 1e-12 and np.all(depth[~water] == 0)
    far = (r - 30) ** 2 + (c - 40) ** 2 > (15 + 8) ** 2   # beyond the 3 m blend (6 cells) and the rim
    assert np.array_equal(new[far], height[far])


def test_ripple_frames_stay_within_the_amplitude():
    rng = np.random.default_rng(1)
    b = rng.uniform(-1, 1, (50, 60))
    phase = rng.uniform(0, 2 * math.pi, (50, 60))
    amp = np.where(rng.uniform(size=(50, 60)) < 0.5, 0.05, 0.0)
    freq = np.full((50, 60), 0.75)
    out = np.empty((50, 60))
    for t in (0.0, 0.37, 1.0, 9.9):
        ripple_frame(b, phase, amp, freq, t, out)
        assert np.all(np.abs(out) <= amp + 1e-15) and np.all(out[amp == 0] == 0)
        np.testing.assert_allclose(out, amp * np.sin(2 * math.pi * 0.75 * t + phase) * b)


SITE = """
name: w
seed: 4
site: {width_m: 40, depth_m: 30, cell_size_m: 0.5}
terrain: {method: layered, dimension: 1.5, layers: [{method: perlin, wavelength_m: 20}]}
"""
PROJECT = SITE + """water:
  duration_s: 1.0
  fps: 5
  bodies:
    - {name: pond, outline: [[10, 8], [30, 7], [34, 18], [24, 25], [9, 20]], dimension: 1.3, transparency: 0.6}
vegetation: {coverage: 0.3}
"""


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return generate_once(tmp_path_factory, "water", PROJECT)


def test_water_outputs_frames_channels_and_report(out):
    import OpenEXR

    report = json.loads((out / "report.json").read_text())
    frames = sorted(p.name for p in out.glob("ripple.*.exr"))
    assert frames == [f"ripple.{i:04d}.exr" for i in range(1, 6)]
    with OpenEXR.File(str(out / "ripple.0003.exr")) as exr:
        header = dict(exr.header())
        y = np.array(exr.channels()["Y"].pixels)
    assert header["fractscape.time_s"] == "0.4" and y.shape == (60, 80) and np.abs(y).max() <= 0.035 + 1e-7
    with OpenEXR.File(str(out / "terrain.exr")) as exr:
        channels = {k: np.array(v.pixels) for k, v in exr.channels().items()}
    mask, depth = channels["water_mask"], channels["water_depth"]
    assert set(np.unique(mask)) == {0.0, 1.0} and np.all(depth[mask == 0] == 0) and depth.max() <= 1.0 + 1e-6
    body = report["metrics"]["water"]["bodies"][0]
    assert body["shoreline"]["met"] and abs(body["shoreline"]["dimension"] - 1.3) <= 0.05
    assert body["bank"]["share_within"] == 1.0
    assert body["area_m2"] == pytest.approx(mask.sum() * 0.25)
    # midpoint fields read about 0.1 low under R/S (docs/water.md); the variogram is the cross-check
    assert body["ripple"]["hurst_target"] == 0.65 and 0.45 < body["ripple"]["hurst_estimated"] < 0.7
    assert 0.45 < body["ripple"]["hurst_variogram"] < 0.8
    # nothing grows on the water or its rim
    with open(out / "plants.csv", newline="") as fh:
        plants = list(csv.DictReader(fh))
    assert plants
    for p in plants:
        r, c = int((30 - float(p["y_m"])) / 0.5), int(float(p["x_m"]) / 0.5)
        assert mask[r, c] == 0


def test_water_glb_passes_the_validator_and_blends(out):
    from fractscape.io.glb import read_glb

    _, header = read_glb(out / "water.glb")
    material = header["materials"][0]
    assert material["alphaMode"] == "BLEND" and material["pbrMetallicRoughness"]["baseColorFactor"][3] == \
        pytest.approx(0.4)
    check = subprocess.run(gltf_validator() + [str(out / "water.glb")], capture_output=True, text=True, timeout=120)
    issues = json.loads(check.stdout)["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues


@pytest.mark.parametrize("body, message", [
    ("{outline: [[1, 1], [5, 1], [5, 5]], area_m2: 10}", "give either outline (a polygon) or area_m2"),
    ("{area_m2: 50, dimension: 1.9}", "water.bodies[0].dimension: expected a number ≥ 1.1 and ≤ 1.7, got 1.9"),
    ("{outline: [[1, 1], [5, 5], [5, 1], [1, 5]]}", "water.bodies[0].outline"),
    ("{area_m2: 50, bank_m: [0.8, 0.3]}", "the range must be [low, high]"),
])
def test_bad_water_bodies_get_one_clear_line(body, message):
    from fractscape.errors import ConfigError

    with pytest.raises(ConfigError) as err:
        parse_project(SITE + f"water:\n  bodies:\n    - {body}\n", file="p.yaml")
    assert message in str(err.value)


def test_an_automatic_basin_sits_at_low_ground_and_ripple_ranges_warn():
    project = parse_project(SITE + "water:\n  bodies:\n    - {area_m2: 60, kind: dynamic, amplitude_m: 0.2}\n")
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    r, c = np.mgrid[0:grid.rows, 0:grid.columns]
    ctx.grids["height"] = 0.02 * (c - 60) ** 2 / 60 + 1.0        # a valley along x = 30 m
    ctx.grids["slope"] = np.zeros(grid.shape)
    run_declared(WaterStage(), ctx)
    mask = ctx.grids["water_mask"] > 0
    assert mask.any() and abs((np.flatnonzero(mask.any(axis=0)).mean() + 0.5) * 0.5 - 30) < 3
    assert any("amplitude_m 0.2 m is outside the paper's dynamic range 0.05–0.1 m" in w for w in ctx.warnings)
    body = ctx.metrics["water"]["bodies"][0]
    assert body["placement"] == "basin" and body["shoreline_area_m2"] == pytest.approx(60, rel=0.35)


def test_ripple_fields_are_generated_at_the_h_that_r_s_measures_as_the_target():
    """Midpoint fields read 0.05–0.1 below their nominal H; the stage corrects for it."""
    from fractscape.analysis.hurst import rescaled_range_hurst
    from fractscape.water.stage import nominal_hurst, rs_increments

    for target in (0.5, 0.65, 0.8):
        nominal = nominal_hurst(target, 8)
        assert nominal > target
        estimates = [rescaled_range_hurst(rs_increments(midpoint_fbm(8, hurst=nominal, seed=s))[0]).hurst
                     for s in (101, 102, 103, 104)]
        plain = [rescaled_range_hurst(rs_increments(midpoint_fbm(8, hurst=target, seed=s))[0]).hurst
                 for s in (101, 102, 103, 104)]
        assert abs(np.mean(estimates) - target) < 0.04, (target, estimates)
        assert np.mean(plain) < target - 0.03                    # without the correction it reads low
