"""The design layer: zones and their templates, shaping, paths, utilisation, constraints, --strict."""

import json
import math
import subprocess
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import parse_project
from fractscape.site.frame import SiteGrid
from fractscape.site.rasterise import polygon_mask
from fractscape.design.presets import resolve_zone, templates_table
from tests.conftest import generate_once, gltf_validator

SITE = """\
    name: design test
    seed: 11
    site: {width_m: 40, depth_m: 30, cell_size_m: 0.5}
    terrain:
      method: layered
      h_min_m: 0.0
      h_max_m: 3.0
      layers:
        - {method: perlin, wavelength_m: 12, weight: 1.0}
      post:
        - {op: thermal, talus_deg: 30}
    vegetation:
      species:
        - {name: camphor, weight: 2}
        - {name: ginkgo}
        - {name: zelkova}
        - {name: nandina}
        - {name: azalea}
        - {name: zoysia_lawn}
    entrances:
      - {name: gate, point: [0, 15]}
    zones:
      - {name: rest, function: leisure, group: elderly, polygon: [[2, 2], [18, 2], [18, 14], [2, 14]]}
      - {name: wood, function: ecological, polygon: [[22, 2], [38, 2], [38, 28], [22, 28]]}
      - {name: square, function: social, polygon: [[2, 15], [21, 15], [21, 29], [2, 29]]}
    """


def project(text=SITE, overrides=()):
    return parse_project(textwrap.dedent(text), "p.yaml", overrides=list(overrides))


@pytest.fixture(scope="module")
def design_out(tmp_path_factory):
    return generate_once(tmp_path_factory, "design", textwrap.dedent(SITE))


@pytest.fixture(scope="module")
def report(design_out):
    return json.loads((design_out / "report.json").read_text())


# --- templates -----------------------------------------------------------------------------------

def test_a_zone_takes_the_tighter_limit_of_its_function_and_group():
    config = project(SITE.replace("group: elderly", "group: children")).config
    rest = resolve_zone(config.zones[0])
    assert (rest.slope_min_deg, rest.slope_max_deg) == (5.0, 8.0)      # children 5–10° ∩ leisure < 8°
    assert rest.relief_max_m == 0.5 and rest.n_max == 120 and rest.elevation_coefficient == 0.4
    assert rest.perturbation == 0.3
    assert "children template" in rest.sources["slope_min_deg"] and "leisure template" in rest.sources["slope_max_deg"]


def test_zone_keys_override_the_templates():
    text = SITE.replace("group: elderly, polygon", "group: elderly, slope_max_deg: 6.5, coverage: 0.1, polygon")
    rest = resolve_zone(project(text).config.zones[0])
    assert rest.slope_max_deg == 6.5 and rest.sources["slope_max_deg"] == "zone"
    assert rest.coverage == 0.1 and rest.growth_length == 1.8


def test_conflicting_templates_are_one_clear_line(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE).replace("group: elderly", "group: youth"))
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "zones[0].coverage" in lines[0] and "youth template" in lines[0] \
        and "coverage_max 0.3" in lines[0]


@pytest.mark.parametrize("edit, where", [
    (("[22, 2], [38, 2]", "[15, 2], [38, 2]"), "zones[1].polygon: overlaps zone 'rest'"),
    (("point: [0, 15]", "point: [10, 15]"), "entrances[0].point: (10, 15) is 10.0 m from the site's edge"),
])
def test_site_plan_mistakes_are_named(tmp_path, edit, where):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE).replace(*edit))
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2 and where in result.output, result.output


def test_templates_command_lists_every_preset_with_its_source():
    result = CliRunner().invoke(main, ["templates"])
    assert result.exit_code == 0
    for name in ("leisure", "ecological", "social", "children", "elderly", "youth"):
        assert f"{name} (" in result.output
    rows = {(r["template"], r["key"]): r for r in templates_table()}
    assert rows[("leisure", "n_max")]["value"] == 120 and "IV.A.1" in rows[("leisure", "n_max")]["source"]
    assert rows[("youth", "coverage")]["value"] == 0.4
    one = CliRunner().invoke(main, ["templates", "elderly", "--json"])
    assert {r["key"] for r in json.loads(one.output)} == {"slope_max_deg", "growth_length"}


