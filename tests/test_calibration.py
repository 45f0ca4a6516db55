"""Calibration tables are computed once per machine and then read back to the bit."""

import numpy as np
import pytest

from fractscape import _jit, calibration


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(_jit, "CACHE_DIR", str(tmp_path))
    return tmp_path


def test_a_table_is_computed_once_then_read_back_exactly(cache_dir):
    calls = []

    def compute():
        calls.append(1)
        return {"a": np.linspace(0.1, 0.9, 7) ** 1.5, "n": np.int64(3)}

    first = calibration.cached_tables("t-7", b"v1", compute, ("a", "n"))
    again = calibration.cached_tables("t-7", b"v1", compute, ("a", "n"))
    assert len(calls) == 1 and again["a"].tobytes() == first["a"].tobytes() and int(again["n"]) == 3
    assert not again["a"].flags.writeable
    calibration.cached_tables("t-7", b"v2", compute, ("a", "n"))        # another key: computed again
    assert len(calls) == 2 and len(list(cache_dir.glob("t-7-*.npz"))) == 2


def test_a_corrupt_table_is_computed_again_and_no_cache_computes_every_time(cache_dir, monkeypatch):
    calls = []

    def compute():
        calls.append(1)
        return {"a": np.arange(4.0)}

    calibration.table_path("t", b"k").write_bytes(b"not an npz")
    assert calibration.cached_tables("t", b"k", compute, ("a",))["a"].tolist() == [0, 1, 2, 3]
    assert len(calls) == 1 and calibration.cached_tables("t", b"k", compute, ("a",))["a"].tolist() == [0, 1, 2, 3]
    assert len(calls) == 1                                             # the recomputed file is good
    monkeypatch.setattr(_jit, "CACHE_DIR", None)
    calibration.cached_tables("t", b"k", compute, ("a",))
    calibration.cached_tables("t", b"k", compute, ("a",))
    assert len(calls) == 3


def test_the_effective_hurst_table_reads_back_what_it_computed(cache_dir):
    from fractscape.water import stage

    stage._effective_hurst_table.cache_clear()
    computed = stage._effective_hurst_table(6, "standard")
    assert len(list(cache_dir.glob("effective-hurst-6-standard-*.npz"))) == 1
    stage._effective_hurst_table.cache_clear()
    loaded = stage._effective_hurst_table(6, "standard")
    stage._effective_hurst_table.cache_clear()
    assert loaded.tobytes() == computed.tobytes() and np.all(np.diff(loaded) >= 0)
