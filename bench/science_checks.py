"""Reproduce the quality figures quoted in docs/science.md.

    python bench/science_checks.py

Prints: fBm spectral slopes for three Hurst exponents, the Koch curve's box-counting
dimension, the variogram's recovery of H on spectral fBm, diamond-square's measured H for
three roughness targets, the simplex extreme, thermal relaxation of a steep random
surface, and the decimated mesh's fidelity on community B.
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fractscape.analysis.dimension import box_counting_dimension, hurst_from_variogram  # noqa: E402
from fractscape.kernels.diamond_square import diamond_square_lattice  # noqa: E402
from fractscape.kernels.noise import fractal_noise, simplex  # noqa: E402
from fractscape.kernels.relax import thermal_relax  # noqa: E402
from fractscape.kernels.slope import slope_deg  # noqa: E402
from tests import naive  # noqa: E402
from tests.test_noise import radial_spectrum_slope  # noqa: E402


def main() -> None:
    for h in (0.3, 0.5, 0.8):
        f = fractal_noise((512, 512), cell_size_m=1.0, wavelength_m=256, seed=1, octaves=8, gain=2 ** -h)
        print(f"fBm H={h}: spectral slope {radial_spectrum_slope(f, 1 / 128, 1 / 4):.3f} "
              f"(target {-(2 * h + 2):.1f}), variogram H {hurst_from_variogram(f).hurst:.3f}")
    koch = box_counting_dimension(naive.koch_curve_mask(7, 2048), sizes=[2, 4, 8, 16])
    print(f"Koch curve, 7 iterations on 2048², boxes 2–16: D = {koch.dimension:.4f} (log4/log3 = {math.log(4) / math.log(3):.4f})")
    for h in (0.3, 0.5, 0.7):
        print(f"spectral fBm H={h}: variogram H {hurst_from_variogram(naive.spectral_fbm(512, h, 4)).hurst:.3f}")
    for h in (0.4, 0.6, 0.8):
        hs = [hurst_from_variogram(diamond_square_lattice((1, 1), 9, roughness=2 ** -h, seed=s)).hurst for s in (5, 6, 7)]
        print(f"diamond-square roughness 2^-{h}: H {min(hs):.3f}–{max(hs):.3f} (seeds 5–7)")
    grid = np.linspace(0, 40, 1500)
    extreme = max(abs(simplex(x, y, s)) for s in (1, 2, 3) for x in grid[::3] for y in grid[::3])
    print(f"simplex |n| max on a 500² scan of three seeds: {extreme:.6f}")
    rng = np.random.default_rng(0)
    h = rng.normal(size=(50, 70)).cumsum(0).cumsum(1) * 0.05
    relaxed, sweeps, converged = thermal_relax(h, cell_size_m=0.5, talus_deg=30, iterations=5000)
    print(f"thermal: {slope_deg(h, 0.5).max():.1f}° surface → {slope_deg(relaxed, 0.5).max():.4f}° "
          f"in {sweeps} sweeps (converged {converged})")
    decimation()


def decimation() -> None:
    from fractscape.project import load_project
    from fractscape.io.glb import read_glb
    from fractscape.pipeline import generate

    project = load_project(ROOT / "configs" / "community_b.yaml", ["output.mesh_max_triangles=2000"])
    with tempfile.TemporaryDirectory() as tmp:
        generate(project, Path(tmp) / "o")
        scene, _ = read_glb(Path(tmp) / "o" / "terrain.glb")
        mesh = next(iter(scene.geometry.values()))
        from fractscape.io.exr import read_exr
        height = read_exr(Path(tmp) / "o" / "terrain.exr")[0]["height"].astype(float)
    site_area = project.config.site.width_m * project.config.site.depth_m
    footprint = float(mesh.area_faces @ np.abs(mesh.face_normals[:, 1]))
    normals = np.asarray(mesh.vertex_normals)
    face_of_vertex = np.full(len(mesh.vertices), -1)
    face_of_vertex[mesh.faces.ravel()] = np.repeat(np.arange(len(mesh.faces)), 3)
    angle = np.degrees(np.arccos(np.clip((normals * mesh.face_normals[face_of_vertex]).sum(1), -1, 1)))
    print(f"decimated community B ({len(mesh.faces)} triangles): footprint {100 * (1 - footprint / site_area):.2f} % "
          f"short of the site, heights {mesh.vertices[:, 1].min() - height.min():+.3f} / "
          f"{mesh.vertices[:, 1].max() - height.max():+.3f} m beyond the grid's range, vertex vs face normals "
          f"median {np.median(angle):.1f}°, max {angle.max():.0f}°")


if __name__ == "__main__":
    main()
