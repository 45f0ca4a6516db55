"""Gradient noise and its fractal sums (thesis 2.3, 3.1.1)."""

import numpy as np
import pytest

from fractscape.analysis.dimension import hurst_from_variogram
from fractscape.kernels.noise import fractal_noise, perlin, simplex
from tests import naive
from tests.conftest import with_threads


def radial_spectrum_slope(field, kmin, kmax):
    power = np.abs(np.fft.fft2(field - field.mean())) ** 2
    kx = np.fft.fftfreq(field.shape[0])
    k = np.sqrt(kx[:, None] ** 2 + kx[None, :] ** 2).ravel()
    edges = np.logspace(np.log10(kmin), np.log10(kmax), 12)
    which = np.digitize(k, edges)
    mean_power = np.array([power.ravel()[which == i].mean() for i in range(1, edges.size)])
    return np.polyfit(np.log(np.sqrt(edges[1:] * edges[:-1])), np.log(mean_power), 1)[0]


POINTS = np.random.default_rng(0).uniform(0, 40, size=(20000, 2))


@pytest.mark.parametrize("basis", [perlin, simplex])
def test_noise_lies_in_minus_one_to_one_and_varies(basis):
    values = np.array([basis(x, y, 11) for x, y in POINTS])
    assert values.min() >= -1.0 - 1e-12 and values.max() <= 1.0 + 1e-12
    assert values.std() > 0.2 and abs(values.mean()) < 0.05


def test_perlin_is_zero_on_every_lattice_point():
    for ix in range(-3, 30, 7):
        for iy in range(0, 40, 9):
            assert perlin(float(ix), float(iy), 5) == 0.0


def test_perlin_equals_the_naive_twin():
    for x, y in POINTS[:300]:
        assert perlin(x, y, 3) == pytest.approx(naive.perlin(x, y, 3), abs=1e-12)


def test_lattice_zeros_appear_on_the_grid_at_wavelength_multiples():
    # cell 1 m, wavelength 0.5 m: cell centres (c + 0.5) m are odd multiples of λ
    f = fractal_noise((6, 6), cell_size_m=1.0, wavelength_m=0.5, seed=2, fractal="none")
    assert np.all(f == 0.5)


@pytest.mark.parametrize("fractal", ["fbm", "ridged", "billow", "none"])
@pytest.mark.parametrize("basis", ["perlin", "simplex"])
def test_fractal_sums_lie_in_zero_one(basis, fractal):
    f = fractal_noise((64, 80), cell_size_m=0.5, wavelength_m=12, seed=4, basis=basis, fractal=fractal)
    assert f.min() >= 0.0 and f.max() <= 1.0 and f.std() > 0.02


@pytest.mark.parametrize("hurst", [0.3, 0.5, 0.8])
def test_fbm_spectral_slope_follows_gain(hurst):
    # gain = lacunarity^-H gives |F(k)|² ∝ k^-(2H+2) between the first and last octave
    f = fractal_noise((512, 512), cell_size_m=1.0, wavelength_m=256, seed=1, octaves=8, gain=2 ** -hurst)
    assert radial_spectrum_slope(f, 1 / 128, 1 / 4) == pytest.approx(-(2 * hurst + 2), abs=0.35)
    assert hurst_from_variogram(f).hurst == pytest.approx(hurst, abs=0.1)


def test_more_octaves_add_fine_detail_and_lower_gain_less_of_it():
    def roughness(**kw):
        f = fractal_noise((128, 128), cell_size_m=0.5, wavelength_m=32, seed=9, **kw)
        return np.mean(np.abs(np.diff(f, axis=1)))
    assert roughness(octaves=1) < roughness(octaves=4) < roughness(octaves=7)
    assert roughness(octaves=6, gain=0.3) < roughness(octaves=6, gain=0.7)


def test_seed_and_layer_select_the_field():
    args = dict(cell_size_m=0.5, wavelength_m=10)
    a = fractal_noise((32, 32), seed=1, **args)
    assert np.array_equal(a, fractal_noise((32, 32), seed=1, **args))
    assert not np.array_equal(a, fractal_noise((32, 32), seed=2, **args))
    assert not np.array_equal(a, fractal_noise((32, 32), seed=1, layer=1, **args))


def test_tiles_and_threads_do_not_change_noise():
    args = dict(cell_size_m=0.5, wavelength_m=7.3, seed=5, basis="simplex", fractal="ridged", octaves=5)
    whole = fractal_noise((45, 61), **args)
    tile = fractal_noise((45, 61), tile=(10, 20, 30, 41), **args)
    assert np.array_equal(tile, whole[10:40, 20:61])
    assert np.array_equal(with_threads(1, fractal_noise, (45, 61), **args),
                          with_threads(2, fractal_noise, (45, 61), **args))


@pytest.mark.parametrize("fractal", ["fbm", "ridged", "billow", "none"])
def test_row_perlin_kernel_equals_the_per_pixel_path(fractal):
    from fractscape.kernels import noise
    args = dict(cell_size_m=0.5, wavelength_m=7.3, seed=3, octaves=6, fractal=fractal)
    fast = fractal_noise((40, 70), tile=(5, 9, 30, 50), **args)
    slow = np.empty((30, 50))
    noise._fractal_noise_kernel(slow, 5, 9, 40, 0.5, 1 / 7.3, noise.octave_seeds(3, 0, 6), 2.0, 0.5, 0,
                                noise.FRACTALS.index(fractal))
    assert np.array_equal(fast, slow)
