"""The vegetation stage: placement rules (paper III.B.2), spacing, coverage (eq. (10)),
diversity (Table 5), plants on the surface, outputs (instanced glb, tables, EXR channel)."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner

from fractscape.analysis.vegetation import coverage_sum, coverage_union, shannon_index
from fractscape.cli import main
from fractscape.project import parse_project
from fractscape.site.frame import SiteGrid
from fractscape.kernels.placement import stamp_disks
from fractscape.pipeline import Context
from fractscape.site.rasterise import sample_bilinear
from fractscape.vegetation import stage as vegetation
from fractscape.vegetation.regions import reserve_species
from fractscape.vegetation.stage import VegetationStage, shrub_share, variant_keys
from tests.conftest import generate_once, gltf_validator, run_declared, with_threads

SITE = """
name: v
seed: 3
site: {width_m: 40, depth_m: 30, cell_size_m: 0.5}
"""


def stage_on(slope_deg, *, vegetation="", height=None, dimension=1.3, extra=""):
    """Run the vegetation stage alone on synthetic grids (height, slope, dimension)."""
    project = parse_project(SITE + extra + (f"vegetation:\n{vegetation}" if vegetation else ""))
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    shape = grid.shape
    ctx.grids["slope"] = np.broadcast_to(np.asarray(slope_deg, float), shape).copy()
    ctx.grids["height"] = np.zeros(shape) if height is None else height
    ctx.grids["dimension"] = np.full(shape, dimension)
    run_declared(VegetationStage(), ctx)
    return ctx


def kinds_of(ctx):
    plants = ctx.objects["plants"]
    return [plants.species_info[n].kind for n in plants.species], plants


def test_a_30_degree_ramp_gets_only_drought_tolerant_shrubs():
    ctx = stage_on(30.0)
    kinds, plants = kinds_of(ctx)
    assert len(plants) > 20 and set(kinds) == {"shrub"}
    assert all(plants.species_info[n].drought_tolerant for n in plants.species)
    assert ctx.metrics["vegetation"]["placement_rules"]["plants_on_steep_not_drought_tolerant_shrubs"] == 0


def test_flat_ground_gets_arbors_over_lawn_and_shrubs_only_when_asked():
    kinds, plants = kinds_of(stage_on(3.0))
    assert set(kinds) == {"arbor"}
    kinds, _ = kinds_of(stage_on(3.0, vegetation="  flat_shrub_share: 0.5\n  coverage: 0.5\n"))
    assert 0.2 < kinds.count("shrub") / len(kinds) < 0.8
    assert stage_on(3.0).metrics["vegetation"]["areas_m2"]["zoysia_lawn"] > 0


def test_between_the_thresholds_the_shrub_share_rises_linearly():
    assert shrub_share(np.array([5.0, 10.0, 17.5, 25.0, 40.0]), 10.0, 25.0, 0.0).tolist() == [0, 0, 0.5, 1, 1]
    kinds, _ = kinds_of(stage_on(17.5, vegetation="  coverage: 0.6\n"))
    share = kinds.count("shrub") / len(kinds)
    assert 0.3 < share < 0.9         # shrubs are small, so more of them reach the same cover


def test_plants_keep_their_spacing_and_reach_the_coverage_target():
    ctx = stage_on(5.0, vegetation="  coverage: 0.3\n  canopy_overlap: 0.2\n")
    plants = ctx.objects["plants"]
    r = np.array([plants.variants[v].canopy_radius_m for v in plants.variant])
    d = np.hypot(plants.x[:, None] - plants.x[None], plants.y[:, None] - plants.y[None])
    need = 0.8 * (r[:, None] + r[None])
    np.fill_diagonal(d, np.inf)
    assert np.all(d >= need - 1e-9)
    cov = ctx.metrics["vegetation"]["coverage"]
    assert cov["reached"] and 0.3 <= cov["union"] < 0.3 + math.pi * r.max() ** 2 / (40 * 30)
    assert cov["union"] <= cov["sum_eq10"]
    assert np.isclose(cov["union"], ctx.grids["vegetation"].mean())


def test_a_target_beyond_the_space_warns_and_says_why():
    ctx = stage_on(5.0, vegetation="  coverage: 1.0\n")
    assert not ctx.metrics["vegetation"]["coverage"]["reached"]
    assert any("below the target 100%: the rest is full at the required spacing" in w for w in ctx.warnings)
    ctx = stage_on(5.0, vegetation="  species: [{name: nandina}, {name: boxwood}]\n")
    assert any("100% of it has no listed species allowed on its slope" in w for w in ctx.warnings)
    ctx = stage_on(5.0, vegetation="  species: [{name: zoysia_lawn}]\n")
    assert any("no arbor or shrub species is listed" in w for w in ctx.warnings)
    assert len(ctx.objects["plants"]) == 0


def test_the_density_grid_sets_plants_per_area():
    def run(coverage):
        project = parse_project(SITE + f"vegetation: {{coverage: {coverage}, species: [{{name: boxwood}}],"
                                       " flat_shrub_share: 1}\n")
        grid = SiteGrid.from_site(project.config.site)
        ctx = Context(project=project, grid=grid)
        ctx.grids.update(slope=np.full(grid.shape, 5.0), height=np.zeros(grid.shape),
                         dimension=np.full(grid.shape, 1.3))
        ctx.grids["plant_density"] = np.ones(grid.shape)
        ctx.grids["plant_density"][:, :40] = 0.25       # the western half: a quarter of the density
        run_declared(VegetationStage(), ctx)
        x = ctx.objects["plants"].x
        return np.count_nonzero(x < 20), np.count_nonzero(x >= 20)

    for coverage in (0.1, 1.0):                            # before and after the ground fills up
        west, east = run(coverage)
        assert 0.15 < west / east < 0.4, (coverage, west, east)


def test_nothing_grows_on_excluded_ground():
    veg = "  coverage: 0.6\n  exclude:\n    - polygon: [[0, 0], [20, 0], [20, 30], [0, 30]]\n"
    ctx = stage_on(5.0, vegetation=veg)
    plants = ctx.objects["plants"]
    assert len(plants) > 5 and plants.x.min() >= 20.0
    # and an exclusion grid from another stage (water, buildings) counts as well
    project = parse_project(SITE)
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    ctx.grids.update(slope=np.full(grid.shape, 5.0), height=np.zeros(grid.shape), dimension=np.full(grid.shape, 1.3))
    ctx.grids["exclusion"] = np.zeros(grid.shape)
    ctx.grids["exclusion"][:, :40] = 1.0          # the western 20 m
    run_declared(VegetationStage(), ctx)
    assert ctx.objects["plants"].x.min() >= 20.0


def test_each_plant_stands_on_the_terrain_surface():
    grid_r, grid_c = np.mgrid[0:60, 0:80]
    x, y = (grid_c + 0.5) * 0.5, 30 - (grid_r + 0.5) * 0.5
    plane = 0.1 * x - 0.05 * y + 2.0
    plants = stage_on(5.0, height=plane).objects["plants"]
    inner = (plants.x > 0.25) & (plants.x < 39.75) & (plants.y > 0.25) & (plants.y < 29.75)
    np.testing.assert_allclose(plants.z[inner], 0.1 * plants.x[inner] - 0.05 * plants.y[inner] + 2.0, atol=1e-9)
    assert sample_bilinear(plane, np.array([0.25]), np.array([29.75]), 0.5)[0] == pytest.approx(plane[0, 0])


def test_terrain_dimension_and_slope_pick_the_angle_class():
    flat = stage_on(5.0, dimension=1.3).metrics["vegetation"]
    rugged = stage_on(5.0, dimension=1.8).metrics["vegetation"]
    # Δθ = 0.15 (5 − 10) + 6.5 (D − 1.3): −0.75° and 2.5°
    assert flat["angle_adjustment_deg"]["max"] == pytest.approx(-0.75)
    assert rugged["angle_adjustment_deg"]["min"] == pytest.approx(2.5)
    assert {v["parameters"]["angle_class"] for v in rugged["variants"]} == {1}
    assert {v["parameters"]["delta_theta_deg"] for v in rugged["variants"]} == {2.0}


def test_placement_does_not_depend_on_the_thread_count():
    one = with_threads(1, stage_on, 12.0).objects["plants"].table()
    two = with_threads(2, stage_on, 12.0).objects["plants"].table()
    assert one == two and len(one) > 10


def test_sorting_out_the_lattice_by_blocks_does_not_change_the_plants(monkeypatch):
    whole = stage_on(12.0).metrics["vegetation"]
    monkeypatch.setattr(vegetation, "CANDIDATE_BLOCK", 1)           # one lattice row a block
    assert stage_on(12.0).metrics["vegetation"] == whole


@pytest.mark.parametrize("angle_span", [7, 2 ** 62])
def test_variant_keys_are_the_distinct_rows_in_lexicographic_order(angle_span):
    rng = np.random.default_rng(4)
    n = 5000
    species, profile = rng.integers(0, 5, n), rng.integers(0, 3, n)
    angle = rng.integers(-3, 4, n) * (angle_span // 7)                 # a span too wide for one int64: rows
    seed = rng.integers(0, 3, n)
    keys, index = variant_keys(species, profile, angle, seed, variants=3)
    rows, inverse = np.unique(np.stack([species, profile, angle, seed], axis=1), axis=0, return_inverse=True)
    assert keys == [tuple(int(v) for v in row) for row in rows]
    assert np.array_equal(index, inverse.reshape(-1))


def test_reserved_species_go_first_and_the_rest_keep_their_order():
    from types import SimpleNamespace

    rng = np.random.default_rng(5)
    n = 2000
    order, region, pick = rng.permutation(n), rng.integers(0, 3, n), rng.integers(0, 6, n)
    regions = SimpleNamespace(reserve=[[], [0, 2, 5], [1]])
    out = reserve_species(order, region, pick, regions)
    first = [next(i for i in order if region[i] == k and pick[i] == s) for k, ss in enumerate(regions.reserve)
             for s in ss]
    first = sorted(first, key=lambda i: np.flatnonzero(order == i)[0])
    assert out[:len(first)].tolist() == first
    assert out[len(first):].tolist() == [i for i in order.tolist() if i not in first]
    assert reserve_species(order, region, pick, SimpleNamespace(reserve=[[], []])) is order


def test_coverage_union_counts_overlaps_once_on_a_hand_made_layout():
    cover = np.zeros((400, 400), np.uint8)            # 40 × 40 m at 0.1 m sub-cells
    covered = stamp_disks(np.array([10.0, 30.0]), np.array([20.0, 20.0]), np.array([5.0, 5.0]), 40.0, cover, 0.1)
    disk = math.pi * 25.0
    assert covered * 0.01 == pytest.approx(2 * disk, rel=0.01)
    assert coverage_union(cover.astype(float)) == pytest.approx(2 * disk / 1600, rel=0.01)
    assert coverage_sum([disk, disk], 1600) == pytest.approx(2 * disk / 1600)
    cover[:] = 0
    stamp_disks(np.array([18.0, 22.0]), np.array([20.0, 20.0]), np.array([5.0, 5.0]), 40.0, cover, 0.1)
    # two disks 4 m apart overlap by the lens 2r² acos(d/2r) − (d/2) √(4r² − d²)
    lens = 2 * 25 * math.acos(0.4) - 2 * math.sqrt(100 - 16)
    assert cover.sum() * 0.01 == pytest.approx(2 * disk - lens, rel=0.01)
    assert coverage_sum([disk, disk], 1600) > coverage_union(cover.astype(float))


def test_shannon_index_on_known_counts():
    h = shannon_index([10, 10, 10, 10])
    assert h["nats"] == pytest.approx(math.log(4)) and h["bits"] == pytest.approx(2.0)
    assert h["richness"] == 4 and h["evenness"] == pytest.approx(1.0)
    h = shannon_index([2, 1, 1, 0])
    assert h["nats"] == pytest.approx(-(0.5 * math.log(0.5) + 2 * 0.25 * math.log(0.25)))
    assert h["richness"] == 3 and h["evenness"] == pytest.approx(h["nats"] / math.log(3))
    assert shannon_index([7]) == {"nats": 0.0, "bits": 0.0, "richness": 1, "evenness": None, "individuals": 7}
    # the paper's 2.87 for at most 8 species can only be bits: ln 8 < 2.87 ≤ log2 8
    assert shannon_index([1] * 8)["nats"] < 2.87 <= shannon_index([1] * 8)["bits"]


PROJECT = SITE + """terrain: {n_max: 60}
vegetation:
  coverage: 0.3
  species: [{name: ginkgo}, {name: camphor}, {name: nandina}, {name: zoysia_lawn}]
