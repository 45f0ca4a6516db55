"""`fractscape watch` latency: from an editor-style save of a project to the new preview.png.

    python bench/watch_latency.py configs/community_c.yaml

Copies the project into a temporary folder, starts `fractscape watch` on the copy, waits for its
first run, then saves edits as editors do (write a temporary file, rename it over the project)
and times each from the rename to the moment preview.png is replaced. Each edit is a new value
(nothing the stage cache has seen), then one returns to a value seen before. The edits are text
replacements given as OLD=>NEW with --edit (repeatable; defaults for community C below).
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_EDITS = [  # community C: a vegetation edit twice, a water edit twice, a zone edit, one seen before
    ("vegetation", "coverage: 0.4", "coverage: 0.35"), ("vegetation", "coverage: 0.35", "coverage: 0.38"),
    ("water", "depth_m: 1.2", "depth_m: 1.1"), ("water", "depth_m: 1.1", "depth_m: 1.15"),
    ("zone", "[[62, 42], [108, 42], [108, 98], [62, 98]]", "[[62, 42], [107, 42], [107, 98], [62, 98]]"),
    ("seen before", "[[62, 42], [107, 42], [107, 98], [62, 98]]", "[[62, 42], [108, 42], [108, 98], [62, 98]]"),
]


def stamp(path: Path):
    try:
        st = path.stat()
        return st.st_ino, st.st_mtime_ns
    except FileNotFoundError:
        return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("project", type=Path)
    parser.add_argument("--edit", action="append", default=None, metavar="OLD=>NEW")
    parser.add_argument("--settle", type=float, default=4.0, help="seconds to wait after each new preview")
    args = parser.parse_args()
    edits = DEFAULT_EDITS if args.edit is None else [("edit", *e.split("=>", 1)) for e in args.edit]
    with tempfile.TemporaryDirectory(prefix="fractscape-watch-") as tmp:
        project = Path(tmp) / args.project.name
        shutil.copyfile(args.project, project)
        preview = Path(tmp) / "out" / "preview.png"
        watch = subprocess.Popen([sys.executable, "-m", "fractscape", "watch", str(project), "-o", str(Path(tmp) / "out")],
                                 stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=tmp)
        try:
            deadline = time.time() + 600
            while stamp(preview) is None and time.time() < deadline:
                time.sleep(0.05)
            time.sleep(args.settle)
            for kind, old, new in edits:
                text = project.read_text()
                if old not in text:
                    sys.exit(f"{project.name}: no {old!r} to replace")
                before = stamp(preview)
                tmp_file = project.with_suffix(".tmp")
                tmp_file.write_text(text.replace(old, new, 1))
                t0 = time.perf_counter()
                os.replace(tmp_file, project)
                while stamp(preview) == before and time.perf_counter() - t0 < 120:
                    time.sleep(0.005)
                print(f"| {kind} | {old[:28]} → {new[:28]} | {time.perf_counter() - t0:.2f} s |", flush=True)
                time.sleep(args.settle)
        finally:
            watch.send_signal(signal.SIGINT)
            watch.wait(timeout=60)


if __name__ == "__main__":
    main()
