"""EXR writer: channels, orientation, exact header metadata, lossless floats."""

import numpy as np
import OpenEXR
import pytest

from fractscape.io.exr import read_exr, write_exr


@pytest.mark.parametrize("compression", ["zip", "piz", "none"])
def test_round_trip_of_a_non_square_grid(tmp_path, compression):
    rows, cols = 7, 13
    height = (np.arange(rows * cols, dtype=np.float64).reshape(rows, cols) * 0.731 + 850.0)
    slope = np.linspace(0, 89, rows * cols).reshape(rows, cols)
    path = tmp_path / "t.exr"
    write_exr(path, {"height": height, "slope": slope}, attributes={"fractscape.seed": "18446744073709551615"},
              compression=compression)
    channels, header = read_exr(path)
    assert set(channels) == {"height", "slope"}
    assert channels["height"].shape == (rows, cols) and channels["height"].dtype == np.float32
    np.testing.assert_array_equal(channels["height"], height.astype(np.float32))   # lossless float32
    np.testing.assert_array_equal(channels["slope"], slope.astype(np.float32))
    assert channels["height"][0, 1] > channels["height"][0, 0]          # row 0 stays the first line
    assert header["fractscape.seed"] == "18446744073709551615"            # strings round-trip exactly
    # (data window is (0, 0)-(cols-1, rows-1): x is the column)
    assert tuple(header["dataWindow"][1]) == (cols - 1, rows - 1)


def test_transposed_views_are_written_as_seen(tmp_path):
    base = np.arange(6 * 4, dtype=np.float32).reshape(6, 4)
    view = base.T                     # 4 x 6, not C-contiguous
    write_exr(tmp_path / "v.exr", {"Y": view})
    channels, _ = read_exr(tmp_path / "v.exr")
    np.testing.assert_array_equal(channels["Y"], view)


def test_numeric_attributes_are_refused():
    with pytest.raises(TypeError, match="string"):
        write_exr("unused.exr", {"Y": np.zeros((2, 2))}, attributes={"fractscape.cell_size_m": 0.1})


def test_the_written_file_is_an_openexr_file(tmp_path):
    write_exr(tmp_path / "y.exr", {"Y": np.ones((3, 5))})
    assert OpenEXR.isOpenExrFile(str(tmp_path / "y.exr"))
