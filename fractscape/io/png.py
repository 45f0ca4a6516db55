"""PNG data files: 16-bit heightmaps and 8-bit RGB(A) maps, with no gamma or colour chunk (the
preview picture is :mod:`fractscape.io.preview`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["write_png16", "write_png8"]


def write_png16(path: str | Path, values: np.ndarray) -> None:
    """16-bit greyscale PNG of uint16 ``values`` (row 0 first), with no gamma or colour chunk:
    it is data, not a picture.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG file to write.
    values : (rows, cols) uint16 array
        Sample values, row 0 the first (top) line; other dtypes are cast to uint16.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D.
    """
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint16)
    if values.ndim != 2:
        raise ValueError("a 16-bit heightmap is 2-D")
    Image.fromarray(values).save(str(path), format="PNG")


def write_png8(path: str | Path, values: np.ndarray) -> None:
    """8-bit RGB or RGBA PNG of uint8 ``values`` (rows, cols, 3 | 4), no gamma chunk written.

    Parameters
    ----------
    path : str or pathlib.Path
        PNG file to write.
    values : (rows, cols, 3) or (rows, cols, 4) uint8 array
        RGB or RGBA pixels, row 0 the top line; other dtypes are cast to uint8. Four
        channels give an RGBA PNG, three an RGB one.

    Raises
    ------
    ValueError
        If ``values`` is not (rows, cols, 3) or (rows, cols, 4).
    """
    from PIL import Image

    values = np.ascontiguousarray(values, dtype=np.uint8)
    if values.ndim != 3 or values.shape[2] not in (3, 4):
        raise ValueError("expected (rows, cols, 3) or (rows, cols, 4)")
    Image.fromarray(values, mode="RGBA" if values.shape[2] == 4 else "RGB").save(str(path), format="PNG")