# --- rasterisation -------------------------------------------------------------------------------

@pytest.mark.parametrize("polygon", [
    [[2.0, 2.0], [18.0, 2.0], [18.0, 14.0], [2.0, 14.0]],                              # on cell edges
    [[1.0, 1.0], [9.0, 1.0], [9.0, 4.0], [4.0, 4.0], [4.0, 9.0], [1.0, 9.0]],          # L-shape
    [[10.0, 5.0], [15.0, 10.0], [10.0, 15.0], [5.0, 10.0]],                            # 45° diamond
    [[3.3, 2.7], [17.9, 4.1], [12.2, 13.6]],                                           # any triangle
])
def test_zone_rasterisation_keeps_the_polygon_area_within_a_cell(polygon):
    grid = SiteGrid(rows=40, columns=40, cell_size_m=0.5)
    inside = polygon_mask(grid, polygon) > 0.5
    x, y = np.asarray(polygon).T
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    cells = inside.sum() * 0.25
    perimeter = np.hypot(np.diff(np.append(x, x[0])), np.diff(np.append(y, y[0]))).sum()
    # cells whose centre falls inside: exact for outlines on cell edges and 45° diagonals through
    # corners; for any outline the error stays within a cell's worth per cell of perimeter crossed, on average
    # it cancels: allow one cell area plus a small share of the perimeter band
    assert abs(cells - area) <= 0.25 + 0.05 * perimeter * 0.5


# --- shaping -------------------------------------------------------------------------------------

def _shaped(text=SITE):
    from fractscape.pipeline import Context, run_stages

    p = project(text)
    ctx = run_stages(Context(project=p, grid=SiteGrid.from_site(p.config.site)), ["site", "terrain"])
    before = {k: v.copy() for k, v in ctx.grids.items()}
    run_stages(ctx, ["zones"])
    return ctx, before


def test_shaping_meets_each_zones_slope_and_relief_limits_on_rough_terrain():
    ctx, before = _shaped()
    layout = ctx.objects["layout"]
    rest = layout.inside[0]
    assert np.percentile(before["slope"][rest], 95) > 10.0             # the raw terrain is too rough
    assert np.percentile(ctx.grids["slope"][rest], 95) <= 5.0 + 1e-6    # elderly: < 5°
    h = ctx.grids["height"][rest]
    assert np.percentile(h, 95) - np.percentile(h, 5) <= 0.5           # leisure: < 0.5 m
    shaping = ctx.metrics["zones"]["shaping"]
    assert all(not z["residual"] for z in shaping["zones"])
    assert shaping["zones"][0]["elevation_coefficient"] <= shaping["zones"][0]["elevation_coefficient_start"] == 0.4


def test_a_lower_slope_bound_gets_mounds_within_the_band():
    ctx, _ = _shaped(SITE.replace("group: elderly", "group: children"))
    rest = ctx.objects["layout"].inside[0]
    slope = ctx.grids["slope"][rest]
    assert np.percentile(slope, 50) >= 5.0 and np.percentile(slope, 95) <= 8.0 + 1e-6
    assert ctx.metrics["zones"]["shaping"]["zones"][0]["mounds"]["slope_deg"] <= 8.0


def test_the_blend_band_adds_no_slope_spike_around_a_zone():
    from scipy.ndimage import distance_transform_edt

    ctx, before = _shaped()
    layout = ctx.objects["layout"]
    cell = ctx.grid.cell_size_m
    outside = distance_transform_edt(~layout.inside[0]) * cell
    ring = (outside > 0) & (outside <= ctx.config.design.blend_m + 3.0) & (layout.zone_id == 0)
    # shaping only softens the ground around the zone: no slope there exceeds what the terrain had
    assert ctx.grids["slope"][ring].max() <= before["slope"][ring].max() + 0.5
    # and the zone's edge cells stay within its limit (no cliff at the edge)
    edge = layout.inside[0] & (distance_transform_edt(layout.inside[0]) * cell <= 1.0)
    assert ctx.grids["slope"][edge].max() <= 5.0 + 1e-6


