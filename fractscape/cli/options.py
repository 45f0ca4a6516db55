"""Options shared by several commands, defined once, and the error edge."""

from __future__ import annotations

import functools
import os
import signal
import sys

import click

from ..errors import ConfigError, FractscapeError

__all__ = ["threads_option", "quiet_option", "force_option", "strict_warnings_option", "set_option", "echo_err",
           "print_warnings", "check_terminated", "handle_errors"]

threads_option = click.option(
    "--threads", "-j", type=click.IntRange(min=1), default=None, metavar="N",
    help="Threads for parallel kernels (default: all cores). Results are identical for any N.")
quiet_option = click.option("--quiet", "-q", is_flag=True, help="No progress; errors and warnings only.")
force_option = click.option("--force", "-f", is_flag=True, help="Overwrite existing output files.")
strict_warnings_option = click.option(
    "--warnings-as-errors", "warnings_as_errors", is_flag=True,
    help="Treat values outside their recommended range as errors (exit 2).")
set_option = click.option(
    "--set", "overrides", multiple=True, metavar="KEY=VALUE",
    help="Override a project value before validation, e.g. --set terrain.n_max=250 (repeatable).")


def echo_err(message: str) -> None:
    click.echo(message, err=True)


def print_warnings(warnings, *, as_errors: bool = False) -> None:
    """Print config warnings; with ``as_errors`` print them as errors and raise ConfigError (exit 2)."""
    if as_errors and warnings:
        raise ConfigError(list(warnings))
    for warning in warnings:
        echo_err(warning.format(severity="warning"))


class _Terminated(KeyboardInterrupt):
    """SIGTERM, turned into an exception so that staged outputs are cleaned up."""


_termination = {"requested": False}


def _on_sigterm(signum, frame):
    # The exception can land inside a finaliser (e.g. llvmlite's __del__ while Numba
    # compiles), where Python ignores it; the flag makes check_terminated() raise it
    # again at the next step boundary, and always before outputs are committed.
    _termination["requested"] = True
    raise _Terminated()


def check_terminated() -> None:
    """Raise _Terminated if SIGTERM arrived (even if its first exception was swallowed)."""
    if _termination["requested"]:
        raise _Terminated()


def handle_errors(func):
    """The error edge of a command.

    fractscape errors become one line per problem and their exit code (2 for bad
    input). Ctrl-C and SIGTERM unwind normally, so no half-written output stays,
    and exit 130 / 143. Anything else is a bug: one line that says so, exit 1,
    and the traceback when FRACTSCAPE_DEBUG=1.
    """

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        previous = None
        _termination["requested"] = False
        try:
            previous = signal.signal(signal.SIGTERM, _on_sigterm)
        except ValueError:  # not the main thread (e.g. embedded); leave signals alone
            pass
        try:
            return func(*args, **kwargs)
        except ConfigError as exc:
            for problem in exc.problems:
                echo_err(problem.format())
            sys.exit(exc.exit_code)
        except FractscapeError as exc:
            echo_err(f"fractscape: {exc}")
            sys.exit(exc.exit_code)
        except _Terminated:
            echo_err("fractscape: terminated; no output was changed")
            sys.exit(143)
        except KeyboardInterrupt:
            echo_err("fractscape: interrupted; no output was changed")
            sys.exit(130)
        except Exception as exc:
            if os.environ.get("FRACTSCAPE_DEBUG"):
                raise
            echo_err(f"fractscape: internal error: {type(exc).__name__}: {exc} (no output was changed; "
                     "please report it, with the traceback from FRACTSCAPE_DEBUG=1)")
            sys.exit(1)
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)

    return wrapper
