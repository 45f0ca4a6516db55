"""Escape time, eq. (1)–(4): the kernel against the book."""

import numpy as np
import pytest

from fractscape.kernels.escape_time import (conjugate_rows, escape_count, escape_time, in_cardioid_or_bulb,
                                            interleaved_row_order, pixel_to_complex)
from tests import naive

WHOLE_SET = dict(centre=(-0.75, 0.0), width=3.0)


def test_integer_counts_equal_the_naive_twin_exactly():
    counts = escape_time((24, 32), n_max=80, smooth=False, **WHOLE_SET)
    assert np.array_equal(counts, naive.escape_counts((24, 32), n_max=80, **WHOLE_SET))


def test_cardioid_and_bulb_shortcut_gives_identical_counts():
    # A window over the main cardioid and the period-2 bulb, where the shortcut fires
    # on most cells; the naive twin iterates every point to N_max.
    window = dict(centre=(-0.6, 0.0), width=1.8)
    counts = escape_time((30, 40), n_max=200, smooth=False, **window)
    expected = naive.escape_counts((30, 40), n_max=200, **window)
    shortcut = np.array([[in_cardioid_or_bulb(*pixel_to_complex(r, c, 30, 40, -0.6, 0.0, 1.8))
                          for c in range(40)] for r in range(30)])
    assert shortcut.sum() > 300  # the test exercises the shortcut
    assert np.array_equal(counts, expected)


def test_smooth_counts_equal_the_naive_twin():
    counts = escape_time((16, 20), n_max=60, smooth=True, bailout_radius=1024.0, **WHOLE_SET)
    expected = naive.escape_counts((16, 20), n_max=60, smooth=True, bailout_radius=1024.0, **WHOLE_SET)
    np.testing.assert_allclose(counts, expected, rtol=0, atol=1e-12)


def test_known_points():
    # c = 0 and c = -1 are in the set; c = 1 escapes at n = 2 (z1 = 1, z2 = 2, z3 = 5: |z3|² > 4 at n = 3)
    assert escape_count(0.0, 0.0, 100, 4.0, False) == 100
    assert escape_count(-1.0, 0.0, 100, 4.0, False) == 100
    assert escape_count(1.0, 0.0, 100, 4.0, False) == 3
    assert escape_count(3.0, 0.0, 100, 4.0, False) == 1   # |z1|² = 9 > 4
    assert escape_count(-2.0, 0.0, 100, 4.0, False) == 100  # z stays at 2: |z|² = 4 is not > 4


def test_counts_stay_within_zero_and_n_max():
    for smooth in (False, True):
        counts = escape_time((40, 50), n_max=37, smooth=smooth, centre=(-0.5, 0.3), width=4.0)
        assert counts.min() >= 0 and counts.max() <= 37


def test_smooth_count_is_continuous_with_a_large_bailout_only():
    xs = np.linspace(0.5, 2.5, 20001)  # a ray outside the set crossing several band edges
    def max_jump(radius):
        nu = np.array([escape_count(x, 0.3, 500, radius * radius, True) for x in xs])
        return np.abs(np.diff(nu)).max()
    assert max_jump(1024.0) < 0.01
    assert max_jump(2.0) > 0.2  # radius 2 (eq. (4)) still jumps at band edges


def test_pixel_mapping_square_pixels_north_up():
    rows, cols = 4, 8
    step = 2.0 / cols
    x0, y0 = pixel_to_complex(0, 0, rows, cols, 1.0, -1.0, 2.0)
    x1, y1 = pixel_to_complex(rows - 1, cols - 1, rows, cols, 1.0, -1.0, 2.0)
    assert x0 == pytest.approx(1.0 - 1.0 + step / 2) and x1 == pytest.approx(2.0 - step / 2)
    assert y0 > y1  # row 0 is north: larger imaginary part
    assert y0 - y1 == pytest.approx((rows - 1) * step)  # square pixels


def test_tiles_stitch_to_the_whole_grid_bit_for_bit():
    args = dict(n_max=90, smooth=True, centre=(-0.7, 0.25), width=1.2)
    whole = escape_time((37, 53), **args)
    stitched = np.empty_like(whole)
    for r0, r1 in ((0, 20), (20, 37)):
        for c0, c1 in ((0, 11), (11, 53)):
            stitched[r0:r1, c0:c1] = escape_time((37, 53), tile=(r0, c0, r1 - r0, c1 - c0), **args)
    assert np.array_equal(whole, stitched)


