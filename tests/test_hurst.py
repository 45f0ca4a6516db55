"""R/S analysis of the Hurst exponent (thesis 1.3.1–1.3.2) and exact fGn to test it on.

The slow twin of the R/S kernel lives here rather than in tests/naive.py.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import toeplitz
from scipy.special import gammaln

from fractscape.analysis import hurst as hurst_module
from fractscape.analysis.hurst import (HurstRS, default_windows, fgn_davies_harte, rescaled_range_hurst,
                                       rs_calibration)
from fractscape.kernels.rescaled_range import merge_partials, rescaled_range, rescaled_range_partials
from tests.conftest import with_threads


# --- the slow twin ------------------------------------------------------------------------------

def naive_rescaled_range(series, windows):
    """Thesis 1.3.2 by the book, window by window, in plain Python."""
    out = []
    for w in windows:
        ratios = []
        for row in np.atleast_2d(series).tolist():
            for b in range(len(row) // w):
                x = row[b * w:(b + 1) * w]
                if len(set(x)) == 1:                      # S = 0: skipped
                    continue
                mean = sum(x) / w
                y = [0.0]                                 # Y(0) = 0, then the cumulative deviations
                for value in x:
                    y.append(y[-1] + (value - mean))
                r = max(y) - min(y)
                s = math.sqrt(sum((value - mean) ** 2 for value in x) / w)
                ratios.append(r / s)
        out.append(sum(ratios) / len(ratios) if ratios else math.nan)
    return np.array(out)


def gamma_fgn(h, k):
    """Autocovariance of unit-variance fGn."""
    k = np.abs(np.asarray(k, dtype=float))
    return 0.5 * (np.abs(k + 1) ** (2 * h) - 2 * k ** (2 * h) + np.abs(k - 1) ** (2 * h))


# --- the kernel ---------------------------------------------------------------------------------

@pytest.mark.parametrize("shape", [(1, 7), (3, 50), (5, 97)])
def test_kernel_matches_the_slow_twin(shape):
    rng = np.random.default_rng(shape[1])
    series = rng.standard_normal(shape).cumsum(axis=1) * 0.1 + rng.standard_normal(shape)
    windows = [w for w in (2, 3, 5, 7, 10, 16, 25, 50, 97) if w <= shape[1]]
    np.testing.assert_allclose(rescaled_range(series, windows), naive_rescaled_range(series, windows),
                               rtol=1e-12)


def test_flat_windows_are_skipped_and_all_flat_sizes_are_nan():
    series = np.full((2, 12), 0.1)                  # 0.1 is not exact: a naive S would be round-off
    series[1, 8:] = [0.0, 1.0, 0.0, 1.0]           # the last 4 samples of row 1 vary
    windows = [2, 4, 6, 12]
    got = rescaled_range(series, windows)
    np.testing.assert_allclose(got, naive_rescaled_range(series, windows), rtol=1e-12)
    # row 0 is flat throughout; in row 1 only [0, 1], [0, 1] vary at w = 2 and [0, 1, 0, 1] at
    # w = 4, each with R = S = ½, so the flat windows must not enter the means
    assert got[0] == 1.0 and got[1] == 1.0
    assert np.isnan(rescaled_range(np.full((3, 8), 2.5), [2, 4])).all()


def test_a_linear_ramp_has_the_closed_form_range():
    # x = 0 … w−1: Y(t) = t(t − w)/2, so R = w²/8 (w even), S = √((w² − 1)/12)
    for w in (4, 10, 64):
        ramp = np.arange(float(w))[None, :]
        expected = (w * w / 8) / math.sqrt((w * w - 1) / 12)
        assert rescaled_range(ramp, [w])[0] == pytest.approx(expected, rel=1e-13)


def test_white_noise_has_the_anis_lloyd_expected_rescaled_range():
    # E[R/S](w) = Γ((w−1)/2)/(√π Γ(w/2)) Σ_{i<w} √((w−i)/i) is exact for independent normal
    # samples with the population S (Anis & Lloyd 1976); measured within 0.05 % at w ≤ 20.
    # Peters' (w − ½)/w factor would be 5 % off at w = 10 here.
    series = np.random.default_rng(11).standard_normal((40, 50_000))
    windows = np.array([5, 10, 20, 50])
    per_series = merge_partials(*rescaled_range_partials(series, windows), groups=40)
    mean = per_series.mean(axis=0)
    se = per_series.std(axis=0, ddof=1) / math.sqrt(40)
    for w, got, err in zip(windows, mean, se):
        expected = math.exp(gammaln((w - 1) / 2) - gammaln(w / 2)) / math.sqrt(math.pi) * \
            sum(math.sqrt((w - i) / i) for i in range(1, w))
        assert abs(got - expected) < 4 * err, (w, got, expected, err)


def test_kernel_is_identical_for_one_and_two_threads():
    series = np.random.default_rng(3).standard_normal((37, 1001))
    windows = default_windows(1001)
    one = with_threads(1, rescaled_range_partials, series, windows)
    two = with_threads(2, rescaled_range_partials, series, windows)
    assert np.array_equal(one[0], two[0]) and np.array_equal(one[1], two[1])
    assert np.array_equal(with_threads(1, rescaled_range, series, windows),
                          with_threads(2, rescaled_range, series, windows))


def test_kernel_rejects_bad_input():
    with pytest.raises(ValueError, match="2 … 10"):
        rescaled_range(np.zeros((2, 10)), [1, 5])
    with pytest.raises(ValueError, match="2 … 10"):
        rescaled_range(np.zeros((2, 10)), [11])
    with pytest.raises(ValueError, match="finite"):
        rescaled_range(np.array([[0.0, np.nan, 1.0]]), [2])
    with pytest.raises(ValueError, match="2-D"):
        rescaled_range(np.zeros(10), [2])
    with pytest.raises(ValueError, match="equal groups"):
        merge_partials(np.zeros((5, 1)), np.ones((5, 1), np.int64), groups=2)


# --- exact fractional Gaussian noise --------------------------------------------------------------

@pytest.mark.parametrize("h", [0.3, 0.5, 0.8])
def test_fgn_has_unit_variance_and_the_lag_one_correlation(h):
    n, count = 4096, 100
    x = fgn_davies_harte(n, h, seed=17, count=count)
    assert x.shape == (count, n) and x.dtype == np.float64
    # standard errors of the two moment estimators, exact for Gaussian series (Isserlis):
    #   Var Σ x² = 2 Σ_k (n−|k|) γ(k)²
    #   Var Σ x_t x_{t+1} = Σ_k (N−|k|)(γ(k)² + γ(k+1)γ(k−1)),  N = n − 1
    k = np.arange(-(n - 1), n)
    g = gamma_fgn(h, k)
    se_var = math.sqrt(2 * np.sum((n - np.abs(k)) * g ** 2) / n ** 2 / count)
    big_n = n - 1
    kk = np.arange(-(big_n - 1), big_n)
    se_lag1 = math.sqrt(np.sum((big_n - np.abs(kk)) * (gamma_fgn(h, kk) ** 2 + gamma_fgn(h, kk + 1) *
                                                       gamma_fgn(h, kk - 1))) / big_n ** 2 / count)
    variance = np.mean(x * x)                      # the mean is known to be 0
    lag1 = np.mean(x[:, 1:] * x[:, :-1])
    assert abs(variance - 1.0) < 4 * se_var
    assert abs(lag1 - (2 ** (2 * h - 1) - 1)) < 4 * se_lag1


@pytest.mark.parametrize("h", [0.2, 0.75, 0.95])
def test_fgn_has_the_whole_toeplitz_covariance(h):
    # short series, many of them: every lag up to n − 1, where a wrong embedding would show
    n, count = 12, 200_000
    x = fgn_davies_harte(n, h, seed=5, count=count)
    empirical = x.T @ x / count
    # entries have standard error ≤ √(2/count) ≈ 0.0032
    np.testing.assert_allclose(empirical, toeplitz(gamma_fgn(h, np.arange(n))), atol=0.016)


def test_fgn_is_deterministic_given_the_seed():
    a = fgn_davies_harte(500, 0.7, seed=9, count=3)
    assert np.array_equal(a, fgn_davies_harte(500, 0.7, seed=9, count=3))
    assert not np.array_equal(a, fgn_davies_harte(500, 0.7, seed=10, count=3))
    assert fgn_davies_harte(1, 0.5, seed=0).shape == (1, 1)


def test_fgn_rejects_bad_arguments_and_a_negative_embedding(monkeypatch):
    for bad in (0.0, 1.0, -0.2, 1.5):
        with pytest.raises(ValueError, match=r"hurst must lie in \(0, 1\)"):
            fgn_davies_harte(100, bad, seed=1)
    with pytest.raises(ValueError, match="n must be an integer"):
        fgn_davies_harte(0, 0.5, seed=1)
    with pytest.raises(ValueError, match="count must be an integer"):
        fgn_davies_harte(10, 0.5, seed=1, count=0)
    # not an autocovariance (γ(1) = 0.99, then −0.99): the check must fire
    monkeypatch.setattr(hurst_module, "_autocovariance",
                        lambda h, lags: np.where(lags == 0, 1.0, np.where(lags == 1, 0.99, -0.99)))
    with pytest.raises(ValueError, match="negative eigenvalue"):
        fgn_davies_harte(7, 0.5, seed=1)


# --- windows and the estimator -----------------------------------------------------------------

def test_default_windows():
    large = default_windows(100_000)
    assert large[0] == 10 and large[-1] == 25_000 and 12 <= large.size <= 20
    small = default_windows(255)
    assert small[0] == 8 and small[-1] == 63 and 12 <= small.size <= 20
    for w in (large, small, default_windows(36)):
        assert w.dtype == np.int64 and np.all(np.diff(w) > 0)
    with pytest.raises(ValueError, match="too short"):
        default_windows(35)


def test_estimator_result_and_input_checks():
    x = fgn_davies_harte(2000, 0.5, seed=4)[0]
    result = rescaled_range_hurst(x, calibrate=False)
    assert isinstance(result, HurstRS) and not result.calibrated
    assert result.hurst == result.raw_hurst and math.isnan(result.calibration_se)
    assert (result.n, result.series) == (2000, 1) and 0.9 < result.r2 <= 1.0
    assert np.array_equal(result.windows, default_windows(2000))
    np.testing.assert_array_equal(result.rs, rescaled_range(x[None], result.windows))
    stacked = rescaled_range_hurst(x[None, :], calibrate=False)          # 1-D is a stack of one
    assert stacked.raw_hurst == result.raw_hurst
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.hurst = 0.5
    with pytest.raises(ValueError, match="flat"):
        rescaled_range_hurst(np.ones(100), calibrate=False)
    with pytest.raises(ValueError, match="two distinct"):
        rescaled_range_hurst(x, windows=[10, 10], calibrate=False)
    with pytest.raises(ValueError, match="2 … 2000"):
        rescaled_range_hurst(x, windows=[10, 4000], calibrate=False)
    with pytest.raises(ValueError, match="1-D series or a 2-D"):
        rescaled_range_hurst(np.zeros((2, 2, 50)), calibrate=False)


def test_calibration_table_is_monotone_cached_and_inverts_itself():
    table = rs_calibration(1, 100_000)
    assert rs_calibration(1, 100_000, default_windows(100_000)) is table        # lru_cache
    assert np.all(np.diff(table.raw_mean) > 0)
    for h, raw in zip(table.hurst, table.raw_mean):
        assert table.invert(raw)[0] == pytest.approx(h, abs=1e-12)
    # the known bias, and that the table measures it precisely enough to correct it
    # (values with this fixed calibration seed: 0.528 for H = 0.5, 0.785 for H = 0.8)
    raw_at = dict(zip(np.round(table.hurst, 2), table.raw_mean))
    assert raw_at[0.5] > 0.515 and raw_at[0.8] < 0.79
    assert table.raw_se.max() < 0.003
    assert table.invert(-1.0)[0] == 0.0 and table.invert(2.0)[0] == 1.0


def test_calibrated_mean_of_ten_series_of_100000_is_within_003():
    # The acceptance criterion. Measured (mean over the 10 series, these seeds):
    #   true H   raw (uncalibrated)   calibrated
    #   0.5      0.528                0.501
    #   0.7      0.708                0.707
    #   0.8      0.786                0.802
    # The spread of one calibrated estimate is 0.01–0.02, so the mean of 10 has ~0.005.
    for h in (0.5, 0.7, 0.8):
        series = fgn_davies_harte(100_000, h, seed=100 + int(round(100 * h)), count=10)
        results = [rescaled_range_hurst(x) for x in series]
        assert all(r.calibrated and r.series == 1 and r.n == 100_000 for r in results)
        mean = np.mean([r.hurst for r in results])
        assert mean == pytest.approx(h, abs=0.03), (h, mean)     # the tolerance …
        assert mean == pytest.approx(h, abs=0.012), (h, mean)    # … and what calibration achieves
        if h == 0.5:            # the plain estimator misses that by more (0.528): calibration matters
            assert abs(np.mean([r.raw_hurst for r in results]) - h) > 0.015


def test_calibrated_mean_of_five_256_by_255_stacks_is_within_002():
    # 256 series of 255 samples, like the row increments of a 256² field. The raw bias is
    # larger at this length (measured raw → calibrated means over 5 stacks: 0.5: 0.591 → 0.503,
    # 0.65: 0.690 → 0.654, 0.8: 0.776 → 0.804); the calibrated means were within 0.005 of the
    # truth over three sets of seeds, one stack scatters by ≈0.005, so ±0.02 is the stated tolerance.
    for h in (0.5, 0.65, 0.8):
        results = [rescaled_range_hurst(fgn_davies_harte(255, h, seed=100 + k, count=256)) for k in range(5)]
        assert all(r.series == 256 and r.n == 255 for r in results)
        mean = np.mean([r.hurst for r in results])
        assert mean == pytest.approx(h, abs=0.02), (h, mean)
        raw = np.mean([r.raw_hurst for r in results])
        assert abs(raw - h) > abs(mean - h)       # here the bias is far larger than the scatter


def test_the_calibration_cached_on_disk_equals_a_fresh_one():
    from fractscape.analysis import hurst

    windows = tuple(int(w) for w in default_windows(200))
    fresh = hurst._compute_calibration_table(8, 200, windows)
    hurst._calibration_table.cache_clear()
    first = hurst._calibration_table(8, 200, windows)          # computes and writes the file
    hurst._calibration_table.cache_clear()
    again = hurst._calibration_table(8, 200, windows)          # reads it back
    for table in (first, again):
        assert np.array_equal(table.raw_mean, fresh.raw_mean) and np.array_equal(table.raw_sd, fresh.raw_sd)
        assert table.replicates == fresh.replicates
