"""The shipped schema and the config reference are generated from the model."""

from fractscape.config.export import (REFERENCE_FILE, SCHEMA_FILE, config_reference_markdown,
                                      schema_text)

REGENERATE = "regenerate with: python -m fractscape.config.export"


def test_shipped_project_schema_is_up_to_date():
    assert SCHEMA_FILE.read_text(encoding="utf-8") == schema_text(), REGENERATE


def test_config_reference_in_docs_is_up_to_date():
    assert REFERENCE_FILE.read_text(encoding="utf-8") == config_reference_markdown(), REGENERATE
