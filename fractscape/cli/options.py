"""Options shared by several commands, defined once, and the error edge."""

from __future__ import annotations

import functools
import sys

import click

from ..errors import ConfigError, FractscapeError

threads_option = click.option(
    "--threads", "-j", type=click.IntRange(min=1), default=None, metavar="N",
    help="Threads for parallel kernels (default: all cores). Results are identical for any N.")
quiet_option = click.option("--quiet", "-q", is_flag=True, help="No progress; errors and warnings only.")
force_option = click.option("--force", "-f", is_flag=True, help="Overwrite existing output files.")
set_option = click.option(
    "--set", "overrides", multiple=True, metavar="KEY=VALUE",
    help="Override a project value before validation, e.g. --set terrain.n_max=250 (repeatable).")


def echo_err(message: str) -> None:
    click.echo(message, err=True)


def print_warnings(warnings) -> None:
    for warning in warnings:
        echo_err(warning.format(severity="warning"))


def handle_errors(func):
    """Turn fractscape errors into one line per problem and their exit code."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except ConfigError as exc:
            for problem in exc.problems:
                echo_err(problem.format())
            sys.exit(exc.exit_code)
        except FractscapeError as exc:
            echo_err(f"fractscape: {exc}")
            sys.exit(exc.exit_code)
        except KeyboardInterrupt:
            echo_err("fractscape: interrupted; no output was changed")
            sys.exit(130)

    return wrapper
