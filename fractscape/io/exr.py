"""OpenEXR heightmaps through the OpenEXR 3.x Python bindings.

Traps handled here (each checked on the bindings):

* The bindings write non-contiguous arrays (e.g. a transposed view) wrongly
  without an error, so every channel is copied to C-contiguous float32.
* Header values are narrowed silently: Python floats become 32-bit and ints
  over 2^31 wrap. Metadata is therefore written as strings, which round-trip
  exactly (``fractscape.cell_size_m = "0.5"``, ``fractscape.seed = "…"``).
* Only lossless compression (ZIP, PIZ, none) with 32-bit floats: DWAA and half
  floats are off by up to metres on tall terrains.
* The library compresses on one thread unless told otherwise.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

__all__ = ["COMPRESSIONS", "write_exr", "read_exr"]

COMPRESSIONS = ("zip", "piz", "none")


def _compression(name: str):
    import OpenEXR

    return {"zip": OpenEXR.ZIP_COMPRESSION, "piz": OpenEXR.PIZ_COMPRESSION,
            "none": OpenEXR.NO_COMPRESSION}[name]


def write_exr(path: str | Path, channels: dict[str, np.ndarray], *,
              attributes: dict[str, str] | None = None, compression: str = "zip",
              threads: int | None = None) -> None:
    """Write a scanline EXR with one FLOAT channel per entry of ``channels``.

    Parameters
    ----------
    channels : dict name -> ndarray, shape (rows, cols)
        Row 0 is the top (north) line of the image. All the same shape.
    attributes : dict name -> str
        Extra header attributes; values must be strings (see module notes).
    compression : {"zip", "piz", "none"}
    threads : int, optional
        Threads the library may compress with (default: all cores).
    """
    import OpenEXR

    if not channels:
        raise ValueError("an EXR needs at least one channel")
    shapes = {np.shape(a) for a in channels.values()}
    if len(shapes) != 1 or len(next(iter(shapes))) != 2:
        raise ValueError(f"channels must be 2-D arrays of one shape, got {sorted(shapes)}")
    if compression not in COMPRESSIONS:
        raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
    header = {"compression": _compression(compression), "type": OpenEXR.scanlineimage}
    for key, value in (attributes or {}).items():
        if not isinstance(value, str):
            raise TypeError(f"EXR attribute {key!r} must be a string (the bindings narrow numbers)")
        header[key] = value
    data = {name: np.ascontiguousarray(array, dtype=np.float32) for name, array in channels.items()}
    OpenEXR.set_global_thread_count(max(1, threads or os.cpu_count() or 1))
    with OpenEXR.File(header, data) as exr:
        exr.write(str(path))


def read_exr(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Read every channel and the header of an EXR written by :func:`write_exr`.

    Parameters
    ----------
    path : str or pathlib.Path
        The EXR file.

    Returns
    -------
    channels : dict of str → ndarray
        Each channel's pixels by channel name, as the bindings return them ((rows, cols)
        float32 arrays for a file of :func:`write_exr`; row 0 the top (north) line).
    header : dict
        The file's header attributes by name (fractscape's metadata as strings, see the
        module notes).
    """
    import OpenEXR

    with OpenEXR.File(str(path)) as exr:
        header = dict(exr.header())
        channels = {name: np.array(ch.pixels) for name, ch in exr.channels().items()}
    return channels, header
