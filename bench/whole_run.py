"""Warm `generate` process wall time, this checkout against a baseline revision, side by side.

    python bench/whole_run.py --baseline d95286a --repeats 5 --json out.json

Issue 19's criterion: each community's warm `fractscape generate` (every output written, the
process's wall time from start to exit) at least 6× faster than the baseline, measured on the same
machine, under the same threading layer, in the same run. The baseline is checked out with
``git worktree`` (kept under ``--worktree``, default ``/tmp/fractscape-baseline-REV``) and run from
it with ``PYTHONPATH`` (its own configs, its own kernel cache folder: the cache key holds the
kernel sources' hash); the dependencies are this environment's. Each side is run once to fill its
kernel cache, then the two alternate, ``--repeats`` times each, so that a busy moment of the
shared machine falls on both. Reported per community: each side's median process wall time, the
ratio, and each side's median stage times (from report.json's ``timings_s``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COMMUNITIES = ("a", "b", "c")


def worktree(rev: str, where: Path) -> Path:
    """A checkout of ``rev`` at ``where`` (made with ``git worktree add`` unless it is there)."""
    if not (where / "fractscape" / "__init__.py").is_file():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--force", str(where), rev],
                       check=True, capture_output=True)
    return where


def run(checkout: Path, config: Path, out: Path, layer: str | None) -> tuple[float, dict]:
    """(process wall seconds, report timings) of one `generate` from ``checkout``."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    if layer:
        env["NUMBA_THREADING_LAYER"] = layer
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fractscape", "generate", str(config), "-o", str(out), "--force", "-q"],
                   check=True, capture_output=True, env=env, cwd=str(checkout), timeout=1200)
    wall = time.perf_counter() - t0
    report = json.loads((out / "report.json").read_text())
    return wall, report["timings_s"]


def stage_medians(samples: list[dict]) -> dict:
    keys = [k for k in samples[0] if not k.startswith("write ripple")]
    out = {k: statistics.median(s.get(k, 0.0) for s in samples) for k in keys}
    out["write ripple frames"] = statistics.median(sum(v for k, v in s.items() if k.startswith("write ripple"))
                                                   for s in samples)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default="d95286a", help="the revision to compare with")
    parser.add_argument("--worktree", type=Path, default=None, help="where the baseline is checked out")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--communities", default="abc")
    parser.add_argument("--layer", choices=("omp", "tbb", "workqueue"), default=None,
                        help="NUMBA_THREADING_LAYER for both sides (default: Numba's choice)")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    base = worktree(args.baseline, args.worktree or Path(tempfile.gettempdir()) / f"fractscape-baseline-{args.baseline}")
    results = {"baseline": args.baseline, "layer": args.layer or "numba's choice", "repeats": args.repeats,
               "communities": {}}
    with tempfile.TemporaryDirectory(prefix="fractscape-whole-run-") as tmp:
        for c in args.communities:
            sides = {"baseline": (base, base / "configs" / f"community_{c}.yaml"),
                     "current": (ROOT, ROOT / "configs" / f"community_{c}.yaml")}
            walls = {k: [] for k in sides}
            stages = {k: [] for k in sides}
            for name, (checkout, config) in sides.items():
                run(checkout, config, Path(tmp) / name, args.layer)        # fills its kernel cache
            for _ in range(args.repeats):
                for name, (checkout, config) in sides.items():
                    wall, timings = run(checkout, config, Path(tmp) / name, args.layer)
                    walls[name].append(wall)
                    stages[name].append(timings)
            entry = {name: {"wall_s": walls[name], "median_wall_s": statistics.median(walls[name]),
                            "stages_median_s": stage_medians(stages[name])} for name in sides}
            entry["ratio"] = entry["baseline"]["median_wall_s"] / entry["current"]["median_wall_s"]
            results["communities"][c] = entry
            print(f"community {c.upper()}: baseline {entry['baseline']['median_wall_s']:.2f} s, "
                  f"current {entry['current']['median_wall_s']:.2f} s, {entry['ratio']:.2f}× "
                  f"(medians of {args.repeats}, process wall time)", flush=True)
            names = list(dict.fromkeys(list(entry["baseline"]["stages_median_s"]) +
                                       list(entry["current"]["stages_median_s"])))
            for k in names:
                b = entry["baseline"]["stages_median_s"].get(k)
                n = entry["current"]["stages_median_s"].get(k)
                if max(b or 0.0, n or 0.0) >= 0.02:
                    print(f"    {k:<28} {'' if b is None else f'{b:6.2f} s':>9} → {'' if n is None else f'{n:6.2f} s':>9}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
