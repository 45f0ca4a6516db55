"""Terrain for renderers and engines: materials, maps, glTF mesh, 16-bit and engine heightmaps."""

import json
import math
import subprocess

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from fractscape.cli import main
from fractscape.config.model import MaterialsConfig
from fractscape.io.glb import read_glb
from fractscape.io.terrain_gltf import grid_faces
from fractscape.colour import encode_normals_u8, quantise_weights_u8
from fractscape.io.raw import dequantise_u16, read_r16, resample_to_samples, unreal_scales
from fractscape.kernels.slope import slope_deg
from fractscape.kernels.surface import surface_normals
from fractscape.materials.stage import material_weights
from tests.conftest import generate_once, gltf_validator

PROJECT = """
name: exports
seed: 5
site: {width_m: 20, depth_m: 15, cell_size_m: 0.5}
terrain:
  method: layered
  h_min_m: 0.5
  h_max_m: 3.5
  layers:
    - {method: mandelbrot, scale: macro, window: {centre: [-0.75, 0.0], width: 3.0}}
    - {method: perlin, wavelength_m: 6}
"""


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return generate_once(tmp_path_factory, "exports", PROJECT)


def report_of(out):
    report = json.loads((out / "report.json").read_text())
    return report, {o["path"]: o for o in report["outputs"]}


def exr_height(out):
    from fractscape.io.exr import read_exr
    channels, _ = read_exr(out / "terrain.exr")
    return channels


# --- materials -------------------------------------------------------------------------

def test_material_thresholds():
    config = MaterialsConfig(blend_deg=0.0, blend_share=0.0)
    height = np.array([[0.0, 0.0, 0.0, 0.95, 1.0, 0.0]])          # share of range = height here
    slope = np.array([[2.0, 20.0, 40.0, 2.0, 2.0, 14.9]])
    classes = np.argmax(material_weights(height, slope, config), axis=-1)
    # gentle low: grass; 20° (between 15 and 30): soil; 40°: stone; share 0.95 (0.9–0.98): soil; top: stone
    assert classes.tolist() == [[0, 1, 2, 1, 2, 0]]


def test_splat_weights_sum_to_one_and_quantise_to_255(out):
    rng = np.random.default_rng(1)
    w = material_weights(rng.uniform(0, 3, (40, 50)), rng.uniform(0, 60, (40, 50)), MaterialsConfig())
    np.testing.assert_allclose(w.sum(axis=-1), 1.0, atol=1e-12)
    assert w.min() >= 0
    assert np.all(quantise_weights_u8(w).astype(int).sum(axis=-1) == 255)
    with Image.open(out / "splat.png") as image:
        splat = np.array(image)
    assert splat.shape[2] == 4 and np.all(splat.astype(int).sum(axis=-1) == 255)


@pytest.mark.parametrize("name", ["splat.png", "normal.png", "height16.png", "unreal_height.png"])
def test_data_pngs_carry_no_colour_chunks(out, name):
    data = (out / name).read_bytes()
    for chunk in (b"gAMA", b"sRGB", b"iCCP", b"cHRM"):
        assert chunk not in data


# --- normal map --------------------------------------------------------------------------

@pytest.mark.parametrize("angle, direction", [(20.0, "east"), (35.0, "north"), (10.0, "west")])
def test_normal_map_matches_an_analytic_slope(angle, direction):
    rows, cols, cell = 12, 16, 0.5
    r, c = np.mgrid[0:rows, 0:cols]
    x, y = (c + 0.5) * cell, (rows - r - 0.5) * cell
    t = math.tan(math.radians(angle))
    height = {"east": t * x, "north": t * y, "west": -t * x}[direction]
    normals = surface_normals(height, cell)
    np.testing.assert_allclose(np.degrees(np.arccos(normals[..., 2])), angle, atol=1e-9)
    np.testing.assert_allclose(np.degrees(np.arccos(normals[..., 2])), slope_deg(height, cell), atol=1e-9)
    rgb = encode_normals_u8(normals).astype(float)
    decoded = rgb / 127.5 - 1.0
    tilt = np.degrees(np.arccos(decoded[..., 2] / np.linalg.norm(decoded, axis=-1)))
    assert np.all(np.abs(tilt - angle) < 0.6)                 # 8-bit quantisation
    # the normal leans away from the uphill side: red < 128 when ground rises east, green < 128 rising north
    if direction == "east":
        assert np.all(rgb[..., 0] < 127) and np.all(np.abs(rgb[..., 1] - 127.5) <= 0.5)
    elif direction == "north":
        assert np.all(rgb[..., 1] < 127) and np.all(np.abs(rgb[..., 0] - 127.5) <= 0.5)
    else:
        assert np.all(rgb[..., 0] > 128)


