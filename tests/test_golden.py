"""Golden reports: the shipped configs (communities A, B, C and the real site) still give the
landscapes recorded in tests/golden/.

Regenerate them after an intended change with `python tests/golden/update.py`.
"""

import hashlib
import json
import os

import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import load_project
from fractscape.check import compare_runs
from fractscape.config.export import resolved_parameters
from tests.conftest import ROOT

GOLDEN = sorted((ROOT / "tests" / "golden").glob("*/report.json"))


def test_every_shipped_config_has_a_golden_report():
    assert [p.parent.name for p in GOLDEN] == sorted(p.stem for p in (ROOT / "configs").glob("*.yaml"))


@pytest.mark.slow
@pytest.mark.parametrize("report", GOLDEN, ids=lambda p: p.parent.name)
def test_golden_report_still_holds(report, shipped_runs):
    """The session's run of the shipped config gives the golden report's outputs and metrics: byte
    for byte where the versions equal the pinned ones (constraints.txt), within tolerances elsewhere."""
    saved = json.loads(report.read_text())
    config_file = ROOT / "configs" / f"{report.parent.name}.yaml"
    config = load_project(config_file).config
    assert saved["parameters"] == json.loads(json.dumps(resolved_parameters(config))), \
        "the shipped config changed: run python tests/golden/update.py"
    assert saved["project"]["sha256"] == hashlib.sha256(config_file.read_bytes()).hexdigest()
    for item in saved["project"].get("inputs", ()):      # a real site's survey, raster and plan files
        assert item["sha256"] == hashlib.sha256((config_file.parent / item["file"]).read_bytes()).hexdigest(), \
            f"{item['file']} changed: run python tests/golden/update.py"
    out, run = shipped_runs[report.parent.name]
    assert run.exit_code == 0, run.output
    result = compare_runs(saved, report.parent, json.loads((out / "report.json").read_text()), out)
    assert result.ok, "\n".join(result.differences)
    if os.environ.get("CI", "").lower() == "true":
        # CI installs the pinned versions: there the goldens must hold byte for byte
        assert result.same_environment, result.notes

