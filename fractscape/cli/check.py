"""``fractscape check``: regenerate a saved report's project and compare."""

from __future__ import annotations

import sys

import click

from .options import handle_errors, threads_option

__all__ = ["check_command"]


@click.command("check")
@click.argument("report", type=click.Path(exists=True, dir_okay=False))
@threads_option
@handle_errors
def check_command(report, threads) -> None:
    """Regenerate the project recorded in REPORT (a report.json) and compare.

    Exit 0 when outputs and metrics match (bytes and exact numbers in the same
    environment; decoded grids and metrics within tolerances in another), 1 with
    a list of differences otherwise.
    """
    from ..check import check_report

    result = check_report(report, threads=threads)
    for note in result.notes:
        click.echo(f"note: {note}")
    for difference in result.differences:
        click.echo(f"differs: {difference}")
    if result.ok:
        click.echo(f"{report}: same outputs and metrics"
                   + (" (byte for byte)" if result.same_environment else " (within tolerances)"))
    sys.exit(0 if result.ok else 1)
