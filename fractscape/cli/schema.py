"""``fractscape schema``: the JSON Schemas that ship with the package."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["schema_command"]

_DATA = Path(__file__).resolve().parent.parent / "data"


@click.command("schema")
@click.option("--report", "which", flag_value="report", help="The report.json schema instead.")
@click.option("--project", "which", flag_value="project", default=True, help="The project-file schema (default).")
@click.option("--path", "show_path", is_flag=True, help="Print the schema file's path instead of its content.")
def schema_command(which, show_path) -> None:
    """Print the JSON Schema of project files (or of report.json).

    Editors check and complete project files with it, e.g. with
    yaml-language-server: put `# yaml-language-server: $schema=PATH` on the
    first line, PATH from `fractscape schema --path`.
    """
    path = _DATA / f"{which}.schema.json"
    click.echo(str(path) if show_path else path.read_text(encoding="utf-8"), nl=show_path)
