"""Dimension estimators on shapes of known dimension (paper eq. (13); thesis 1.3)."""

import math

import numpy as np
import pytest

from fractscape.analysis.dimension import (box_counting_dimension, hurst_from_variogram,
                                           local_dimension_map, porespy_sizes)
from fractscape.kernels.box_counting import box_counts
from fractscape.kernels.variogram import variogram
from tests import naive
from tests.conftest import with_threads


def test_a_filled_square_has_dimension_two():
    result = box_counting_dimension(np.ones((128, 128), bool))
    assert result.dimension == 2.0 and result.r2 == 1.0


def test_lines_have_dimension_one():
    mask = np.zeros((512, 512), bool)
    mask[300, :] = True                                   # east-west, spanning the grid
    assert box_counting_dimension(mask).dimension == 1.0
    diagonal = np.eye(512, dtype=bool)
    assert box_counting_dimension(diagonal).dimension == 1.0
    slanted = np.zeros((512, 512), bool)                  # 30°: a staircase one cell thick
    cols = np.arange(512)
    slanted[(cols * math.tan(math.radians(30))).astype(int), cols] = True
    # small boxes see the staircase's thickness (measured 0.93 at 2–32 cells, 0.96 at 4–32)
    assert box_counting_dimension(slanted, sizes=[4, 8, 16, 32]).dimension == pytest.approx(1.0, abs=0.06)


def test_the_koch_curve_has_dimension_log4_over_log3():
    # 4^7 segments of ~0.9 cells each; boxes of 2–16 cells (larger boxes see the grid's
    # alignment with the curve's corners and over-count: 1.29 at 4–64)
    mask = naive.koch_curve_mask(7, 2048)
    result = box_counting_dimension(mask, sizes=[2, 4, 8, 16])
    assert result.dimension == pytest.approx(math.log(4) / math.log(3), abs=0.03)   # measured 1.2596
    assert result.r2 > 0.999


def test_boundary_mode_measures_the_edge_of_a_region():
    y, x = np.mgrid[0:2048, 0:2048]
    disk = (x - 1024.3) ** 2 + (y - 1024.7) ** 2 < 900 ** 2
    assert box_counting_dimension(disk, mode="occupied", sizes=[1, 2, 4, 8]).dimension == pytest.approx(2, abs=0.05)
    # a digital edge that runs along box borders is not counted, so small boxes undercount
    # (measured 0.90 at 4–64 cells, 0.93 at 8–128; porespy's sizes start at 10 for this reason)
    assert box_counting_dimension(disk, mode="boundary", sizes=[8, 16, 32, 64, 128]).dimension == \
        pytest.approx(1, abs=0.1)
    with pytest.raises(ValueError, match="no box"):       # a 1-cell box cannot hold both phases
        box_counting_dimension(disk, mode="boundary", sizes=[1, 2])


@pytest.mark.parametrize("mode", ["occupied", "boundary"])
def test_counts_equal_porespy_loops_count_for_count(mode):
    rng = np.random.default_rng(2)
    mask = naive.spectral_fbm(200, 0.5, 1)[:150] > 0.0
    mask[rng.integers(0, 150, 40), rng.integers(0, 200, 40)] ^= True
    sizes = porespy_sizes(mask.shape)
    assert sizes.tolist() == [10, 13, 18, 24, 33, 45, 60, 82, 111, 150]   # logspace(1, log10(150), 10)
    assert np.array_equal(box_counts(mask, sizes, mode=mode), naive.box_counts(mask, sizes, mode))
    assert np.array_equal(with_threads(1, box_counts, mask, sizes, mode=mode), box_counts(mask, sizes, mode=mode))


def test_variogram_equals_numpy():
    h = naive.spectral_fbm(64, 0.6, 3)[:40, :57]
    lags = [1, 2, 5, 9]
    np.testing.assert_allclose(variogram(h, lags), [naive.variogram(h, lag) for lag in lags], rtol=1e-12)


@pytest.mark.parametrize("hurst", [0.3, 0.5, 0.7])
def test_variogram_recovers_the_hurst_exponent_of_fbm(hurst):
    estimate = hurst_from_variogram(naive.spectral_fbm(512, hurst, 4))
    assert estimate.hurst == pytest.approx(hurst, abs=0.1)        # stated tolerance: ±0.1
    assert estimate.profile_dimension == pytest.approx(2 - hurst, abs=0.1)
    assert estimate.surface_dimension == pytest.approx(3 - hurst, abs=0.1)


def test_a_flat_grid_is_smooth():
    assert hurst_from_variogram(np.full((64, 64), 2.5)).hurst == 1.0


@pytest.mark.parametrize("hurst", [0.4, 0.5, 0.7])
def test_local_dimension_map_on_fbm_of_known_hurst(hurst):
    surface = naive.spectral_fbm(256, hurst, 8)
    d = local_dimension_map(surface, window=32, stride=8)
    assert d.shape == surface.shape
    assert np.median(d) == pytest.approx(2 - hurst, abs=0.15)    # stated tolerance: ±0.15 on 32-cell windows


def test_local_dimension_map_separates_rough_from_smooth_ground():
    rough = naive.spectral_fbm(256, 0.3, 1)
    smooth = naive.spectral_fbm(256, 0.9, 1)
    mixed = np.hstack([rough[:, :128] / rough.std(), smooth[:, 128:] / smooth.std()])
    d = local_dimension_map(mixed)
    assert d[:, 20:100].mean() > d[:, 156:236].mean() + 0.2
    assert np.array_equal(with_threads(1, local_dimension_map, mixed), d)


def test_windows_smaller_than_32_cells_are_refused():
    with pytest.raises(ValueError, match="32"):
        local_dimension_map(np.zeros((64, 64)), window=16)


def test_the_line_fit_is_least_squares_without_blas():
    from fractscape.analysis.dimension import _fit

    rng = np.random.default_rng(3)
    x = np.log(np.arange(1, 40, dtype=float))
    y = 1.37 * x + 0.2 + 0.05 * rng.standard_normal(x.size)
    slope, r2 = _fit(x, y)
    assert slope == pytest.approx(np.polyfit(x, y, 1)[0], rel=1e-12)
    assert r2 == pytest.approx(np.corrcoef(x, y)[0, 1] ** 2, rel=1e-12)