# --- glTF mesh -------------------------------------------------------------------------------

def test_grid_faces_are_counter_clockwise_from_above():
    rows, cols = 3, 4
    r, c = np.mgrid[0:rows, 0:cols]
    vertices = np.stack([c, np.zeros_like(c), r], axis=-1).reshape(-1, 3).astype(float)   # Z = south
    faces = grid_faces(rows, cols)
    assert len(faces) == 2 * (rows - 1) * (cols - 1)
    a, b, d = (vertices[faces[:, k]] for k in range(3))
    normals = np.cross(b - a, d - a)
    assert np.all(normals[:, 1] > 0)                           # +Y: up


def test_mesh_scale_orientation_and_extras(out):
    scene, header = read_glb(out / "terrain.glb")
    mesh = next(iter(scene.geometry.values()))
    height = exr_height(out)["height"].astype(float)
    rows, cols = height.shape
    assert len(mesh.vertices) == rows * cols and len(mesh.faces) == 2 * (rows - 1) * (cols - 1)
    v = np.asarray(mesh.vertices)
    assert v[:, 0].min() == pytest.approx(0.25) and v[:, 0].max() == pytest.approx(19.75)      # x east, metres
    assert v[:, 2].min() == pytest.approx(-14.75) and v[:, 2].max() == pytest.approx(-0.25)    # Z = −y
    # vertex of cell (row 2, col 7): site (x, y) = (3.75, 13.75) → glTF (3.75, h, −13.75)
    k = 2 * cols + 7
    np.testing.assert_allclose(v[k], [3.75, height[2, 7], -13.75], atol=1e-5)
    assert np.all(mesh.face_normals[:, 1] > 0)                 # every face looks up
    extras = header["scenes"][0]["extras"]
    report, _ = report_of(out)
    assert extras["seed"] == "5" and extras["config_sha256"] == report["project"]["sha256"]
    assert header["asset"]["generator"].startswith("fractscape")
    uv = np.asarray(mesh.visual.uv)                            # trimesh's (OpenGL) v: north edge high
    assert uv[0, 1] > uv[-1, 1]


def test_mesh_passes_the_khronos_validator(out):
    command = gltf_validator()
    result = subprocess.run(command + [str(out / "terrain.glb")], capture_output=True, text=True, timeout=120)
    report = json.loads(result.stdout)
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, report["issues"]
    assert report["info"]["hasTextures"] and report["info"]["totalVertexCount"] == 30 * 40


