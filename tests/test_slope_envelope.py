"""The slope-limited envelope (kernels/relax.py): exact, so zone shaping never runs out of sweeps."""

import itertools
import math

import numpy as np
import pytest

from fractscape.kernels.relax import envelope_steps, slope_envelope
from fractscape.kernels.slope import slope_deg


def rough(shape=(40, 56), seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=shape).cumsum(0) * 0.3 + rng.normal(size=shape)


@pytest.mark.parametrize("mode", ["balanced", "cut", "fill"])
def test_no_slope_of_eq6_exceeds_a_per_cell_talus_anywhere_edges_and_corners_included(mode):
    h = rough()
    talus = np.random.default_rng(1).uniform(5.0, 40.0, size=h.shape)
    out, changed = slope_envelope(h, cell_size_m=0.5, talus_deg=talus, mode=mode)
    assert (slope_deg(h, 0.5) > talus).any()                       # the input breaks the limits
    assert slope_deg(out, 0.5).max() > 0 and (slope_deg(out, 0.5) <= talus + 1e-9).all()
    assert changed == np.count_nonzero(out != h) > 0


def test_cut_only_lowers_fill_only_raises_and_balanced_lies_between():
    h = rough()
    cut, _ = slope_envelope(h, cell_size_m=0.5, talus_deg=15.0, mode="cut")
    fill, _ = slope_envelope(h, cell_size_m=0.5, talus_deg=15.0, mode="fill")
    mean, _ = slope_envelope(h, cell_size_m=0.5, talus_deg=15.0)
    assert (cut <= h).all() and (fill >= h).all()
    assert np.array_equal(mean, 0.5 * (cut + fill))


def test_the_cut_is_the_highest_surface_under_the_ground_within_the_steps():
    """Against the definition L(x) = min_y h(y) + d(x, y), by Floyd–Warshall over the 8-neighbour graph."""
    h = rough((6, 7), seed=3)
    step = envelope_steps(12.0, h.shape, 0.5)
    rows, cols = h.shape
    n = rows * cols
    d = np.full((n, n), np.inf)
    np.fill_diagonal(d, 0.0)
    for r, c, dr, dc in itertools.product(range(rows), range(cols), (-1, 0, 1), (-1, 0, 1)):
        rv, cv = r + dr, c + dc
        if (dr or dc) and 0 <= rv < rows and 0 <= cv < cols:
            w = (min(step[r, c], step[rv, cv]) if not (dr and dc) else
                 math.sqrt(2.0) * min(step[r, c], step[rv, cv], step[r, cv], step[rv, c]))
            d[r * cols + c, rv * cols + cv] = w
    for k in range(n):
        d = np.minimum(d, d[:, k:k + 1] + d[k:k + 1, :])
    expected = (h.ravel()[None, :] + d).min(axis=1).reshape(h.shape)
    cut, _ = slope_envelope(h, cell_size_m=0.5, talus_deg=12.0, mode="cut")
    np.testing.assert_allclose(cut, expected, rtol=0, atol=1e-12)


def test_ground_within_the_limit_comes_back_bit_for_bit():
    y, x = np.mgrid[0:30, 0:40] * 0.5
    plane = 0.1 * x - 0.05 * y + 3.0                     # 6.4° everywhere
    out, changed = slope_envelope(plane, cell_size_m=0.5, talus_deg=10.0)
    assert changed == 0 and np.array_equal(out, plane)


def test_a_spike_becomes_a_cone_as_steep_along_the_diagonals_as_along_the_axes():
    """The 8-neighbour steps leave no facets along the grid's axes: a 4-neighbour stencil keeps
    diagonal slopes to 1/√2 of the axial ones."""
    h = np.zeros((61, 61))
    h[30, 30] = 5.0
    cone, _ = slope_envelope(h, cell_size_m=0.5, talus_deg=20.0, mode="fill")
    s = slope_deg(cone, 0.5)
    axial, diagonal = s[30, 36], s[36, 36]
    assert 0.9 * 20.0 < axial <= 20.0 and 0.9 * 20.0 < diagonal <= 20.0


def test_bad_talus_or_mode_is_refused():
    with pytest.raises(ValueError, match="talus_deg"):
        slope_envelope(np.zeros((4, 4)), cell_size_m=0.5, talus_deg=90.0)
    with pytest.raises(ValueError, match="mode"):
        slope_envelope(np.zeros((4, 4)), cell_size_m=0.5, talus_deg=10.0, mode="smooth")