def test_shaping_reports_what_it_could_not_meet():
    # an impossible limit: 0.01 m of relief with mounds of at least 5°
    text = SITE.replace("group: elderly, polygon", "group: children, relief_max_m: 0.01, polygon")
    ctx, _ = _shaped(text)
    record = ctx.metrics["zones"]["shaping"]["zones"][0]
    assert ctx.metrics["zones"]["shaping"]["rounds"] == ctx.config.design.rounds
    assert {r["constraint"] for r in record["residual"]} & {"relief_max_m", "slope_min_deg"}
    assert any("shaping rounds" in w for w in ctx.warnings)


# --- utilisation ---------------------------------------------------------------------------------

def test_utilisation_on_a_hand_made_site():
    from fractscape.analysis.utilisation import utilisation
    from fractscape.site.layout import SiteLayout
    from fractscape.design.presets import ResolvedZone

    rows, cols = 10, 20                         # 1 m cells, 200 m²
    left = np.zeros((rows, cols), bool)
    left[:, :10] = True
    right = ~left
    def zone(name, function, **values):
        keys = {"slope_max_deg": None, "slope_min_deg": None, "open_space_m2": None}
        keys.update(values)
        return ResolvedZone(0, name, function, None, (), keys, {k: "test" for k in keys}, "p95", "p50")
    layout = SiteLayout(zones=[zone("lawn", "leisure", slope_max_deg=8.0), zone("wood", "ecological")],
                        inside=[left, right], weight=[left * 1.0, right * 1.0],
                        zone_id=np.where(left, 1, 2), buildings=np.zeros((rows, cols), bool),
                        hard=np.zeros((rows, cols), bool), no_water=np.zeros((rows, cols), bool))
    slope = np.zeros((rows, cols))
    slope[:, 0:2] = 20.0                        # 20 m² of the lawn too steep
    water = np.zeros((rows, cols), bool)
    water[0:5, 15:20] = True                    # 25 m² of the wood is water (not ground)
    reach = np.zeros((rows, cols))
    reach[:, 8:10] = np.inf                     # 20 m² of the lawn out of reach
    use = utilisation(layout, slope=slope, canopy=np.zeros((rows, cols)), water=water, reach=reach, cell_area=1.0)
    lawn, wood = use["zones"]
    assert lawn["area_m2"] == 100 and lawn["meets_function_m2"] == 80 and lawn["effective_m2"] == 60
    assert lawn["path_coverage"] == pytest.approx(0.8) and lawn["utilisation"] == pytest.approx(0.6)
    assert wood["area_m2"] == 75 and wood["effective_m2"] == 75 and wood["path_coverage"] == 1.0
    assert use["effective_m2"] == 135 and use["utilisation"] == pytest.approx(135 / 200)
    assert use["path_coverage"] == pytest.approx((80 + 75) / 175)


# --- the generated design ------------------------------------------------------------------------

def test_every_zone_has_its_constraints_checked_with_target_measure_and_verdict(report):
    design = report["metrics"]["design"]
    by_zone = {z["zone"]: {c["constraint"]: c for c in z["checks"]} for z in design["zones"]}
    assert {"slope_max_deg", "relief_max_m", "coverage", "coverage_max", "no_water", "path_coverage"} \
        <= set(by_zone["rest"])
    assert {"arbor_species", "shrub_species", "theta_range_deg", "coverage"} <= set(by_zone["wood"])
    assert {"open_space_m2", "relief_max_m"} <= set(by_zone["square"])
    for checks in by_zone.values():
        for c in checks.values():
            assert c["target"] and c["statistic"] and isinstance(c["passed"], bool)
    assert design["passed"], design["failed"]
    site = {c["constraint"]: c for c in design["site"]}
    assert site["zones_reached"]["passed"]
    # held by construction: reported apart, not counted among the constraints, still measured
    invariants = {c["constraint"]: c for c in design["invariants"]}
    assert {"no_plants_on_water", "no_plants_on_buildings", "no_plants_on_paths"} <= set(invariants)
    assert not set(invariants) & set(site)
    assert invariants["no_plants_on_paths"]["measured"] == 0 and all(c["passed"] for c in invariants.values())


