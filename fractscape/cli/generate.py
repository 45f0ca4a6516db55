"""``fractscape generate``: project file in, landscape files out."""

from __future__ import annotations

import sys
import time

import click

from ..project import load_project
from ..errors import UsageError
from .options import (check_terminated, echo_err, force_option, handle_errors, print_warnings, quiet_option,
                      set_option, strict_warnings_option, threads_option)

__all__ = ["generate_command", "failed_checks"]


class _ClickProgress:
    """Stage progress on stderr: a bar on a terminal, one line per step otherwise."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.bar = None

    def start(self, step: str, index: int, total: int) -> None:
        check_terminated()      # a SIGTERM swallowed by a finaliser stops the run here
        if self.quiet:
            return
        if self.tty:
            if self.bar is None:
                self.bar = click.progressbar(length=total, label=step, file=sys.stderr, show_pos=True)
                self.bar.__enter__()
            self.bar.label = f"{step:<22}"
            self.bar.render_progress()

    def done(self, step: str, seconds: float) -> None:
        check_terminated()
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.update(1)
        else:
            echo_err(f"  {step:<24} {seconds:8.3f} s")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


def _summary(result, seconds: float) -> str:
    m = result.report["metrics"]["terrain"]
    h, s = m["height_m"], m["slope_deg"]
    lines = [f"wrote {result.out_dir}/ in {seconds:.2f} s:"]
    report_bytes = (result.out_dir / "report.json").stat().st_size
    for name, size in [(r["path"], r["bytes"]) for r in result.outputs] + [("report.json", report_bytes)]:
        lines.append(f"  {name:<16}{size / 1024:9.1f} KiB")
    g = result.report["grid"]
    design = result.report["metrics"].get("design")
    if design is not None:
        constraints = [c for z in design["zones"] for c in z["checks"]] + design["site"]
        held = sum(c["passed"] for c in design["invariants"])
        use = design["utilisation"]["utilisation"]
        base = design.get("conventional", {}).get("utilisation")
        lines.append(f"  design: {sum(c['passed'] for c in constraints)} of {len(constraints)} constraints pass"
                     + (f" ({held} of {len(design['invariants'])} invariants hold)" if design["invariants"] else "")
                     + (f" · space utilisation {use:.1%}" if use is not None else "")
                     + (f" (conventional layout {base:.1%})" if base is not None else ""))
    lines.append(f"  terrain {g['rows']} × {g['columns']} cells (rows × columns) · elevation {h['min']:.2f}–{h['max']:.2f} m"
                 f" · slope p50 {s['p50']:.1f}°, p95 {s['p95']:.1f}°, max {s['max']:.1f}°"
                 f" · {100 * s['share_under_8']:.1f} % under 8°")
    return "\n".join(lines)


@click.command("generate")
@click.argument("project_file", type=click.Path(dir_okay=False))
@click.option("--output", "-o", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Output directory (created if needed).")
@set_option
@threads_option
@force_option
@quiet_option
@strict_warnings_option
@click.option("--strict", is_flag=True,
              help="Exit 3 if any design constraint (zone limits, accessibility, collaborative checks) fails; "
                   "the outputs are still written, and the report lists every check.")
@click.option("--max-memory", "max_memory", metavar="SIZE", default=None,
              help="Refuse the run if its estimated peak memory exceeds SIZE (e.g. 2G; default: the memory available).")
@click.option("--cache", "cache_dir", metavar="DIR", default=None, type=click.Path(file_okay=False),
              help="Reuse the stages an edit leaves unchanged from the stage cache in DIR, and store the "
                   "others there (outputs are byte-identical to a run without it). `default`: the user cache "
                   "folder (`fractscape cache path`).")
@click.option("--cache-size", "cache_size", metavar="SIZE", default="2G", show_default=True,
              help="With --cache: the folder's size bound; the least recently used entries go first.")
@handle_errors
def generate_command(project_file, out_dir, overrides, threads, force, quiet, warnings_as_errors, strict,
                     max_memory, cache_dir, cache_size) -> None:
    """Generate the landscape of PROJECT_FILE into the --output directory."""
    started = time.perf_counter()
    project = load_project(project_file, overrides)
    print_warnings(project.warnings, as_errors=warnings_as_errors)
    limit = None if max_memory is None else _size("--max-memory", max_memory)
    cache = None
    if cache_dir is not None:
        from ..stage_cache import DiskStageCache, default_cache_dir

        cache = DiskStageCache(default_cache_dir() if cache_dir == "default" else cache_dir,
                               _size("--cache-size", cache_size))
    from ..pipeline import generate  # imports Numba: only now that the input is valid

    progress = _ClickProgress(quiet)
    try:
        result = generate(project, out_dir, threads=threads, force=force, progress=progress, max_memory_bytes=limit,
                          cache=cache)
    finally:
        progress.close()
    for warning in result.warnings:
        echo_err(f"{project_file}: warning: {warning}")
    if not quiet:
        click.echo(_summary(result, time.perf_counter() - started))
    design = result.report["metrics"].get("design")
    if design is not None and not design["passed"]:
        for line in failed_checks(design):
            echo_err(f"{project_file}: {'error' if strict else 'warning'}: design constraint failed: {line}")
        if strict:
            sys.exit(3)


def _size(option: str, text: str) -> int:
    """Bytes of an option's size (512M, 4G), or a usage error naming the option."""
    from ..memory import parse_size

    try:
        return parse_size(text)
    except ValueError as exc:
        raise UsageError(f"{option}: {exc}") from None


def failed_checks(design: dict) -> list[str]:
    """One line per failed design constraint or broken invariant: where, what, target and measured value."""
    out = []
    for where, checks in ([(z["zone"], z["checks"]) for z in design["zones"]] + [("site", design["site"])]
                          + [("invariant broken (a fractscape bug)", design["invariants"])]):
        for c in checks:
            if not c["passed"]:
                measured = c["measured"]
                value = f"{measured:.3g}" if isinstance(measured, float) else str(measured)
                out.append(f"{where}: {c['constraint']} = {value} ({c['statistic']}), target {c['target']}")
    return out
