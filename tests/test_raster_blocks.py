"""The raster writers' blockwise encoders give the whole grid's bytes, whatever the block size.

Each reference below is the whole-grid computation the writers did before they worked in blocks
(the same NumPy operations on the whole array at once); blocks of 1 cell, of a few cells that split
rows, of whole rows, and one block larger than the grid must all give its bits.
"""

import numpy as np
import pytest
from matplotlib.colors import LightSource, Normalize

from fractscape.blocks import cell_slices, row_slices
from fractscape.colour import albedo_srgb_u8, encode_normals_u8, linear_to_srgb_u8, quantise_weights_u8
from fractscape.io.preview import _elevation_cmap, _rgba_bytes, _shaded_relief_u8
from fractscape.io.raw import quantise_u16, quantised_samples, resample_to_samples, write_r16
from fractscape.materials.palette import ALBEDO_LINEAR
from tests.conftest import run_declared

SHAPES = [(1, 1), (2, 3), (7, 5), (13, 11)]


def block_sizes(rows, cols):
    """1 cell, 3 and 2·cols + 1 cells (splitting rows), one row, two rows, and more than the grid."""
    return sorted({1, 3, 2 * cols + 1, cols, 2 * cols, rows * cols + 5})


def ref_weights_u8(weights):
    scaled = np.asarray(weights, dtype=np.float64) * 255.0
    base = np.floor(scaled)
    short = (255 - base.sum(axis=-1)).astype(np.int64)
    order = np.argsort(-(scaled - base), axis=-1, kind="stable")
    ranks = np.argsort(order, axis=-1, kind="stable")
    return (base + (ranks < short[..., None])).astype(np.uint8)


