"""Golden reports: the shipped communities still give the landscapes recorded in tests/golden/.

Regenerate them after an intended change with `python tests/golden/update.py`.
"""

import json

import pytest
from click.testing import CliRunner

from fractscape.cli import main
from fractscape.project import load_project
from fractscape.config.export import config_to_dict
from tests.conftest import ROOT

GOLDEN = sorted((ROOT / "tests" / "golden").glob("community_*/report.json"))


def test_every_shipped_community_has_a_golden_report():
    assert [p.parent.name for p in GOLDEN] == sorted(p.stem for p in (ROOT / "configs").glob("community_*.yaml"))


@pytest.mark.slow
@pytest.mark.parametrize("report", GOLDEN, ids=lambda p: p.parent.name)
def test_golden_report_still_holds(report):
    saved = json.loads(report.read_text())
    config = load_project(ROOT / "configs" / f"{report.parent.name}.yaml").config
    assert saved["parameters"] == json.loads(json.dumps(config_to_dict(config))), \
        "the shipped config changed: run python tests/golden/update.py"
    result = CliRunner().invoke(main, ["check", str(report)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
