"""Diamond-square midpoint displacement (thesis 3.1.2)."""

import numpy as np
import pytest

from fractscape.analysis.dimension import hurst_from_variogram
from fractscape.kernels.diamond_square import diamond_square, diamond_square_lattice, lattice_levels
from tests import naive
from tests.conftest import with_threads


@pytest.mark.parametrize("squares, levels", [((1, 1), 0), ((1, 1), 4), ((2, 3), 3)])
def test_lattice_equals_the_thesis_algorithm(squares, levels):
    fast = diamond_square_lattice(squares, levels, roughness=0.6, seed=7, stream=2)
    slow = naive.diamond_square_lattice(squares, levels, 0.6, 7, 2)
    assert fast.shape == (squares[0] * 2 ** levels + 1, squares[1] * 2 ** levels + 1)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-12)


def test_a_single_square_has_the_classic_two_to_the_n_plus_one_points():
    assert diamond_square_lattice((1, 1), 7, roughness=0.5, seed=1).shape == (129, 129)


def test_lattice_covers_the_site_down_to_the_cell():
    assert lattice_levels(100.0, 25.0, 0.5) == (4, 6)        # 25 m / 2^6 = 0.39 m ≤ 0.5 m
    assert lattice_levels(10.0, 40.0, 0.5) == (1, 7)


def test_site_field_lies_in_zero_one_and_is_deterministic():
    args = dict(cell_size_m=0.5, wavelength_m=16, roughness=0.6, seed=3)
    f = diamond_square((50, 70), **args)
    assert f.min() >= 0 and f.max() <= 1 and f.std() > 0.05
    assert np.array_equal(f, diamond_square((50, 70), **args))
    assert not np.array_equal(f, diamond_square((50, 70), **(args | {"seed": 4})))


def test_tiles_and_threads_do_not_change_the_field():
    args = dict(cell_size_m=0.5, wavelength_m=9.0, roughness=0.55, seed=11, layer=3)
    whole = diamond_square((41, 57), **args)
    assert np.array_equal(diamond_square((41, 57), tile=(5, 7, 20, 30), **args), whole[5:25, 7:37])
    assert np.array_equal(with_threads(1, diamond_square, (41, 57), **args),
                          with_threads(2, diamond_square, (41, 57), **args))


def test_roughness_sets_the_hurst_exponent():
    # displacement × 2^-H per level gives a surface of Hurst exponent about H
    for hurst in (0.4, 0.8):
        lattice = diamond_square_lattice((1, 1), 9, roughness=2 ** -hurst, seed=5)
        assert hurst_from_variogram(lattice).hurst == pytest.approx(hurst, abs=0.12)