def ref_srgb_u8(linear):
    c = np.clip(linear, 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return np.round(srgb * 255.0).astype(np.uint8)


def ref_normals_u8(normals):
    return np.round((np.clip(normals, -1.0, 1.0) + 1.0) * 127.5).astype(np.uint8)


def ref_quantise_u16(height, lo=None, hi=None):
    values = np.asarray(height, dtype=np.float64)
    lo = float(values.min()) if lo is None else float(lo)
    hi = float(values.max()) if hi is None else float(hi)
    if hi - lo <= 1e-9:
        return np.zeros(values.shape, dtype=np.uint16), lo, lo
    scaled = np.clip((values - lo) * (65535.0 / (hi - lo)), 0.0, 65535.0)
    return np.round(scaled).astype(np.uint16), lo, hi


def ref_resample(height, samples_rc):
    from scipy.ndimage import map_coordinates

    rows, cols = height.shape
    n_r, n_c = samples_rc
    rr = np.clip(np.arange(n_r) * rows / (n_r - 1) - 0.5, 0.0, rows - 1)
    cc = np.clip(np.arange(n_c) * cols / (n_c - 1) - 0.5, 0.0, cols - 1)
    grid_r, grid_c = np.meshgrid(rr, cc, indexing="ij")
    return map_coordinates(np.asarray(height, dtype=np.float64), [grid_r, grid_c], order=1, mode="nearest")


def weights_grid(shape, seed=0):
    """Random weights with the awkward cases: ties of remainders, a single material, zeros."""
    rng = np.random.default_rng(seed)
    w = rng.dirichlet(np.full(4, 0.4), size=shape)
    flat = w.reshape(-1, 4)
    flat[0] = 0.25                               # four equal remainders
    if len(flat) > 1:
        flat[1] = [1.0, 0.0, 0.0, 0.0]
    if len(flat) > 2:
        flat[2] = [0.5, 0.5, 0.0, 0.0]
    return w


def test_cell_slices_cover_the_cells_once():
    assert [(s.start, s.stop) for s in cell_slices(7, 3)] == [(0, 3), (3, 6), (6, 7)]
    assert list(cell_slices(0, 4)) == []
    with pytest.raises(ValueError, match="block_cells"):
        list(cell_slices(5, 0))


def test_row_slices_hold_whole_rows_and_at_least_one():
    assert [(s.start, s.stop) for s in row_slices(5, 4, 9)] == [(0, 2), (2, 4), (4, 5)]
    assert [(s.start, s.stop) for s in row_slices(3, 10, 4)] == [(0, 1), (1, 2), (2, 3)]
    assert [(s.start, s.stop) for s in row_slices(3, 0, 4)] == [(0, 3)]


@pytest.mark.parametrize("shape", SHAPES)
def test_splat_weights_blockwise_equal_the_whole_grid(shape):
    w = weights_grid(shape)
    expected = ref_weights_u8(w)
    for block in block_sizes(*shape):
        got = quantise_weights_u8(w, block_cells=block)
        assert got.dtype == np.uint8 and got.shape == w.shape
        np.testing.assert_array_equal(got, expected, err_msg=f"block of {block} cells")
    np.testing.assert_array_equal(quantise_weights_u8(w.astype(np.float32), block_cells=3),
                                  ref_weights_u8(w.astype(np.float32)))
    np.testing.assert_array_equal(quantise_weights_u8(w[0, 0]), ref_weights_u8(w[0, 0]))     # one cell


@pytest.mark.parametrize("shape", SHAPES)
def test_albedo_blockwise_equals_the_whole_grid(shape):
    w = weights_grid(shape, seed=1)
    expected = ref_srgb_u8(w @ ALBEDO_LINEAR)
    for block in block_sizes(*shape):
        np.testing.assert_array_equal(albedo_srgb_u8(w, ALBEDO_LINEAR, block_cells=block), expected,
                                      err_msg=f"block of {block} cells")
    with pytest.raises(ValueError, match="rows, cols, k"):
        albedo_srgb_u8(w.reshape(-1, 4), ALBEDO_LINEAR)


def test_srgb_blockwise_equals_the_whole_grid():
    rng = np.random.default_rng(2)
    # both sides of the linear segment's end (0.0031308), outside [0, 1] (clipped), and values
    # whose v·255 sits near a half
    linear = np.concatenate([rng.uniform(-0.1, 1.1, 203), np.linspace(0.0030, 0.0032, 42),
                             ((np.arange(256) + 0.5) / 255.0) ** 2.4]).reshape(-1, 3)
    expected = ref_srgb_u8(linear)
    for block in (1, 2, 3, 7, 100, 10_000):
        np.testing.assert_array_equal(linear_to_srgb_u8(linear, block_cells=block), expected)


@pytest.mark.parametrize("shape", SHAPES)
def test_normal_encoding_blockwise_equals_the_whole_grid(shape):
    rng = np.random.default_rng(3)
    n = rng.normal(size=shape + (3,))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    n.reshape(-1, 3)[0] = [1.0, -1.0, 0.0]                        # the ends (and |n| > 1: clipped)
    expected = ref_normals_u8(n)
    for block in block_sizes(*shape):
        np.testing.assert_array_equal(encode_normals_u8(n, block_cells=block), expected)


@pytest.mark.parametrize("shape", SHAPES[1:])
def test_height_quantisation_blockwise_equals_the_whole_grid(shape):
    rng = np.random.default_rng(4)
    h = rng.normal(size=shape).cumsum(axis=0) * 3.0 + 10.0
    for lo, hi in [(None, None), (float(h.min()) + 0.5, float(h.max()) - 0.5)]:     # second: clipped
        expected = ref_quantise_u16(h, lo, hi)
        for block in block_sizes(*shape):
            got = quantise_u16(h, lo, hi, block_cells=block)
            np.testing.assert_array_equal(got[0], expected[0])
            assert got[1:] == expected[1:]
    expected = ref_quantise_u16(h.astype(np.float32))
    got = quantise_u16(h.astype(np.float32), block_cells=3)
    np.testing.assert_array_equal(got[0], expected[0])
    assert got[1:] == expected[1:]


def test_height_quantisation_into_a_block_of_a_larger_grid():
    h = np.linspace(0.0, 2.0, 35).reshape(7, 5)
    out = np.full((10, 5), 7, dtype=np.uint16)
    values, lo, hi = quantise_u16(h, 0.0, 2.0, out=out[2:9], block_cells=4)
    assert np.shares_memory(values, out)
    np.testing.assert_array_equal(out[2:9], ref_quantise_u16(h, 0.0, 2.0)[0])
    assert (out[:2] == 7).all() and (out[9:] == 7).all() and (lo, hi) == (0.0, 2.0)
    with pytest.raises(ValueError, match="C-contiguous uint16"):
        quantise_u16(h, out=np.empty((7, 10), np.uint16)[:, ::2])
    flat = quantise_u16(np.full((3, 4), 5.0), block_cells=5)        # below 1 nm of relief: flat
    assert not flat[0].any() and flat[1:] == (5.0, 5.0)


@pytest.mark.parametrize("shape", [(2, 3), (7, 5), (13, 11)])
@pytest.mark.parametrize("samples", [(2, 2), (9, 9), (17, 33)])
def test_engine_samples_blockwise_equal_the_whole_grid(shape, samples):
    rng = np.random.default_rng(5)
    h = rng.normal(size=shape).cumsum(axis=1) + 4.0
    resampled = ref_resample(h, samples)
    np.testing.assert_array_equal(resample_to_samples(h, samples), resampled)
    expected = ref_quantise_u16(resampled, float(h.min()), float(h.max()))
    for block in sorted({1, samples[1] - 1, samples[1], 3 * samples[1] + 2, samples[0] * samples[1] + 1}):
        got = quantised_samples(h, samples, block_cells=block)
        assert got[0].dtype == np.uint16
        np.testing.assert_array_equal(got[0], expected[0], err_msg=f"block of {block} samples")
        assert got[1:] == expected[1:]


def test_r16_of_a_flipped_or_big_endian_array_writes_the_rows_in_order(tmp_path):
    values = np.arange(7 * 5, dtype=np.uint16).reshape(7, 5) * 1000
    for name, view in [("flipped", values[::-1]), ("big_endian", values.astype(">u2")), ("strided", values[:, ::2])]:
        write_r16(tmp_path / f"{name}.r16", view, block_cells=6)     # blocks of one row and of two
        assert (tmp_path / f"{name}.r16").read_bytes() == np.ascontiguousarray(view, dtype="<u2").tobytes(), name
    write_r16(tmp_path / "plain.r16", values)
    assert (tmp_path / "plain.r16").read_bytes() == values.astype("<u2").tobytes()


@pytest.mark.parametrize("shape", [(2, 2), (3, 7), (13, 11), (40, 17)])
@pytest.mark.parametrize("lighten", [0.0, 0.55])
def test_preview_hillshade_blockwise_equals_matplotlibs_shade(shape, lighten):
    rng = np.random.default_rng(6)
    h = rng.normal(size=shape).cumsum(axis=0).cumsum(axis=1) * 0.2 + 3.0
    cell = 0.5
    norm = Normalize(vmin=float(h.min()), vmax=float(h.max()))
    # what the preview drew before: matplotlib's whole-grid shade, lightened, as matplotlib quantises
    shade = LightSource(azdeg=315, altdeg=45).shade(h, cmap=_elevation_cmap(), norm=norm, vert_exag=2.0, dx=cell,
                                                    dy=cell, blend_mode="soft")
    shade[..., :3] = shade[..., :3] * (1.0 - lighten) + lighten
    expected = _rgba_bytes(shade)
    # blocks of one row (halo rows on both sides, and the one-sided edges), of rows not dividing the
    # grid, and of the whole grid
    for block in sorted({1, shape[1], 2 * shape[1], 3 * shape[1] + 1, shape[0] * shape[1]}):
        got = _shaded_relief_u8(h, norm=norm, vert_exag=2.0, cell_size_m=cell, lighten=lighten, block_cells=block)
        np.testing.assert_array_equal(got, expected, err_msg=f"block of {block} cells")


def test_preview_hillshade_of_flat_ground_equals_matplotlibs():
    h = np.full((5, 6), 2.0)
    norm = Normalize(vmin=2.0, vmax=3.0)
    shade = LightSource(azdeg=315, altdeg=45).shade(h, cmap=_elevation_cmap(), norm=norm, vert_exag=2.0, dx=1.0,
                                                    dy=1.0, blend_mode="soft")
    got = _shaded_relief_u8(h, norm=norm, vert_exag=2.0, cell_size_m=1.0, lighten=0.0, block_cells=7)
    np.testing.assert_array_equal(got, _rgba_bytes(shade))


def materials_on(output=""):
    """The materials stage alone on a rough synthetic terrain (height, slope)."""
    from fractscape.project import parse_project
    from fractscape.site.frame import SiteGrid
    from fractscape.kernels.slope import slope_deg
    from fractscape.pipeline import Context
    from fractscape.materials.stage import MaterialsStage

    project = parse_project("name: m\nsite: {width_m: 12, depth_m: 9, cell_size_m: 0.5}\n" + output)
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    rng = np.random.default_rng(7)
    ctx.grids["height"] = rng.normal(size=grid.shape).cumsum(axis=0).cumsum(axis=1) * 0.05
    ctx.grids["slope"] = slope_deg(ctx.grids["height"], grid.cell_size_m)
    run_declared(MaterialsStage(), ctx)
    return ctx


def test_the_materials_stage_keeps_the_maps_as_the_files_store_them():
    from fractscape.kernels.surface import surface_normals
    from fractscape.materials.stage import material_weights

    ctx = materials_on()
    weights = material_weights(ctx.grids["height"], ctx.grids["slope"], ctx.config.materials)
    normals = surface_normals(ctx.grids["height"], ctx.grid.cell_size_m)
    # what the writers computed from the float64 grids before, bit for bit
    np.testing.assert_array_equal(ctx.grids["splat"], ref_weights_u8(weights))
    np.testing.assert_array_equal(ctx.grids["albedo"], ref_srgb_u8(weights @ ALBEDO_LINEAR))
    np.testing.assert_array_equal(ctx.grids["normal_map"], ref_normals_u8(normals))
    np.testing.assert_array_equal(ctx.grids["normals"], normals.astype(np.float32))
    assert {ctx.grids[k].dtype.name for k in ("splat", "albedo", "normal_map", "material")} == {"uint8"}
    assert ctx.grids["normals"].dtype == np.float32
    assert len(set(np.unique(ctx.grids["material"]))) > 1          # a rough site: more than one material


@pytest.mark.parametrize("output, kept", [
    ("output: {maps: false}\n", {"albedo", "normals"}),
    ("output: {mesh: false}\n", {"splat", "albedo", "normal_map"}),
    ("output: {maps: false, mesh: false}\n", set()),
])
def test_the_materials_stage_keeps_only_the_maps_an_output_needs(output, kept):
    ctx = materials_on(output)
    assert {"splat", "albedo", "normal_map", "normals"} & set(ctx.grids) == kept
