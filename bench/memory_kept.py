"""What the stages keep for the writers: every NumPy array the run's Context holds when the first
writer starts, by owner (its grids, its objects, its derived values), largest first.

    python bench/memory_kept.py configs/community_c.yaml [--set site.cell_size_m=0.25 ...] [--top 25]

Arrays of the same role in a list (each plant variant's segments, each route's cells) are summed
under one name with their count; a view counts once, with its base. Python objects (lists of
species, the report's metrics) are not counted: bench/memory_stages.py gives the whole kept memory
as tracemalloc sees it ("at its start" of the first writer), and the difference is theirs.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fractscape.outputs as outputs_registry  # noqa: E402
import fractscape.pipeline as pipeline  # noqa: E402
from fractscape.project import load_project  # noqa: E402

MAX_DEPTH = 8


def arrays_in(value, name: str, seen: set, found: list, depth: int = 0) -> None:
    """Append (bytes, name, dtype, shape) of every array reachable from ``value`` not yet ``seen``."""
    if id(value) in seen or depth > MAX_DEPTH:
        return
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        base = value.base
        if isinstance(base, np.ndarray):
            if id(base) in seen:
                return
            seen.add(id(base))
            value = base
        found.append((value.nbytes, name, value.dtype, value.shape))
        return
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, (list, tuple)):
        items = enumerate(value)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        items = ((f.name, getattr(value, f.name)) for f in dataclasses.fields(value))
    elif hasattr(value, "__dict__") and not isinstance(value, type):
        items = vars(value).items()
    else:
        return
    for key, item in items:
        arrays_in(item, f"{name}.{key}", seen, found, depth + 1)


def kept_table(ctx, top: int) -> list[str]:
    cells = ctx.grid.shape[0] * ctx.grid.shape[1]
    found, seen = [], set()
    for owner, value in (("grids", ctx.grids), ("objects", ctx.objects), ("derived", ctx._derived)):
        arrays_in(value, owner, seen, found)
    by_role: dict[str, list] = {}
    for nbytes, name, dtype, shape in found:
        role = re.sub(r"\.\d+(?=\.|$)", "[]", name)
        entry = by_role.setdefault(role, [0, 0, dtype, shape])
        entry[0] += nbytes
        entry[1] += 1
    lines = ["| kept | arrays | dtype, shape (one of them) | MiB | B a cell |", "|---|---|---|---|---|"]
    ranked = sorted(by_role.items(), key=lambda item: -item[1][0])
    for role, (nbytes, count, dtype, shape) in ranked[:top]:
        lines.append(f"| {role} | {count} | {dtype} {shape} | {nbytes / 2**20:.2f} | {nbytes / cells:.1f} |")
    rest = sum(entry[0] for _, entry in ranked[top:])
    total = sum(entry[0] for _, entry in ranked)
    if rest:
        lines.append(f"| {len(ranked) - top} more | | | {rest / 2**20:.2f} | {rest / cells:.1f} |")
    lines.append(f"| **all arrays** ({ctx.grid.shape[0]} × {ctx.grid.shape[1]} cells) | {len(found)} | | "
                 f"{total / 2**20:.2f} | {total / cells:.1f} |")
    return lines


def main(path: str, overrides=(), top: int = 25) -> None:
    project = load_project(path, overrides)
    first = outputs_registry.OUTPUTS[0]
    lines = []

    def spy(ctx, out_path):
        lines.extend(kept_table(ctx, top))
        return first.write(ctx, out_path)

    outputs_registry.OUTPUTS = (dataclasses.replace(first, write=spy),) + outputs_registry.OUTPUTS[1:]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            pipeline.generate(project, Path(tmp) / "o")
    finally:
        outputs_registry.OUTPUTS = (first,) + outputs_registry.OUTPUTS[1:]
    print("\n".join(lines))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("project", nargs="?", default=str(ROOT / "configs" / "community_c.yaml"))
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a project override, as generate's --set")
    parser.add_argument("--top", type=int, default=25, help="rows before the rest is summed (default 25)")
    args = parser.parse_args()
    main(args.project, args.overrides, args.top)
