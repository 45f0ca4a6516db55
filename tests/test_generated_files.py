"""The shipped schema and the config reference are generated from the model."""

from fractscape.config.export import SCHEMA_FILE, config_reference_markdown, schema_text
from tests.conftest import ROOT

REGENERATE = "regenerate with: python -m fractscape.config.export (from a checkout, pip install -e .)"


def test_shipped_project_schema_is_up_to_date():
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text(), REGENERATE
    # the installed schema is the repository's
    assert (ROOT / "fractscape" / "data" / "project.schema.json").read_text(encoding="utf-8") == schema_text()


def test_config_reference_in_docs_is_up_to_date():
    assert (ROOT / "docs" / "config-reference.md").read_text(encoding="utf-8") == config_reference_markdown(), \
        REGENERATE