"""


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return generate_once(tmp_path_factory, "veg", PROJECT)


def test_vegetation_glb_instances_variants_and_passes_the_validator(out):
    from fractscape.io.glb import read_glb

    report = json.loads((out / "report.json").read_text())
    veg = report["metrics"]["vegetation"]
    _, header = read_glb(out / "vegetation.glb")
    assert len(header["meshes"]) == len(veg["variants"]) < veg["plants"]
    assert len(header["nodes"]) == veg["plants"] + 1
    assert header["scenes"][0]["extras"]["seed"] == "3"
    check = subprocess.run(gltf_validator() + [str(out / "vegetation.glb")], capture_output=True, text=True,
                           timeout=120)
    issues = json.loads(check.stdout)["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues


def test_plant_table_and_schedule_agree_with_the_report(out):
    report = json.loads((out / "report.json").read_text())
    veg = report["metrics"]["vegetation"]
    with open(out / "plants.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == veg["plants"] > 0
    assert list(rows[0]) == ["id", "species", "x_m", "y_m", "z_m", "height_m", "canopy_radius_m", "rotation_deg",
                             "zone", "variant", "slope_deg", "delta_theta_deg"]
    assert "plant_table" not in veg          # plants.csv holds it; the report keeps the counts
    with open(out / "planting_schedule.csv", newline="") as f:
        schedule = list(csv.DictReader(f))
    counted = {r["species"]: int(r["count"]) for r in schedule if r["count"]}
    assert counted == {k: v for k, v in veg["species_counts"].items() if v}
    assert any(r["species"] == "zoysia_lawn" and float(r["area_m2"]) > 0 for r in schedule)
    assert veg["diversity"]["individuals"] == veg["plants"]


def test_exr_has_the_canopy_cover_channel(out):
    import OpenEXR

    with OpenEXR.File(str(out / "terrain.exr")) as exr:
        cover = np.array(exr.channels()["vegetation"].pixels)
    report = json.loads((out / "report.json").read_text())
    assert cover.shape == (60, 80) and 0 <= cover.min() and cover.max() <= 1
    assert cover.mean() == pytest.approx(report["metrics"]["vegetation"]["coverage"]["union"], abs=1e-6)


def test_runaway_growth_stops_with_one_line_naming_the_species(tmp_path):
    text = SITE + """vegetation:
  max_symbols: 3000
  species: [{name: camphor}, {name: boxwood}]
  flat_shrub_share: 0.5
