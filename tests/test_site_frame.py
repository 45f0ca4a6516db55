"""The site frame: x east, y north, origin SW corner, row 0 north, glTF (east, up, south)."""

import numpy as np
import pytest

from fractscape.project import parse_project
from fractscape.site.frame import SiteGrid
from fractscape.pipeline import Context
from fractscape.terrain.stage import TerrainStage
from tests.conftest import run_declared

GRID = SiteGrid(rows=10, columns=20, cell_size_m=0.5)   # 10 m wide, 5 m deep


def test_cell_centres_and_lookup_agree():
    assert GRID.cell_of(0.1, 4.9) == (0, 0)             # north-west corner cell
    assert GRID.cell_of(9.9, 0.1) == (9, 19)            # south-east corner cell
    assert GRID.cell_of(10.0, 0.0) == (9, 19)           # far edges belong to the last cell
    x, y = GRID.cell_centre(0, 0)
    assert (x, y) == (0.25, 4.75)
    rows, cols = np.mgrid[0:10, 0:20]
    xs, ys = GRID.cell_centre(rows, cols)
    back = GRID.cell_of(xs, ys)
    assert np.array_equal(back[0], rows) and np.array_equal(back[1], cols)


def test_points_outside_the_site_are_refused():
    with pytest.raises(ValueError, match="outside"):
        GRID.cell_of(-0.1, 1.0)


def test_gltf_axes_are_east_up_south():
    np.testing.assert_array_equal(SiteGrid.to_gltf(3.0, 4.0, 1.5), [3.0, 1.5, -4.0])


def test_a_feature_at_a_known_site_point_lands_in_the_right_cell():
    # The window maps site point (x, y) to c = centre + (x - W/2, y - D/2) * width / W.
    # With the centre at 0 and width 4 on a 40 m x 20 m site, c = -1 (inside the set, the
    # period-2 bulb) is at (10, 10) and c = 1.5 + 0.5i (far outside) at (35, 15).
    project = parse_project("""
name: frame test
site: {width_m: 40, depth_m: 20, cell_size_m: 0.5}
terrain: {n_max: 100, h_min_m: 0.0, h_max_m: 2.0, smooth: false, window: {centre: [0, 0], width: 4.0}}
""")
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    run_declared(TerrainStage(), ctx)
    height = ctx.grids["height"]
    # cell (row 20, col 20) spans x 10–10.5, y 9.5–10: its centre is c = -0.975 - 0.025i, inside.
    assert grid.cell_of(10.2, 9.8) == (20, 20)
    assert height[20, 20] == 2.0
    row, col = grid.cell_of(35.1, 15.1)
    assert (row, col) == (9, 70)
    assert height[row, col] < 0.1          # escapes after a couple of iterations
    # north/south is not mirrored: the point mirrored across the real axis, c = 1.5 - 0.5i,
    # is at (35, 5) and has the same count (the set is symmetric), while c = -1.9 + 0.9i
    # (north-west, outside) is low and c = -0.1 + 0.0i (in the cardioid, centre-ish) is high.
    assert height[grid.cell_of(35.1, 4.9)] == height[row, col]
    assert height[grid.cell_of(1.0, 19.0)] < 0.1
    assert height[grid.cell_of(19.0, 10.0)] == 2.0
    x, y = grid.cell_centre(row, col)
    np.testing.assert_allclose(SiteGrid.to_gltf(x, y, height[row, col]), [35.25, height[row, col], -15.25])


def test_north_is_up_the_imaginary_axis_and_row_zero():
    # An off-axis window breaks the set's mirror symmetry: c = -0.5 (in the cardioid) lies
    # at site point (20, 4), south of the centre; c = -0.5 + 1.2i (outside) at (20, 16).
    project = parse_project("""
name: frame test
site: {width_m: 40, depth_m: 20, cell_size_m: 0.5}
terrain: {n_max: 100, h_min_m: 0.0, h_max_m: 2.0, smooth: false, window: {centre: [-0.5, 0.6], width: 4.0}}
""")
    grid = SiteGrid.from_site(project.config.site)
    ctx = Context(project=project, grid=grid)
    run_declared(TerrainStage(), ctx)
    height = ctx.grids["height"]
    south, north = grid.cell_of(20.1, 4.1), grid.cell_of(20.1, 16.1)
    assert south[0] > north[0]               # the southern point is on a later row
    assert height[south] == 2.0 and height[north] < 0.1
