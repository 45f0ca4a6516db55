"""The bench scripts run (on a tiny grid), so they cannot rot unnoticed."""

import subprocess
import sys

import pytest

from tests.conftest import ROOT


#: each script on a small grid (--quick or small arguments), and a line its output must hold
SCRIPTS = [
    ("row_balance.py", ["--size", "64x36", "--repeats", "1", "--threads", "1"], "(layer "),
    ("paper_setting.py", ["--quick"], "480×270, N_max 300"),
    ("community_terrain.py", [], "| A |"),
    ("science_checks.py", [], "Koch curve"),
    ("vegetation_checks.py", ["--quick"], "| ginkgo | arbor |"),
    ("water_checks.py", ["--quick"], "| 1.2 |"),
    ("forest_and_ripple.py", ["--repeats", "1", "--plants", "4"], "ripple frame"),
    ("design_checks.py", ["--quick"], "| B | 4 |"),
    ("block_size.py", ["--quick"], "| BLOCK | STEPS |"),
    ("memory_stages.py", ["configs/community_a.yaml", "--set", "site.cell_size_m=1.0"], "| step |"),
    ("memory_kept.py", ["configs/community_a.yaml", "--set", "site.cell_size_m=1.0", "--top", "5"], "| kept |"),
    ("startup_parts.py", ["--quick"], "collections"),
    ("stage_parts.py", ["configs/community_a.yaml", "--repeats", "1"], "route searches"),
]


@pytest.mark.parametrize("script, args, mark", SCRIPTS, ids=[s for s, _, _ in SCRIPTS])
def test_bench_script_runs(script, args, mark):
    result = subprocess.run([sys.executable, str(ROOT / "bench" / script), *args], capture_output=True,
                            text=True, timeout=300, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    assert mark in result.stdout, result.stdout[-2000:]


def test_row_balance_refuses_impossible_thread_counts():
    result = subprocess.run([sys.executable, str(ROOT / "bench" / "row_balance.py"), "--threads", "999"],
                            capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert result.returncode == 2 and "--threads must be between" in result.stderr
