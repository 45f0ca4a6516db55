"""Resource guard: the memory estimate is conservative, and runs that cannot fit are refused."""

import tracemalloc

import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import load_project, parse_project
from fractscape.pipeline import generate, planned_steps
from fractscape.memory import estimate_peak_bytes, parse_size
from tests.conftest import ROOT


@pytest.mark.slow
@pytest.mark.parametrize("name, overrides", [("community_c", []), ("community_a", ["site.cell_size_m=0.25"])],
                         ids=["community_c", "community_a_at_0.25m"])
def test_the_estimate_covers_the_measured_peak(tmp_path, shipped_runs, name, overrides):
    # two projects at two cell sizes (C's 89,600 cells at 0.5 m, A's 131,200 at 0.25 m): the per-cell
    # constants are slopes, not one grid's total; A at 0.5 m lies between them and is left out to keep
    # the suite's three tracemalloc runs to two. The session's runs of the shipped configs
    # (shipped_runs, in this process) have compiled and imported everything outside the measurement.
    project = load_project(ROOT / "configs" / f"{name}.yaml", overrides)
    assert shipped_runs[name][1].exit_code == 0
    tracemalloc.start()
    try:
        generate(project, tmp_path / "o")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    estimate = estimate_peak_bytes(project.config, *planned_steps(project.config))["total"]
    assert peak <= estimate <= 4 * peak


def test_a_run_over_the_limit_is_refused_before_anything_is_written(tmp_path):
    path = ROOT / "configs" / "community_a.yaml"
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "--max-memory", "20M"])
    assert result.exit_code == 2
    assert "needs an estimated" in result.output and "more than the 20.0 MiB --max-memory" in result.output
    assert "raise site.cell_size_m to about" in result.output
    assert not (tmp_path / "o").exists()


def test_a_huge_site_is_refused_against_available_memory(monkeypatch):
    from fractscape import memory as resources
    from fractscape.errors import ResourceError
    project = parse_project("name: big\nsite: {width_m: 4000, depth_m: 4000, cell_size_m: 0.5}\n")
    monkeypatch.setattr(resources, "available_bytes", lambda: 8 * 2 ** 30)
    # 64 M cells: about 9.6 GiB, the kept grids (6.7 GiB) and the preview's images (2.9 GiB), the
    # largest step (the plant candidates' 1.8 GiB come and go before the writers start)
    with pytest.raises(ResourceError, match=r"needs an estimated 9\.6 GiB .*most of it: grids.* more than the "
                                            r"8\.0 GiB available; raise site.cell_size_m to about 0\.547 m"):
        resources.check_memory(project.config, *planned_steps(project.config))


@pytest.mark.parametrize("text, expected", [("512M", 512 * 2 ** 20), ("4G", 4 * 2 ** 30), ("1.5GiB", int(1.5 * 2 ** 30)),
                                            ("2000", 2000)])
def test_sizes_parse(text, expected):
    assert parse_size(text) == expected


def test_a_bad_size_is_a_usage_error(tmp_path):
    path = ROOT / "configs" / "community_a.yaml"
    result = CliRunner().invoke(main, ["generate", str(path), "-o", str(tmp_path / "o"), "--max-memory", "lots"])
    assert result.exit_code == 2 and "--max-memory: expected a size" in result.output