def test_zones_get_their_own_coverage_species_and_branching_angles(report, design_out):
    import csv

    design = {z["zone"]: {c["constraint"]: c for c in z["checks"]} for z in report["metrics"]["design"]["zones"]}
    assert design["wood"]["coverage"]["measured"] == pytest.approx(0.45, abs=0.05)
    assert design["rest"]["coverage"]["measured"] == pytest.approx(0.20, abs=0.05)
    assert 3 <= design["wood"]["arbor_species"]["measured"] <= 5
    low, high = design["wood"]["theta_range_deg"]["measured"]
    assert 30.0 - 1e-6 <= low and high <= 60.0 + 1e-6
    with open(design_out / "plants.csv", newline="") as fh:
        zones = {row["zone"] for row in csv.DictReader(fh)}
    assert {"rest", "wood", "square"} <= zones
    # the elderly's tall arbors: trunks 1.8 × L0 in the rest zone only
    tall = [v for v in report["metrics"]["vegetation"]["variants"] if v["parameters"]["trunk_factor"] == 1.8]
    assert tall and all("_z" in v["name"] for v in tall)


def test_paths_reach_the_zones_and_make_them_accessible(report, design_out):
    import OpenEXR

    paths = report["metrics"]["paths"]
    assert not paths["unreachable"] and {r["zone"] for r in paths["routes"]} == {"rest", "wood", "square"}
    assert all(r["max_grade"] <= 1 / 12 + 1e-9 for r in paths["routes"])
    with OpenEXR.File(str(design_out / "terrain.exr")) as exr:
        path = np.array(exr.channels()["path"].pixels)
        zone = np.array(exr.channels()["zone"].pixels)
    assert path.sum() * 0.25 == pytest.approx(paths["area_m2"]) and set(np.unique(zone)) == {0, 1, 2, 3}
    assert report["metrics"]["design"]["utilisation"]["path_coverage"] >= 0.9


def test_the_conventional_layout_is_measured_beside_the_design(report):
    design = report["metrics"]["design"]
    base = design["conventional"]
    assert base["trees"] > 0 and base["tree_species"] == "camphor"
    assert 0.0 <= base["utilisation"] <= 1.0 and base["slope_deg_p95"] < 2.0      # flat grading
    # one species in rows: its Shannon index is 0 by construction, said so and not compared
    assert base["diversity"]["bits"] == 0.0 and "by construction" in base["diversity"]["note"]
    assert "shannon_bits" not in design["comparison"] and design["diversity"]["bits"] > 1.0
    assert "paper" in design["paper_reference"]["source"]