@pytest.mark.parametrize("rows", [1, 2, 3, 10, 64, 1080])
def test_interleaved_row_order_is_a_permutation_that_spreads_blocks(rows):
    order = interleaved_row_order(rows)
    assert sorted(order.tolist()) == list(range(rows))
    if rows >= 64:
        half = order[: rows // 2]
        # the first half of the schedule covers both halves of the image about equally
        assert abs(np.count_nonzero(half < rows // 2) - rows // 4) <= rows // 16


def test_row_order_does_not_change_the_result():
    args = dict(n_max=120, smooth=True, centre=(-0.75, 0.0), width=3.0)
    assert np.array_equal(escape_time((50, 60), row_order="contiguous", **args),
                          escape_time((50, 60), row_order="interleaved", **args))


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_max=0), "n_max"),
    (dict(n_max=10, width=-1.0), "width"),
    (dict(n_max=10, bailout_radius=1.0), "bailout"),
    (dict(n_max=10, tile=(0, 0, 9, 9)), "tile"),
])
def test_wrapper_rejects_bad_arguments(kwargs, match):
    args = dict(centre=(0.0, 0.0), width=3.0) | kwargs
    with pytest.raises(ValueError, match=match):
        escape_time((4, 4), **args)


@pytest.mark.parametrize("smooth", [False, True])
@pytest.mark.parametrize("window", [((-0.75, 0.0), 3.5), ((-0.7435, 0.1314), 0.002), ((0.3, 0.03), 0.1),
                                    ((-0.56, 0.64), 0.1)])
@pytest.mark.parametrize("n_max", [7, 64, 300])
def test_block_loop_equals_the_per_pixel_loop(smooth, window, n_max):
    # 37 columns: one full 32-pixel block and a partial one
    args = dict(centre=window[0], width=window[1], n_max=n_max, smooth=smooth)
    assert np.array_equal(escape_time((23, 37), **args), escape_time((23, 37), vectorised=False, **args))


def test_a_window_on_the_real_axis_iterates_one_row_of_each_conjugate_pair():
    iterated, copies, sources = conjugate_rows(0, 6, 6, 9, 0.0, 3.0)
    assert iterated.tolist() == [0, 1, 2] and copies.tolist() == [3, 4, 5] and sources.tolist() == [2, 1, 0]
    iterated, copies, sources = conjugate_rows(0, 7, 7, 9, 0.0, 3.0)     # the middle row is its own twin
    assert iterated.tolist() == [0, 1, 2, 3] and copies.tolist() == [4, 5, 6] and sources.tolist() == [2, 1, 0]
    # a tile from row 4 of 10: rows 4 and 5 (grid rows 4, 5 are twins), rows 6–7 copy grid rows 3–2,
    # which the tile does not hold: iterated
    iterated, copies, sources = conjugate_rows(4, 4, 10, 9, 0.0, 3.0)
    assert iterated.tolist() == [0, 2, 3] and copies.tolist() == [1] and sources.tolist() == [0]
    # off the axis every row is iterated
    iterated, copies, _ = conjugate_rows(0, 6, 6, 9, 0.25, 3.0)
    assert iterated.tolist() == list(range(6)) and copies.size == 0


@pytest.mark.parametrize("smooth", [False, True])
@pytest.mark.parametrize("vectorised", [True, False])
@pytest.mark.parametrize("shape, tile", [((24, 37), None), ((25, 37), None), ((1, 5), None), ((40, 37), (3, 2, 30, 30)),
                                         ((40, 37), (25, 0, 15, 37)), ((41, 37), (10, 5, 21, 20))])
def test_conjugate_rows_copied_equal_every_row_iterated(smooth, vectorised, shape, tile):
    # z² + c̄ is the conjugate of z² + c in float64 arithmetic: the copied rows carry the same bits
    args = dict(centre=(-0.75, 0.0), width=3.0, n_max=120, smooth=smooth, tile=tile, vectorised=vectorised)
    mirrored = escape_time(shape, **args)
    assert mirrored.tobytes() == escape_time(shape, mirror=False, **args).tobytes()
    whole = escape_time(shape, **(args | dict(tile=None, mirror=False)))
    r0, c0, rows, cols = tile or (0, 0, *shape)
    assert mirrored.tobytes() == whole[r0:r0 + rows, c0:c0 + cols].tobytes()
    if shape[0] > 1 and tile is None:
        assert np.array_equal(mirrored, mirrored[::-1])            # symmetric about the real axis
