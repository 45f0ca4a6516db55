"""The bench scripts run (on a tiny grid), so they cannot rot unnoticed."""

import subprocess
import sys

import pytest

from tests.conftest import ROOT


@pytest.mark.parametrize("script, args", [
    ("row_balance.py", ["--size", "64x36", "--repeats", "1", "--threads", "1"]),
    ("paper_setting.py", ["--repeats", "1"]),
    ("community_terrain.py", []),
    ("science_checks.py", []),
    ("vegetation_checks.py", ["--quick"]),
    ("water_checks.py", ["--quick"]),
    ("forest_and_ripple.py", ["--repeats", "1", "--plants", "4"]),
    ("design_checks.py", ["--quick"]),
    ("block_size.py", ["--quick"]),
    ("memory_stages.py", ["configs/community_b.yaml"]),
    ("memory_kept.py", ["configs/community_a.yaml", "--set", "site.cell_size_m=1.0", "--top", "5"]),
    ("startup_parts.py", ["--repeats", "1"]),
])
def test_bench_script_runs(script, args):
    result = subprocess.run([sys.executable, str(ROOT / "bench" / script), *args], capture_output=True,
                            text=True, timeout=300, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert any(mark in result.stdout for mark in ("layer", "| A |", "Koch curve", "| ginkgo | arbor |", "| 1.2 |", "ripple frame", "| B | 4 |",
                                                  "| BLOCK | STEPS |", "| step |", "collections", "| kept |"))


def test_row_balance_refuses_impossible_thread_counts():
    result = subprocess.run([sys.executable, str(ROOT / "bench" / "row_balance.py"), "--threads", "999"],
                            capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert result.returncode == 2 and "--threads must be between" in result.stderr
