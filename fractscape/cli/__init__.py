"""The ``fractscape`` command line. Each command lives in its own module and
does only this: resolve paths, load the project, call one library function,
print. Numba is imported only by commands that generate."""

from __future__ import annotations

import os
import sys

import click

from .._version import __version__
from .bench import bench_command
from .cache import cache_command
from .check import check_command
from .generate import generate_command
from .init import init_command
from .schema import schema_command
from .presets import presets_command, templates_command
from .validate import validate_command
from .watch import watch_command

__all__ = ["main", "entry", "bench", "check", "generate", "init", "options", "presets", "schema", "validate"]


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
main.add_command(cache_command)
main.add_command(watch_command)
main.add_command(presets_command)
main.add_command(templates_command)


def entry() -> None:
    """The console script (and ``python -m fractscape``): run :func:`main`, then leave the process
    without the interpreter's teardown.

    After a ``generate`` every output is written, closed and committed, and what is left is
    freeing modules: Numba's and llvmlite's compiled libraries, the thread pool, SciPy's
    extension modules. That teardown took 0.5–0.6 s of wall time per process (docs/performance-history.md),
    paid by every run of a batch. So the exit status is taken from click, the standard streams are
    flushed, ``atexit`` handlers are run, and ``os._exit`` ends the process. Under coverage or a
    tracer (which write their data in their own teardown) the normal exit is kept. Tests call
    :func:`main` in process and never reach this.
    """
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code
    if isinstance(code, str):
        print(code, file=sys.stderr)
        code = 1
    code = 0 if code is None else int(code)
    if "coverage" in sys.modules or sys.gettrace() is not None:
        sys.exit(code)
    import atexit

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            pass                        # the reader left (`| head`): not an error of ours
        except (OSError, ValueError):
            code = code or 120          # what CPython's own exit returns when the final flush fails
    os._exit(code)