"""
    (tmp_path / "p.yaml").write_text(text)
    result = CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"])
    assert result.exit_code == 2
    assert result.output.startswith("p.yaml") or "vegetation species 'boxwood': the L-systems grow to" in result.output
    assert "of them from vegetation species 'boxwood'), more than max_symbols = 3,000" in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "o").exists()


def test_vegetation_can_be_switched_off(tmp_path):
    (tmp_path / "p.yaml").write_text(SITE + "vegetation: {enabled: false}\n")
    result = CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"])
    assert result.exit_code == 0
    assert not (tmp_path / "o" / "vegetation.glb").exists()
    assert "vegetation" not in json.loads((tmp_path / "o" / "report.json").read_text())["metrics"]


def test_species_outside_the_recommended_ranges_warn_and_still_grow():
    ctx = stage_on(5.0, vegetation="  species: [{name: ginkgo, l0_m: [4.5, 5.0]}]\n")
    assert any("vegetation species 'ginkgo': l0_m [4.5, 5] leaves the recommended arbor range 2–4" in w
               for w in ctx.warnings)
    assert len(ctx.objects["plants"]) > 0


def test_a_leafless_species_is_grown_and_written(tmp_path):
    (tmp_path / "p.yaml").write_text(SITE + "vegetation: {species: [{name: ginkgo, leaf_size_m: 0}]}\n")
    result = CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"])
    assert result.exit_code == 0, result.output
    veg = json.loads((tmp_path / "o" / "report.json").read_text())["metrics"]["vegetation"]
    assert veg["plants"] > 0 and all(v["leaves"] == 0 for v in veg["variants"])


def test_crowns_outside_the_species_projection_warn():
    ctx = stage_on(5.0, vegetation="  species: [{name: ginkgo, canopy_m2: [1, 2]}]\n")
    assert any(w.startswith("vegetation species 'ginkgo': ") and "outside its canopy_m2 [1, 2]" in w
               for w in ctx.warnings)
    assert not any("outside its canopy_m2" in w for w in stage_on(5.0).warnings)


def test_candidate_deviates_of_a_block_of_rows_are_the_whole_lattice_s():
    """The placement draws the lattice's deviates a block of rows at a time (its memory is one
    block's): each is a hash of (seed, k, row, col), so the blocks join into the whole lattice's."""
    from fractscape.kernels.placement import N_DEVIATES, candidate_deviates

    rows, cols, seed = 11, 7, 1234
    whole = np.empty((rows * cols, N_DEVIATES))
    candidate_deviates(0, rows, cols, seed, whole)
    blocks = []
    for row0 in range(0, rows, 3):
        part = np.empty((min(3, rows - row0) * cols, N_DEVIATES))
        candidate_deviates(row0, min(3, rows - row0), cols, seed, part)
        blocks.append(part)
    assert np.array_equal(np.concatenate(blocks), whole)
    assert len(np.unique(whole)) == whole.size and ((whole >= 0) & (whole < 1)).all()
