"""What a first run compiles, and for how long: Numba's compile events of one `generate` on an
empty kernel cache, the longest first.

    python bench/compile_times.py configs/community_a.yaml --top 25

Run in a fresh process with its own empty NUMBA_CACHE_DIR and the compile-ahead helper off, so
every kernel compiles here. Nested helpers are timed inside their callers too (the sum is not the
run's compile time).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def events(project: Path, top: int) -> None:
    from numba.core import event

    from fractscape.cli import main

    starts, done = {}, []

    class Timer(event.Listener):
        def on_start(self, ev):
            starts[id(ev.data["dispatcher"]), str(ev.data["args"])] = time.perf_counter()

        def on_end(self, ev):
            d = ev.data
            began = starts.pop((id(d["dispatcher"]), str(d["args"])), time.perf_counter())
            done.append((time.perf_counter() - began, f"{d['dispatcher'].py_func.__module__}.{d['dispatcher'].py_func.__name__}"))

    event.register("numba:compile", Timer())
    with tempfile.TemporaryDirectory() as out:
        try:
            main(["generate", str(project), "-o", out, "--force", "-q"], standalone_mode=False)
        except SystemExit:
            pass
    for seconds, name in sorted(done, reverse=True)[:top]:
        print(f"| {name} | {seconds:.2f} s |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("project", type=Path)
    parser.add_argument("--top", type=int, default=25)
    args = parser.parse_args()
    if os.environ.get("FRACTSCAPE_BENCH_CHILD") != "1":       # always in a fresh process on an empty cache
        import subprocess

        env = dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp(prefix="fractscape-compile-"),
                   FRACTSCAPE_COMPILE_AHEAD="0", FRACTSCAPE_BENCH_CHILD="1")
        sys.exit(subprocess.run([sys.executable, __file__, *sys.argv[1:]], env=env).returncode)
    events(args.project, args.top)


if __name__ == "__main__":
    main()
