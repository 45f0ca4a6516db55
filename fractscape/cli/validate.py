"""``fractscape validate``: check project files without generating."""

from __future__ import annotations

import sys

import click

from ..project import load_project
from ..errors import ConfigError
from .options import echo_err, handle_errors, print_warnings, set_option, strict_warnings_option

__all__ = ["validate_command"]


@click.command("validate")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@set_option
@strict_warnings_option
@handle_errors
def validate_command(files, overrides, warnings_as_errors) -> None:
    """Check project FILES; print every problem, one line each (exit code 2 if any)."""
    failed = False
    for file in files:
        try:
            project = load_project(file, overrides)
            print_warnings(project.warnings, as_errors=warnings_as_errors)
        except ConfigError as exc:
            for problem in exc.problems:
                echo_err(problem.format())
            failed = True
            continue
        site = project.config.site
        click.echo(f"{file}: ok ({site.width_m:g} × {site.depth_m:g} m, grid {site.rows} × "
                   f"{site.columns} cells (rows × columns) of {site.cell_size_m:g} m, {len(project.warnings)} warning(s))")
    sys.exit(2 if failed else 0)
