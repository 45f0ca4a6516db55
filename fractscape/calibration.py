"""Calibration tables computed once per machine: deterministic arrays cached beside the kernels.

Some measurements are corrected by a Monte Carlo calibration with fixed seeds: the R/S bias of
:mod:`fractscape.analysis.hurst`, the effective Hurst exponent of the midpoint generator in
:mod:`fractscape.water.stage`. The same inputs give the same table to the bit, so a table is
computed once and kept as an ``.npz`` in the kernel cache folder (:data:`fractscape._jit.CACHE_DIR`,
itself keyed by fractscape's version and the kernel sources), under a name with a hash of what it
depends on. An unreadable or partial file is computed again, never trusted; two runs at once write
through a temporary file and one atomic rename; without a writable cache the table is computed each
time.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["cached_tables", "table_path"]


def table_path(name: str, key: bytes) -> Path | None:
    """Where the table ``name`` with dependencies ``key`` is cached (None: no writable cache).

    Parameters
    ----------
    name : str
        The table's kind and shape, e.g. ``"rs-calibration-64x512"``.
    key : bytes
        Everything the table depends on beyond the kernels: the sources of the modules that make it
        and its parameters (``repr`` of them).
    """
    from . import _jit

    if not _jit.CACHE_DIR:
        return None
    return Path(_jit.CACHE_DIR) / f"{name}-{hashlib.sha256(key).hexdigest()[:16]}.npz"


def cached_tables(name: str, key: bytes, compute: Callable[[], dict], names: tuple[str, ...]) -> dict:
    """The arrays ``names`` of a calibration table: from the cache when a run already made them, else
    ``compute()`` (then stored).

    Parameters
    ----------
    name, key
        As for :func:`table_path`.
    compute : callable
        Returns a dict holding at least the arrays ``names`` (deterministic: the same every call).
    names : tuple of str
        The arrays to store and return.

    Returns
    -------
    dict of str → numpy.ndarray
        Read-only arrays, equal to the bit to what ``compute()`` returns.
    """
    path = table_path(name, key)
    if path is not None and path.exists():
        try:
            with np.load(path) as data:
                arrays = {n: np.array(data[n]) for n in names}
            for array in arrays.values():
                array.flags.writeable = False
            return arrays
        except (OSError, ValueError, KeyError, EOFError):
            pass                                   # unreadable or partial: compute it again
    computed = compute()
    arrays = {n: np.asarray(computed[n]) for n in names}
    if path is not None:
        try:
            tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
            np.savez(tmp, **arrays)
            os.replace(tmp, path)
        except OSError:
            pass                                   # a read-only cache only costs time
    for array in arrays.values():
        array.flags.writeable = False
    return arrays
