"""Which functions hold a step's memory peak: tracemalloc's peak inside every call of one stage or writer.

    python bench/memory_functions.py configs/community_c.yaml "design checks" [--top 25] [--set KEY=VALUE]

One warm run first, then a traced run in which the named step (a stage's or an output file's name, as
``bench/memory_stages.py`` lists them) runs under a profile hook. For each function called within the
step, the largest peak above the memory at its call (MiB: what the call and its callees needed at
once) and the calls made. Slow (a hook on every call): it is for finding where a peak comes from, not
for timing.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import fractscape.outputs as outputs_registry  # noqa: E402
import fractscape.pipeline as pipeline  # noqa: E402
from fractscape.project import load_project  # noqa: E402


def profiled(step, table: dict):
    """``step`` run under a hook that records, per function, its largest peak above its start."""
    def run(*args):
        stack = []                     # [start, running peak, key] per open call

        def hook(frame, event, arg):
            if event in ("call", "c_call"):
                current, peak = tracemalloc.get_traced_memory()
                if stack:
                    stack[-1][1] = max(stack[-1][1], peak)
                tracemalloc.reset_peak()
                code = frame.f_code
                key = (f"{arg.__module__ or ''}.{arg.__qualname__}" if event == "c_call"
                       else f"{Path(code.co_filename).name}:{code.co_firstlineno} {code.co_qualname}")
                stack.append([current, current, key])
            elif event in ("return", "c_return", "c_exception") and stack:
                start, running, key = stack.pop()
                peak = max(running, tracemalloc.get_traced_memory()[1])
                worst, calls = table.get(key, (0, 0))
                table[key] = (max(worst, peak - start), calls + 1)
                if stack:
                    stack[-1][1] = max(stack[-1][1], peak)
                tracemalloc.reset_peak()

        sys.setprofile(hook)
        try:
            return step(*args)
        finally:
            sys.setprofile(None)
    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("project")
    parser.add_argument("step")
    parser.add_argument("--top", type=int, default=25)
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="a project override, as generate's --set")
    args = parser.parse_args()
    project = load_project(args.project, args.overrides)
    with tempfile.TemporaryDirectory() as tmp:
        pipeline.generate(project, Path(tmp) / "o")
    table: dict = {}
    stages = {s.name: s for s in pipeline.STAGES}
    outputs = outputs_registry.OUTPUTS
    if args.step in stages:
        stage = stages[args.step]
        original = stage.run
        stage.run = profiled(original, table)
    elif any(o.name == args.step for o in outputs):
        outputs_registry.OUTPUTS = tuple(dataclasses.replace(o, write=profiled(o.write, table)) if o.name == args.step else o
                                 for o in outputs)
    else:
        parser.error(f"no stage or output named {args.step!r}: {[*stages, *(o.name for o in outputs)]}")
    tracemalloc.start()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            pipeline.generate(project, Path(tmp) / "o")
    finally:
        tracemalloc.stop()
        outputs_registry.OUTPUTS = outputs
        if args.step in stages:
            stages[args.step].run = original
    print(f"| function (within {args.step}) | largest peak above its call (MiB) | calls |")
    print("|---|---|---|")
    for key, (worst, calls) in sorted(table.items(), key=lambda kv: -kv[1][0])[:args.top]:
        print(f"| {key} | {worst / 2**20:.1f} | {calls} |")


if __name__ == "__main__":
    main()
