"""Elevation mapping, eq. (5), and slope, eq. (6)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fractscape.analysis.slope_stats import slope_class_index, slope_statistics
from fractscape.kernels.escape_time import elevation_from_counts, escape_time
from fractscape.kernels.slope import slope_deg
from tests import naive


def test_eq5_maps_zero_and_n_max_to_the_elevation_bounds():
    h = elevation_from_counts(np.array([0.0, 50.0, 100.0]), n_max=100, h_min=0.3, h_max=3.3)
    np.testing.assert_allclose(h, [0.3, 1.8, 3.3])


def test_eq5_invert_and_coefficient():
    h = elevation_from_counts(np.array([0.0, 100.0]), n_max=100, h_min=1.0, h_max=3.0,
                              coefficient=0.4, invert=True)
    np.testing.assert_allclose(h, [1.8, 1.0])


@settings(max_examples=40, deadline=None, derandomize=True)
@given(n_max=st.integers(1, 400), h_min=st.floats(-5, 5), span=st.floats(0.01, 20),
       coefficient=st.floats(0.01, 1.0), smooth=st.booleans(), invert=st.booleans(),
       re=st.floats(-2, 1), im=st.floats(-1.2, 1.2), width=st.floats(1e-3, 4))
def test_eq5_elevation_always_within_bounds(n_max, h_min, span, coefficient, smooth, invert, re, im, width):
    counts = escape_time((6, 7), centre=(re, im), width=width, n_max=n_max, smooth=smooth)
    h = elevation_from_counts(counts, n_max=n_max, h_min=h_min, h_max=h_min + span,
                              coefficient=coefficient, invert=invert)
    assert np.all(h >= h_min) and np.all(h <= h_min + span)


@pytest.mark.parametrize("angle_deg", [0.0, 3.0, 10.0, 25.0, 45.0])
@pytest.mark.parametrize("direction", ["east", "north", "diagonal"])
def test_slope_of_a_plane_is_its_angle(angle_deg, direction):
    rows, cols, cell = 9, 13, 0.5
    y, x = np.mgrid[0:rows, 0:cols] * cell
    grad = math.tan(math.radians(angle_deg))
    plane = {"east": grad * x, "north": -grad * y,
             "diagonal": grad * (x + y) / math.sqrt(2)}[direction]
    s = slope_deg(plane + 1.0, cell)
    np.testing.assert_allclose(s, angle_deg, atol=0.01)  # edges included


def test_ten_degree_ramp_reads_ten_degrees():
    x = np.arange(40) * 0.5
    ramp = np.tile(np.tan(np.radians(10.0)) * x, (30, 1))
    s = slope_deg(ramp, 0.5)
    assert abs(s.mean() - 10.0) < 0.01 and np.ptp(s) < 1e-9


def test_slope_uses_the_cell_size():
    x = np.arange(10, dtype=float)
    ramp = np.tile(x, (5, 1))                      # 1 m per cell
    assert slope_deg(ramp, 1.0)[2, 5] == pytest.approx(45.0)
    assert slope_deg(ramp, 2.0)[2, 5] == pytest.approx(math.degrees(math.atan(0.5)))


def test_slope_equals_numpy_gradient_twin():
    rng = np.random.default_rng(3)
    h = rng.normal(size=(17, 23)).cumsum(axis=0).cumsum(axis=1)
    np.testing.assert_allclose(slope_deg(h, 0.5), naive.slope_deg(h, 0.5), atol=1e-10)


def test_slope_on_a_single_row_or_column():
    assert np.allclose(slope_deg(np.array([[0.0, 1.0, 2.0]]), 1.0), 45.0)
    assert np.allclose(slope_deg(np.array([[0.0], [1.0]]), 1.0), 45.0)


def test_slope_statistics_thresholds():
    s = np.array([0.0, 4.0, 6.0, 9.0, 12.0, 30.0, 30.0, 2.0])
    stats = slope_statistics(s)
    assert stats["share_under_5"] == 3 / 8
    assert stats["share_under_8"] == 4 / 8
    assert stats["share_under_10"] == 5 / 8
    assert stats["share_over_25"] == 2 / 8
    assert stats["max"] == 30.0 and stats["p50"] == pytest.approx(7.5)


def test_slope_classes_follow_the_paper_thresholds():
    assert slope_class_index(np.array([0.0, 4.99, 5.0, 7.9, 8.0, 9.9, 10.0, 24.9, 25.0, 60.0])).tolist() == \
        [0, 0, 1, 1, 2, 2, 3, 3, 4, 4]