def test_scene_glb_holds_the_whole_design_and_passes_the_validator(design_out):
    import trimesh

    scene = trimesh.load(design_out / "scene.glb")
    names = set(scene.graph.nodes)
    assert {"terrain", "vegetation"} <= names
    command = gltf_validator()
    result = subprocess.run([*command, str(design_out / "scene.glb")], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert json.loads(result.stdout)["issues"]["numErrors"] == 0


def test_strict_exits_3_when_a_constraint_fails_and_warnings_as_errors_2(tmp_path):
    path = tmp_path / "p.yaml"
    text = textwrap.dedent(SITE).replace("{name: wood, function: ecological,",
                                         "{name: wood, function: ecological, coverage: 0.95, coverage_max: 1.0,")
    path.write_text(text)
    runner = CliRunner()
    loose = runner.invoke(main, ["generate", str(path), "-o", str(tmp_path / "a"), "-q"])
    assert loose.exit_code == 0 and "design constraint failed: wood: coverage" in loose.output
    strict = runner.invoke(main, ["generate", str(path), "-o", str(tmp_path / "b"), "-q", "--strict"])
    assert strict.exit_code == 3 and "error: design constraint failed: wood: coverage" in strict.output
    assert (tmp_path / "b" / "report.json").is_file()            # the outputs are still written
    path.write_text(textwrap.dedent(SITE).replace("terrain:\n", "terrain:\n  n_max: 20\n", 1))
    ranged = runner.invoke(main, ["generate", str(path), "-o", str(tmp_path / "c"), "-q", "--warnings-as-errors"])
    assert ranged.exit_code == 2 and "terrain.n_max" in ranged.output and not (tmp_path / "c").exists()


def test_water_keeps_out_of_leisure_zones_and_youth_zones_set_the_ripple(tmp_path_factory):
    import OpenEXR

    text = textwrap.dedent(SITE) + textwrap.dedent("""\
        water:
          bodies:
            - {name: fountain, kind: dynamic, outline: [[27, 17], [33, 17], [33, 23], [27, 23]]}
            - {name: basin, area_m2: 20}
        """)
    text = text.replace("{name: wood, function: ecological,", "{name: wood, function: ecological, group: youth,")
    out = generate_once(tmp_path_factory, "design_water", text)
    report = json.loads((out / "report.json").read_text())
    with OpenEXR.File(str(out / "terrain.exr")) as exr:
        water = np.array(exr.channels()["water_mask"].pixels) > 0.5
        zone = np.array(exr.channels()["zone"].pixels)
    assert water.any() and not (water & (zone == 1)).any()         # rest (leisure) stays dry
    fountain, basin = report["metrics"]["water"]["bodies"]
    assert basin["ripple"]["frequency_source"].startswith("middle of the static range")
    assert fountain["ripple"]["frequency_hz"] == 0.8 and "youth template" in fountain["ripple"]["frequency_source"]
    checks = {c["constraint"]: c for z in report["metrics"]["design"]["zones"] if z["zone"] == "wood"
              for c in z["checks"]}
    assert checks["dynamic_water"]["passed"] and checks["dynamic_water"]["measured"] == 0.0


# --- edge cases a user will hit ------------------------------------------------------------------

@pytest.mark.parametrize("edit, where", [
    (("zones:\n", "zones:\n  - {name: tiny, function: leisure, polygon: [[29.1, 1.1], [29.2, 1.1], [29.15, 1.2]]}\n"),
     "zones[0].polygon: covers no cell centre"),
    (("entrances:\n", "buildings:\n  - {name: lodge, polygon: [[0, 9], [1.5, 9], [1.5, 11], [0, 11]]}\nentrances:\n"
      "  - {name: side, point: [0, 10]}\n"), "entrances[0].point: lies on building 'lodge'"),
])
def test_plans_that_cannot_be_built_are_refused_before_generating(tmp_path, edit, where):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE).replace(*edit, 1))
    result = CliRunner().invoke(main, ["validate", str(path)])
    assert result.exit_code == 2 and where in result.output, result.output


def test_a_youth_zone_without_dynamic_water_fails_its_check_without_crashing(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE).replace("{name: wood, function: ecological,",
                                                  "{name: wood, function: ecological, group: youth,"))
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "-q", "--strict"])
    assert result.exit_code == 3, result.output
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    wood = next(z for z in report["metrics"]["design"]["zones"] if z["zone"] == "wood")
    water = next(c for c in wood["checks"] if c["constraint"] == "dynamic_water")
    assert water["measured"] is None and not water["passed"] and "has none" in water["statistic"]


def test_zone_caps_hold_against_the_neighbours_canopies():
    from fractscape.pipeline import Context, run_stages

    text = SITE.replace("{name: rest, function: leisure, group: elderly,",
                        "{name: rest, function: leisure, group: elderly, coverage: 0, coverage_max: 0.02,")
    p = project(text)
    ctx = run_stages(Context(project=p, grid=SiteGrid.from_site(p.config.site)))
    rest = ctx.objects["layout"].inside[0]
    assert ctx.grids["vegetation"][rest].mean() <= 0.02 + 1e-9
    assert "rest" not in ctx.objects["plants"].zone
    # the ground around it is still planted
    assert ctx.metrics["vegetation"]["plants"] > 10


