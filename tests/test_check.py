"""`fractscape check`: regenerate a saved report and compare (the CI regression run)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.io.exr import read_exr, write_exr
from tests.conftest import MINIMAL


@pytest.fixture
def saved(tmp_path, write_project):
    out = tmp_path / "o"
    project = write_project(MINIMAL + "output: {mesh: false, preview: false}\n")
    result = CliRunner().invoke(main, ["generate", str(project), "-o", str(out), "-q", "--set", "seed=11"],
                                catch_exceptions=False)
    assert result.exit_code == 0
    return out / "report.json"


def check(report, *args):
    return CliRunner().invoke(main, ["check", str(report), *args], catch_exceptions=False)


def test_an_unchanged_project_checks_byte_for_byte(saved):
    for threads in ("1", "2"):
        result = check(saved, "--threads", threads)
        assert result.exit_code == 0, result.output
        assert "same outputs and metrics (byte for byte)" in result.output


def test_a_changed_metric_is_reported(saved):
    report = json.loads(saved.read_text())
    report["metrics"]["terrain"]["slope_deg"]["p95"] += 0.5
    saved.write_text(json.dumps(report))
    result = check(saved)
    assert result.exit_code == 1 and "differs: metrics.terrain.slope_deg.p95:" in result.output


def test_a_changed_file_is_reported(saved):
    report = json.loads(saved.read_text())
    report["outputs"][0]["sha256"] = "0" * 64
    saved.write_text(json.dumps(report))
    result = check(saved)
    assert result.exit_code == 1 and f"differs: {report['outputs'][0]['path']}: sha256 000000000000" in result.output


def test_another_environment_compares_decoded_grids_with_tolerances(saved):
    report = json.loads(saved.read_text())
    report["versions"]["numba"] = "0.0.1"                    # as if made with another Numba
    for o in report["outputs"]:
        o["sha256"] = "f" * 64                               # every byte "differs"
    saved.write_text(json.dumps(report))
    result = check(saved)
    assert result.exit_code == 0, result.output
    assert "environment differs (numba)" in result.output and "within tolerances" in result.output
    # a real change of the heights beyond the tolerance is caught
    exr = saved.parent / "terrain.exr"
    channels, header = read_exr(exr)
    channels["height"] = channels["height"] + np.float32(0.01)
    write_exr(exr, channels, attributes={k: v for k, v in header.items() if k.startswith("fractscape.")})
    result = check(saved)
    assert result.exit_code == 1 and "terrain.exr: channel 'height' differs by up to 0.01" in result.output
