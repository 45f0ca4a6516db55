"""The ``fractscape`` command line. Each command lives in its own module and
does only this: resolve paths, load the project, call one library function,
print. Numba is imported only by commands that generate."""

from __future__ import annotations

import click

from .._version import __version__
from .bench import bench_command
from .check import check_command
from .generate import generate_command
from .init import init_command
from .schema import schema_command
from .templates import templates_command
from .validate import validate_command


def _show_versions(ctx, _param, value):
    if not value or ctx.resilient_parsing:
        return
    from .._versions import show_versions

    click.echo(show_versions())
    ctx.exit()


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="fractscape")
@click.option("--show-versions", is_flag=True, expose_value=False, is_eager=True, callback=_show_versions,
              help="Print the versions of Python and every library that shapes the outputs.")
def main() -> None:
    """fractscape: fractal landscapes for residential landscape design.

    A project file (YAML) describes a site; `fractscape generate` turns it into
    heightmaps (EXR), previews (PNG) and a report (JSON).
    """


main.add_command(generate_command)
main.add_command(validate_command)
main.add_command(init_command)
main.add_command(schema_command)
main.add_command(check_command)
main.add_command(bench_command)
main.add_command(templates_command)