def test_without_vegetation_the_planting_checks_are_not_applicable(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE).replace("vegetation:\n", "vegetation:\n  enabled: false\n"))
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "-q", "--strict"])
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    names = {c["constraint"] for z in report["metrics"]["design"]["zones"] for c in z["checks"]}
    assert not names & {"coverage", "arbor_species", "shrub_species", "theta_range_deg"}
    assert result.exit_code == 0, report["metrics"]["design"]["failed"]


def test_a_design_is_byte_identical_for_one_and_two_threads(tmp_path):
    import hashlib

    from fractscape import _jit

    if _jit.max_threads() < 2:
        pytest.skip("needs 2 threads")
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(SITE))
    digests = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}"
        result = CliRunner().invoke(main, ["generate", str(path), "-o", str(out), "-q", "--threads", str(threads)])
        assert result.exit_code == 0, result.output
        digests.append({p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir()
                        if p.name != "report.json"})
    assert digests[0] == digests[1] and "scene.glb" in digests[0]


def test_the_conventional_grading_is_the_least_squares_plane_of_the_dry_cells():
    from fractscape.design.conventional import flat_grading

    rng = np.random.default_rng(5)
    height = rng.random((30, 40)) + np.arange(40) * 0.05
    dry = rng.random((30, 40)) > 0.3
    rr, cc = np.mgrid[0:30, 0:40]
    a = np.stack([np.ones(dry.sum()), cc[dry], rr[dry]], axis=1)
    coef = np.linalg.lstsq(a, height[dry], rcond=None)[0]
    assert np.allclose(flat_grading(height, dry), coef[0] + coef[1] * cc + coef[2] * rr, rtol=0, atol=1e-12)
    # dry cells along one row: the plane follows the row and is level across it
    line = np.zeros((30, 40), dtype=bool)
    line[7] = True
    plane = flat_grading(height, line)
    assert np.allclose(plane[0], plane[29]) and np.allclose(plane[7], np.polyval(np.polyfit(np.arange(40), height[7], 1), np.arange(40)))


def test_spurs_branch_off_the_network_and_the_grown_network_is_paved_and_reached_as_if_built_at_once():
    """The network grows spur by spur (paved in a window, reach searched from the new cells only);
    the result must be what paving and searching the whole network at once gives, bit for bit."""
    from fractscape.design.routing import _crossed_cells, rasterise_paths, reach_distance
    from fractscape.pipeline import Context, run_stages

    p = project(overrides=["design.reach_m=3", "design.path_coverage_min=0.95"])
    ctx = run_stages(Context(project=p, grid=SiteGrid.from_site(p.config.site)), ["site", "terrain", "zones", "paths"])
    net, design = ctx.objects["paths"]["network"], p.config.design
    spurs = [(zone, k, r) for zone, k, r in net.routes if k is not None]
    assert len(spurs) >= 3
    centre = np.zeros(ctx.grid.shape, bool)
    gate = tuple(r.cells[0] for _, k, r in net.routes if k is None)[0]
    for _, k, r in net.routes:
        if k is not None:       # a spur starts on the network built before it (source -1), or at the entrance
            assert (r.source == -1 and centre[tuple(r.cells[0])]) or (r.source == 0 and tuple(r.cells[0]) == gate)
        centre |= _crossed_cells(r.cells, ctx.grid.shape)
    froms = {r["from"] for r in ctx.metrics["paths"]["routes"] if r["spur"] is not None}
    assert froms <= {"gate", "network"} and "network" in froms
    at_once = (rasterise_paths(centre, 0.5, design.path_width_m) & ~net.blocked) | net.fixed
    assert np.array_equal(net.path, at_once)
    reach = reach_distance(ctx.grids["height"], 0.5, at_once, blocked=net.blocked, max_grade=design.reach_grade,
                           limit_m=design.reach_m)
    assert np.array_equal(net.reach, reach)