def test_decimated_mesh_keeps_its_budget_and_validity(tmp_path):
    command = gltf_validator()
    (tmp_path / "p.yaml").write_text(PROJECT + "output: {mesh_max_triangles: 500}\n")
    result = CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output
    _, outputs = report_of(tmp_path / "o")
    info = outputs["terrain.glb"]["info"]
    assert info["decimated"] and info["triangles"] <= 500
    check = subprocess.run(command + [str(tmp_path / "o" / "terrain.glb")], capture_output=True, text=True, timeout=120)
    issues = json.loads(check.stdout)["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0


# --- heightmaps ------------------------------------------------------------------------------

def test_png16_and_raw_round_trip_values_and_orientation(out):
    height = exr_height(out)["height"].astype(float)
    _, outputs = report_of(out)
    for name in ("height16.png", "height.r16"):
        info = outputs[name]["info"]
        lo, hi = info["height_min_m"], info["height_max_m"]
        assert lo == pytest.approx(height.min(), abs=1e-6) and hi == pytest.approx(height.max(), abs=1e-6)
        if name.endswith(".png"):
            with Image.open(out / name) as image:
                assert image.mode == "I;16"
                values = np.array(image)
        else:
            values = read_r16(out / name, info["rows"], info["columns"])
        back = dequantise_u16(values, lo, hi)
        assert np.max(np.abs(back - height)) <= (hi - lo) / 65535 / 2 + 1e-6   # half a step (+ float32)
        assert values.shape == height.shape and values[0, 0] == np.round((height[0, 0] - lo) / (hi - lo) * 65535)


def test_engine_heightmap_sizes_and_settings(out):
    _, outputs = report_of(out)
    unity = outputs["unity_height.r16"]["info"]
    assert unity["resolution"] == 65                             # 2^n + 1 ≥ 40 columns
    assert (out / "unity_height.r16").stat().st_size == 65 * 65 * 2
    assert unity["byte_order"] == "Windows" and unity["terrain_size_m"]["x_width"] == 20.0
    unreal = outputs["unreal_height.png"]["info"]
    assert unreal["size"] == 127                                 # smallest recommended ≥ 40
    with Image.open(out / "unreal_height.png") as image:
        assert image.size == (127, 127)
    assert unreal["scale_x_cm"] == pytest.approx(2000 / 126) and unreal["scale_y_cm"] == pytest.approx(1500 / 126)


def test_unity_rows_run_south_first_unless_flipped(out):
    _, outputs = report_of(out)
    info = outputs["unity_height.r16"]["info"]
    values = read_r16(out / "unity_height.r16", 65, 65)
    height = exr_height(out)["height"].astype(float)
    samples = resample_to_samples(height, (65, 65))
    expected = np.round((samples - info["height_min_m"]) / (info["height_max_m"] - info["height_min_m"]) * 65535)
    # (the EXR holds float32 heights, hence ±1 unit)
    assert np.abs(values - expected[::-1]).max() <= 1           # first file row = south edge
    assert np.abs(values - expected).max() > 100                # and not the north edge


def test_unreal_z_scale_on_a_known_relief():
    # 10 m of relief: Z scale 100 spans 65536 steps over 512 m, so 65535 steps over 10 m need 12800 · 10 / 65535
    s = unreal_scales(100.0, 50.0, 1009, lo=2.0, hi=12.0)
    assert s["scale_z"] == pytest.approx(128000 / 65535)
    # Unreal: z(v) = location + (v − 32768) · Z/128 cm; v = 0 must be 2 m and v = 65535 12 m
    assert s["location_z_cm"] + (0 - 32768) * s["scale_z"] / 128 == pytest.approx(200.0, abs=1e-9)
    assert s["location_z_cm"] + (65535 - 32768) * s["scale_z"] / 128 == pytest.approx(1200.0, abs=1e-9)
    assert s["scale_x_cm"] == pytest.approx(10000 / 1008) and s["scale_y_cm"] == pytest.approx(5000 / 1008)


def test_resampling_keeps_corners_and_linear_ground():
    rows, cols = 8, 10
    r, c = np.mgrid[0:rows, 0:cols]
    plane = 2.0 * c + 0.5 * r
    samples = resample_to_samples(plane, (17, 21))
    assert samples[0, 0] == plane[0, 0] and samples[-1, -1] == plane[-1, -1]
    # interior samples of a plane are exact under bilinear interpolation
    k = np.arange(21) * cols / 20 - 0.5
    inner = (k > 0) & (k < cols - 1)
    np.testing.assert_allclose(samples[8, inner], 2.0 * k[inner] + 0.5 * (8 * rows / 16 - 0.5))


@pytest.mark.parametrize("key, value, message", [
    ("unity_size", 100, "output.unity_size: expected one of 33, 65"),
    ("unreal_size", 1000, "output.unreal_size: expected one of 127, 253"),
])
def test_engine_sizes_are_validated(tmp_path, key, value, message):
    (tmp_path / "p.yaml").write_text(PROJECT + f"output: {{{key}: {value}}}\n")
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "p.yaml")])
    assert result.exit_code == 2 and message in result.output


# --- the written files agree with the grids they come from (orientation, channel order) ------

def test_written_maps_match_the_terrain(out):
    grids = exr_height(out)
    height, slope = grids["height"].astype(float), grids["slope"].astype(float)
    normals = surface_normals(height, 0.5)
    with Image.open(out / "normal.png") as image:
        normal_png = np.array(image).astype(int)
    assert np.abs(normal_png - encode_normals_u8(normals).astype(int)).max() <= 1      # green = north
    with Image.open(out / "splat.png") as image:
        splat_png = np.array(image).astype(int)
    expected = quantise_weights_u8(material_weights(height, slope, MaterialsConfig())).astype(int)
    assert np.abs(splat_png - expected).max() <= 2                                      # R grass, G soil, B stone
    material = grids["material"].astype(int)
    assert np.array_equal(np.argmax(material_weights(height, slope, MaterialsConfig()), axis=-1), material)


