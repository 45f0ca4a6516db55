"""Layered terrain (paper III.B.1): amplitudes from the target dimension, masks, post-processing."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import parse_project
from fractscape.errors import ConfigError
from fractscape.site.frame import SiteGrid
from fractscape.kernels.relax import terrace, thermal_relax
from fractscape.kernels.slope import slope_deg
from fractscape.pipeline import Context
from fractscape.terrain.stage import TerrainStage, auto_octaves, resolve_layers
from tests.conftest import run_declared, with_threads

LAYERED = """
name: layered
seed: 3
site: {width_m: 40, depth_m: 30, cell_size_m: 0.5}
terrain:
  method: layered
  dimension: 1.5
  h_min_m: 0.2
  h_max_m: 3.2
  layers:
    - {method: mandelbrot, scale: macro, window: {centre: [-0.75, 0.0], width: 3.0}}
    - {method: perlin, scale: meso}
    - {method: simplex, scale: micro, fractal: ridged}
    - {method: diamond_square, wavelength_m: 20, weight: 0.5}
"""


def run(text):
    project = parse_project(text)
    ctx = Context(project=project, grid=SiteGrid.from_site(project.config.site))
    run_declared(TerrainStage(), ctx)
    return ctx


def test_amplitudes_follow_wavelength_to_the_power_h():
    project = parse_project(LAYERED)
    layers = resolve_layers(project.config.terrain, SiteGrid.from_site(project.config.site))
    h = 2 - 1.5
    # macro 100 m is λ0; meso 10 m, micro 1 m, diamond-square 20 m with weight 0.5
    assert [layer.amplitude for layer in layers] == pytest.approx(
        [1.0, (10 / 100) ** h, (1 / 100) ** h, 0.5 * (20 / 100) ** h])
    assert layers[0].n_max == 75                              # macro preset: the paper's 50–100
    assert layers[1].gain == 0.5                              # default gain
    assert layers[3].roughness == pytest.approx(2 ** -h)      # null roughness: 2^-H


def test_dimension_moves_energy_between_scales():
    def shares(d):
        project = parse_project(LAYERED.replace("dimension: 1.5", f"dimension: {d}"))
        layers = resolve_layers(project.config.terrain, SiteGrid.from_site(project.config.site))
        total = sum(layer.amplitude for layer in layers)
        return [layer.amplitude / total for layer in layers]
    rough, smooth = shares(1.8), shares(1.2)
    assert rough[2] > smooth[2] and rough[0] < smooth[0]      # higher D: more fine detail


def test_null_gain_follows_the_dimension():
    text = LAYERED.replace("{method: perlin, scale: meso}", "{method: perlin, scale: meso, gain: null}")
    project = parse_project(text)
    layers = resolve_layers(project.config.terrain, SiteGrid.from_site(project.config.site))
    assert layers[1].gain == pytest.approx(2 ** -0.5)
    assert layers[1].octaves == auto_octaves(10.0, 0.5, 2.0) == 4   # 10, 5, 2.5, 1.25 m ≥ 2 cells


def test_layered_height_stays_within_eq5_bounds_and_reports_layers():
    ctx = run(LAYERED)
    h = ctx.grids["height"]
    assert h.min() >= 0.2 and h.max() <= 3.2
    layers = ctx.metrics["terrain"]["layers"]
    assert [layer["method"] for layer in layers] == ["mandelbrot", "perlin", "simplex", "diamond_square"]
    assert sum(layer["amplitude_share"] for layer in layers) == pytest.approx(1.0)
    assert sum(layer["amplitude_m"] for layer in layers) == pytest.approx(3.0)


def test_single_mandelbrot_equals_a_one_layer_stack():
    plain = run("name: x\nsite: {width_m: 20, depth_m: 10}\nterrain: {n_max: 80, window: {centre: [-0.5, 0.1], width: 2.5}}")
    stacked = run("name: x\nsite: {width_m: 20, depth_m: 10}\nterrain:\n  method: layered\n  layers:\n"
                  "    - {method: mandelbrot, n_max: 80, window: {centre: [-0.5, 0.1], width: 2.5}}\n")
    assert np.array_equal(plain.grids["height"], stacked.grids["height"])


def test_a_mask_limits_a_layer_to_its_polygon():
    base = LAYERED.replace("    - {method: diamond_square, wavelength_m: 20, weight: 0.5}\n", "")
    masked = base.replace("{method: perlin, scale: meso}",
                          "{method: perlin, scale: meso, weight: 3, mask: {polygon: [[0, 0], [20, 0], [20, 30], [0, 30]]}}")
    unmasked = base.replace("{method: perlin, scale: meso}", "{method: perlin, scale: meso, weight: 3}")
    a, b = (run(t).grids["height"] for t in (masked, unmasked))
    # cell centres west of x = 20 m (columns 0–39) are inside: the same field there;
    # east of it the perlin layer is gone
    assert np.array_equal(a[:, :40], b[:, :40])
    assert np.all(a[:, 40:] != b[:, 40:])


def test_every_method_is_identical_for_one_and_two_threads():
    one = with_threads(1, run, LAYERED)
    two = with_threads(2, run, LAYERED)
    for name in ("height", "slope", "dimension"):
        assert np.array_equal(one.grids[name], two.grids[name]), name


def test_thermal_relaxation_caps_the_slope_and_keeps_volume():
    rng = np.random.default_rng(0)
    h = rng.normal(size=(50, 70)).cumsum(0).cumsum(1) * 0.05
    relaxed, sweeps, converged = thermal_relax(h, cell_size_m=0.5, talus_deg=20.0, iterations=20000)
    assert converged
    assert slope_deg(relaxed, 0.5).max() <= 20.0 + 1e-6 < slope_deg(h, 0.5).max()
    assert relaxed.sum() == pytest.approx(h.sum(), rel=1e-12)
    assert relaxed.min() >= h.min() and relaxed.max() <= h.max()
    assert np.array_equal(with_threads(1, thermal_relax, h, cell_size_m=0.5, talus_deg=20.0, iterations=50)[0],
                          with_threads(2, thermal_relax, h, cell_size_m=0.5, talus_deg=20.0, iterations=50)[0])
    assert 0 < sweeps < 20000


def test_terrace_steps():
    h = np.linspace(0.0, 2.0, 201)
    t = terrace(h, base_m=0.0, step_m=0.5, riser=0.2)
    assert np.all(t <= h + 1e-12) and t.min() >= 0.0
    assert t[10] == 0.0 and t[60] == 0.5              # 0.1 m and 0.6 m lie on treads
    assert np.allclose(terrace(h, base_m=0.0, step_m=0.5, riser=1.0), h)


def test_post_operations_run_in_the_pipeline():
    ctx = run(LAYERED + "  post:\n    - {op: thermal, talus_deg: 25}\n    - {op: terrace, step_m: 0.25, riser: 0.5}\n")
    post = ctx.metrics["terrain"]["post"]
    assert [p["op"] for p in post] == ["thermal", "terrace"]
    assert post[0]["max_slope_deg_after"] <= 25.0 + 1e-6


@pytest.mark.parametrize("text, message", [
    ("terrain: {method: layered}", "terrain.layers: method: layered needs at least one layer"),
    ("terrain: {layers: [{method: perlin, scale: meso}]}", "terrain.method: layers are given: set method: layered"),
    ("terrain: {method: layered, layers: [{method: perlin}]}", "terrain.layers[0].wavelength_m: a perlin layer needs wavelength_m or scale"),
    ("terrain: {method: layered, layers: [{method: perlin, scale: mezzo}]}", "did you mean 'meso'?"),
    ("terrain: {method: layered, dimension: 2.0, layers: [{method: perlin, scale: meso}]}", "terrain.dimension: expected a number > 1 and < 2"),
    ("terrain: {post: [{op: thermal, talus_deg: 95}]}", "terrain.post[0].talus_deg: expected a number > 0 and < 90"),
    ("terrain: {method: layered, layers: [{method: perlin, scale: meso, mask: {polygon: [[0, 0], [1, 1]]}}]}",
     "terrain.layers[0].mask.polygon: expected a list of at least 3 [x, y] points"),
])
def test_layer_errors_name_the_entry(text, message):
    with pytest.raises(ConfigError) as info:
        parse_project("name: x\nsite: {width_m: 20, depth_m: 10}\n" + text + "\n", "p.yaml")
    assert any(message in p.format() for p in info.value.problems), [p.format() for p in info.value.problems]


def test_layered_project_generates_end_to_end(tmp_path):
    path = tmp_path / "layered.yaml"
    path.write_text(LAYERED)
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "-q"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["metrics"]["terrain"]["dimension"]["target_profile_d"] == 1.5
    assert math.isfinite(report["metrics"]["terrain"]["dimension"]["profile_d"])


def test_a_mask_that_covers_nothing_leaves_the_layer_flat():
    base = LAYERED.replace("    - {method: diamond_square, wavelength_m: 20, weight: 0.5}\n", "")
    far = base.replace("{method: perlin, scale: meso}",
                       "{method: perlin, scale: meso, mask: {polygon: [[0.01, 0.01], [0.2, 0.01], [0.01, 0.2]]}}")
    without = base.replace("{method: perlin, scale: meso}", "{method: perlin, scale: meso, weight: 0}")
    grid = SiteGrid.from_site(parse_project(base).config.site)
    a = [layer.amplitude for layer in resolve_layers(parse_project(base).config.terrain, grid)]
    a_without = sum(layer.amplitude for layer in resolve_layers(parse_project(without).config.terrain, grid))
    relief, h_min = 3.0, 0.2
    # the other layers' sum, recovered from the run without the perlin layer
    others = (run(without).grids["height"] - h_min) / relief * a_without
    expected = h_min + relief * (others + a[1] * 0.5) / sum(a)     # perlin flat at its mid level 0.5
    np.testing.assert_allclose(run(far).grids["height"], expected, atol=1e-12)


def test_feathered_and_inverted_masks():
    from fractscape.site.rasterise import polygon_mask
    grid = SiteGrid(rows=30, columns=40, cell_size_m=0.5)          # 20 m × 15 m
    west = [[0, 0], [10, 0], [10, 15], [0, 15]]
    hard = polygon_mask(grid, west)
    soft = polygon_mask(grid, west, feather_m=2.0)
    assert hard[:, :20].min() == 1 and hard[:, 20:].max() == 0
    # cell centre x = 10.25 m is 0.25 m outside: weight 1 − 0.25/2; x = 12.25 m and beyond: 0
    assert soft[5, 20] == pytest.approx(0.875) and soft[5, 24:].max() == 0.0
    assert np.array_equal(polygon_mask(grid, west, invert=True), 1 - hard)
    assert polygon_mask(grid, [[100, 100], [200, 100], [200, 200]], feather_m=5).max() == 0.0


def test_a_masked_layer_leaves_no_step_at_the_mask_edge():
    base = LAYERED.replace("    - {method: diamond_square, wavelength_m: 20, weight: 0.5}\n", "")
    masked = run(base.replace("{method: perlin, scale: meso}",
                              "{method: perlin, scale: meso, weight: 3, mask: {polygon: [[0, 0], [20, 0], [20, 30], [0, 30]]}}"))
    h = masked.grids["height"]
    # mean height on either side of x = 20 m differs by far less than the perlin layer's amplitude
    amplitude = masked.metrics["terrain"]["layers"][1]["amplitude_m"]
    assert abs(h[:, 30:40].mean() - h[:, 40:50].mean()) < 0.25 * amplitude


def test_thermal_relaxation_that_runs_out_of_sweeps_warns(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(LAYERED + "  post:\n    - {op: thermal, talus_deg: 5, iterations: 3}\n")
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "-q"], catch_exceptions=False)
    assert result.exit_code == 0
    assert "warning: terrain.post[0]: thermal relaxation stopped after 3 sweeps" in result.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["metrics"]["terrain"]["post"][0]["converged"] is False
    assert any("thermal relaxation stopped" in w for w in report["warnings"])


@pytest.mark.parametrize("text, message", [
    ("terrain: {method: layered, layers: [{method: perlin, scale: meso, weight: 0}]}",
     "terrain.layers: every layer has weight 0"),
    ("terrain: {method: layered, layers: [{method: perlin, wavelength_m: 0.1}]}",
     "terrain.layers[0].wavelength_m: 0.1 m is below the cell size (0.5 m)"),
    ("terrain: {method: layered, layers: [{method: diamond_square, wavelength_m: 100000}]}",
     "terrain.layers[0].wavelength_m: 100000 m exceeds twice the site's longer side (20 m)"),
    ("terrain: {method: layered, layers: [{method: perlin, wavelength_m: 10, octaves: 16, lacunarity: 8}]}",
     "terrain.layers[0].octaves: 16 octaves reach"),
    ("terrain: {method: layered, layers: [{method: perlin, scale: meso, roughness: 0.5}]}",
     "terrain.layers[0].roughness: applies to diamond_square layers only, not perlin"),
    ("terrain: {method: layered, layers: [{method: diamond_square, scale: meso, n_max: 50}]}",
     "terrain.layers[0].n_max: applies to mandelbrot layers only, not diamond_square"),
])
def test_layer_scales_and_fields_are_checked(text, message):
    with pytest.raises(ConfigError) as info:
        parse_project("name: x\nsite: {width_m: 20, depth_m: 10}\n" + text + "\n", "p.yaml")
    assert any(message in p.format() for p in info.value.problems), [p.format() for p in info.value.problems]


def test_sites_need_four_cells_a_side():
    with pytest.raises(ConfigError) as info:
        parse_project("name: x\nsite: {width_m: 1.5, depth_m: 10}\n", "p.yaml")
    assert "site.width_m: 1.5 m is not a whole multiple (≥ 4) of cell_size_m = 0.5 m; try 2" in \
        info.value.problems[0].format()
    assert run("name: x\nsite: {width_m: 2, depth_m: 2}\n").grids["height"].shape == (4, 4)


def test_a_masked_post_operation_changes_only_its_polygon():
    post = "  post:\n    - {op: terrace, step_m: 0.5, riser: 0.1, mask: {polygon: [[0, 0], [20, 0], [20, 30], [0, 30]]}}\n"
    plain, terraced = run(LAYERED).grids["height"], run(LAYERED + post).grids["height"]
    assert np.array_equal(plain[:, 40:], terraced[:, 40:])          # east of x = 20 m untouched
    assert not np.array_equal(plain[:, :40], terraced[:, :40])
    assert np.all(terraced[:, :40] <= plain[:, :40] + 1e-12)        # terracing never raises ground


@pytest.mark.parametrize("polygon, message", [
    ("[[0, 0], [30, 0], [30, 10]]", "terrain.layers[0].mask.polygon: vertex 1 (30, 0) lies outside the 20 × 10 m site"),
    ("[[0, 0], [10, 10], [10, 0], [0, 10]]", "terrain.layers[0].mask.polygon: crosses itself: edge 0–1 meets edge 2–3"),
    ("[[0, 0], [5, 5], [10, 10]]", "terrain.layers[0].mask.polygon: has zero area"),
])
def test_mask_polygons_must_be_simple_and_on_the_site(polygon, message):
    with pytest.raises(ConfigError) as info:
        parse_project("name: x\nsite: {width_m: 20, depth_m: 10}\nterrain: {method: layered, layers: "
                      f"[{{method: perlin, scale: meso, mask: {{polygon: {polygon}}}}}]}}\n", "p.yaml")
    assert any(message in p.format() for p in info.value.problems), [p.format() for p in info.value.problems]


def test_self_intersection_finds_crossings_and_accepts_simple_shapes():
    from fractscape.config.polygons import self_intersection
    square = [[0, 0], [4, 0], [4, 4], [0, 4]]
    assert self_intersection(square) is None
    star = [[np.cos(a) * (1 + (k % 2)), np.sin(a) * (1 + (k % 2))] for k, a in enumerate(np.linspace(0, 2 * np.pi, 41)[:-1])]
    assert self_intersection(star) is None                       # concave but simple
    bow = [[0, 0], [4, 4], [4, 0], [0, 4]]
    assert self_intersection(bow) == (0, 2)
    spiral = [[np.cos(t) * t, np.sin(t) * t] for t in np.linspace(0.1, 30, 1500)]   # closing edge crosses the turns
    assert self_intersection(spiral) is not None
