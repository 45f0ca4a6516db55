"""``fractscape bench``: time the kernels against baselines in the same run."""

from __future__ import annotations

import json
import sys

import click

from .options import echo_err, handle_errors, threads_option

__all__ = ["bench_command"]


@click.command("bench")
@threads_option
@click.option("--size", default="1920x1080", show_default=True, help="Grid as COLSxROWS.")
@click.option("--n-max", default=300, show_default=True, type=click.IntRange(min=1), help="N_max of the terrain.")
@click.option("--repeats", default=5, show_default=True, type=click.IntRange(min=1), help="Timed runs per case.")
@click.option("--quick", is_flag=True, help="Small baselines and one repeat: a smoke run that checks outputs.")
@click.option("--json", "json_file", type=click.Path(dir_okay=False), help="Write every figure to this file.")
@click.option("--scaling", is_flag=True, help="Also time the terrain at 0.25×, 1×, 4× and 16× the pixels.")
@click.option("--pipeline", "configs", multiple=True, type=click.Path(exists=True, dir_okay=False),
              help="Also time a whole `generate` of this project file (repeatable).")
@click.option("--cold", is_flag=True, help="With --pipeline: also time a first run with an empty kernel cache "
              "and the peak memory of a run of the last project file.")
@click.option("--threading-layer", "layer", type=click.Choice(["default", "omp", "tbb", "workqueue"]),
              default="default", show_default=True,
              help="Numba threading layer to run under (default: Numba's choice, tbb wherever libtbb is installed); "
                   "the bench states the layer it ran under.")
@handle_errors
def bench_command(threads, size, n_max, repeats, quick, json_file, scaling, configs, cold, layer) -> None:
    """Time the kernels at the paper's setting (1920×1080, N_max 300) with baselines and checks.

    Exit 1 if a check fails (outputs differ between 1 and N threads, or the kernel and the
    NumPy baseline disagree).
    """
    from .. import _jit
    from ..benchmark import run_bench
    from ..errors import UsageError

    try:
        cols, rows = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size expects COLSxROWS, got {size!r}") from None
    if layer != "default":
        import numba

        numba.config.THREADING_LAYER = layer       # read when the first parallel kernel starts its threads
    try:
        n = _jit.set_threads(threads)              # starts Numba's thread pool under that layer
    except ValueError as exc:                      # Numba: "No threading layer could be loaded"
        raise UsageError(f"--threading-layer {layer}: {str(exc).splitlines()[0]} "
                         f"({' '.join(str(exc).split()[-4:])})") from None
    result = run_bench(threads=n, size=(cols, rows), n_max=n_max, repeats=1 if quick else repeats,
                       quick=quick, progress=click.echo)
    if scaling:
        from ..benchmark import scaling as measure_scaling
        click.echo("scaling (time ∝ pixels^k):")
        result["scaling"] = measure_scaling(threads=n, size=(cols, rows), n_max=n_max, progress=click.echo)
        click.echo(f"  fitted exponent k = {result['scaling']['exponent']:.3f} (1 is linear)")
        from ..benchmark import lsystem_scaling
        click.echo("L-system scaling (time ∝ plants^k, time ∝ segments^k):")
        result["lsystem_scaling"] = lsystem_scaling(threads=n, repeats=1 if quick else 3, progress=click.echo)
        click.echo(f"  exponents: plants {result['lsystem_scaling']['plants']['exponent']:.3f}, "
                   f"segments {result['lsystem_scaling']['iterations']['exponent']:.3f} (1 is linear)")
        from ..benchmark import site_scaling
        click.echo("pipeline against site area (time ∝ area^k, every stage and file):")
        sizes = ((20, 15), (40, 30), (80, 60)) if quick else ((50, 40), (100, 80), (200, 160), (400, 320))
        result["site_scaling"] = site_scaling(threads=n, sizes=sizes, progress=click.echo)
        click.echo(f"  fitted exponent k = {result['site_scaling']['exponent']:.3f} (1 is linear)")
    if configs:
        from ..benchmark import pipeline_timings, startup
        result["pipeline"] = pipeline_timings(configs, threads=n, repeats=1 if quick else 3, progress=click.echo)
        click.echo("start-up (separate processes, warm cache):")
        result["startup"] = startup(configs[0], repeats=1 if quick else 3, progress=click.echo)
        if cold:
            from ..benchmark import cold_start, peak_memory
            click.echo("cold start and memory (separate processes):")
            result["cold_start"] = cold_start(configs[0], progress=click.echo)
            result["memory"] = peak_memory(configs[-1], progress=click.echo)
    m = result["machine"]
    click.echo(f"machine: {m['cpu']}, {m['cores']} cores, Numba {m['numba_threads']} threads, "
               f"layer {m['threading_layer']}; rows: {m['row_schedule']}")
    for name, ratio in result["ratios"].items():
        click.echo(f"  {name:<64} {ratio:8.2f}×")
    failed = [name for name, ok in result["checks"].items() if not ok]
    for name, ok in result["checks"].items():
        click.echo(f"  check: {name}: {'ok' if ok else 'FAILED'}")
    if json_file:
        with open(json_file, "w", encoding="utf-8") as fh:
            json.dump(result, fh, indent=2)
    if failed:
        echo_err(f"fractscape bench: {len(failed)} check(s) failed")
        sys.exit(1)