def test_unreal_rows_run_north_first(out):
    _, outputs = report_of(out)
    info = outputs["unreal_height.png"]["info"]
    with Image.open(out / "unreal_height.png") as image:
        values = np.array(image).astype(float)
    samples = resample_to_samples(exr_height(out)["height"].astype(float), (127, 127))
    expected = np.round((samples - info["height_min_m"]) / (info["height_max_m"] - info["height_min_m"]) * 65535)
    assert np.abs(values - expected).max() <= 1 and np.abs(values - expected[::-1]).max() > 100


def test_unity_flip_writes_north_first_and_sizes_the_height(tmp_path):
    (tmp_path / "p.yaml").write_text(PROJECT + "output: {unity_flip: true, unity_size: 33}\n")
    assert CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"],
                              catch_exceptions=False).exit_code == 0
    report, outputs = report_of(tmp_path / "o")
    info = outputs["unity_height.r16"]["info"]
    assert info["resolution"] == 33 and info["flip_vertically"] is True and info["row_order"] == "north first"
    values = read_r16(tmp_path / "o" / "unity_height.r16", 33, 33).astype(float)
    samples = resample_to_samples(exr_height(tmp_path / "o")["height"].astype(float), (33, 33))
    expected = np.round((samples - info["height_min_m"]) / (info["height_max_m"] - info["height_min_m"]) * 65535)
    assert np.abs(values - expected).max() <= 1
    h = report["metrics"]["terrain"]["height_m"]
    assert info["terrain_position_y_m"] == pytest.approx(h["min"])
    assert info["terrain_size_m"]["y_height"] == pytest.approx(h["range"] * 65536 / 65535)


def test_mesh_normals_and_texture_match_the_maps(out):
    scene, _ = read_glb(out / "terrain.glb")
    mesh = next(iter(scene.geometry.values()))
    height = exr_height(out)["height"].astype(float)
    n = surface_normals(height, 0.5).reshape(-1, 3)
    expected = np.stack([n[:, 0], n[:, 2], -n[:, 1]], axis=-1)          # (east, up, south)
    np.testing.assert_allclose(np.asarray(mesh.vertex_normals), expected, atol=1e-5)
    with Image.open(out / "albedo.png") as image:
        albedo = np.array(image)
    texture = np.array(mesh.visual.material.baseColorTexture.convert("RGB"))
    assert np.array_equal(texture, albedo)                               # the same image, same way up


def test_flat_ground_gives_flat_engine_heightmaps(tmp_path):
    flat = "name: flat\nsite: {width_m: 20, depth_m: 15}\nterrain: {window: {centre: [-0.2, 0.0], width: 0.001}}\n"
    (tmp_path / "p.yaml").write_text(flat)
    assert CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"],
                              catch_exceptions=False).exit_code == 0
    _, outputs = report_of(tmp_path / "o")
    assert not read_r16(tmp_path / "o" / "unity_height.r16", 65, 65).any()
    assert outputs["unreal_height.png"]["info"]["scale_z"] == 0.0
    with Image.open(tmp_path / "o" / "splat.png") as image:
        assert np.all(np.array(image)[..., 0] == 255)                   # all grass


def test_an_unreachable_triangle_budget_warns(tmp_path):
    (tmp_path / "p.yaml").write_text(PROJECT + "output: {mesh_max_triangles: 2}\n")
    result = CliRunner().invoke(main, ["generate", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "o"), "-q"],
                                catch_exceptions=False)
    assert result.exit_code == 0 and "output.mesh_max_triangles: decimation stopped at" in result.output


def test_grass_must_stay_below_stone(tmp_path):
    (tmp_path / "p.yaml").write_text(PROJECT + "materials: {grass_slope_deg: 40}\n")
    result = CliRunner().invoke(main, ["validate", str(tmp_path / "p.yaml")])
    assert result.exit_code == 2 and "materials.grass_slope_deg: must be below stone_slope_deg (30°)" in result.output
