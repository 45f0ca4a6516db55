"""Where a `generate` process spends its start-up, and what the YAML parsers and the per-step
garbage collection cost.

    python bench/startup_parts.py --repeats 7

Part 1, in fresh processes (median of ``--repeats``): the interpreter, ``import fractscape.cli``,
``load_project`` of community A and ``import fractscape.pipeline``, beside
``python -c "import numpy, numba"``. Run it before and after ``python -m compileall fractscape``
to see what compiling sources costs a checkout run with PYTHONDONTWRITEBYTECODE.
Part 2, in this process: ``parse_document`` of the project, species library and templates with
libyaml and with the pure-Python loader (median of 7).
Part 3: the time of every ``gc.collect`` in a warm `generate` of community C.
docs/performance-history.md quotes it.
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CHILD = r'''
import time, json; T = [("interpreter", time.time())]
import fractscape.cli; T.append(("import fractscape.cli", time.time()))
from fractscape.project import load_project
load_project("configs/community_a.yaml"); T.append(("load_project", time.time()))
import fractscape.pipeline; T.append(("import fractscape.pipeline", time.time()))
print(json.dumps(T))
'''


def process_parts(repeats: int) -> None:
    rows = []
    for _ in range(repeats):
        t0 = time.time()
        out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, cwd=ROOT, check=True)
        row, before = {}, t0
        for name, t in json.loads(out.stdout):
            row[name], before = t - before, t
        t1 = time.time()
        subprocess.run([sys.executable, "-c", "import numpy, numba"], check=True)
        row["python -c 'import numpy, numba'"] = time.time() - t1
        rows.append(row)
    for name in rows[0]:
        print(f"  {name:<36} {1e3 * statistics.median(r[name] for r in rows):7.1f} ms")


def yaml_parsers() -> None:
    from fractscape.config import yaml_loader

    fast = yaml_loader._FastLoader
    for path in ("configs/community_a.yaml", "fractscape/data/species.yaml", "fractscape/data/templates.yaml"):
        raw = (ROOT / path).read_bytes()
        times = {}
        for label, loader in (("libyaml", fast), ("pure Python", None)):
            yaml_loader._FastLoader = loader
            samples = []
            for _ in range(7):
                t0 = time.perf_counter()
                yaml_loader.parse_document(raw, path)
                samples.append(time.perf_counter() - t0)
            times[label] = statistics.median(samples)
        yaml_loader._FastLoader = fast
        print(f"  {path:<34} libyaml {1e3 * times['libyaml']:5.1f} ms, pure Python {1e3 * times['pure Python']:5.1f} ms")


def collection_cost(name: str = "community_c", overrides=()) -> None:
    from fractscape.project import load_project
    from fractscape.pipeline import generate

    project = load_project(ROOT / "configs" / f"{name}.yaml", list(overrides))
    spent, collect = [], gc.collect

    def timed(*args):
        t0 = time.perf_counter()
        result = collect(*args)
        spent.append(time.perf_counter() - t0)
        return result

    with tempfile.TemporaryDirectory() as tmp:
        generate(project, Path(tmp) / "warm")
        gc.collect = timed
        try:
            generate(project, Path(tmp) / "o")
        finally:
            gc.collect = collect
    print(f"  {name}{' ' + ' '.join(overrides) if overrides else ''}: {len(spent)} collections, {1e3 * sum(spent):.1f} ms in all, "
          f"the longest {1e3 * max(spent):.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--quick", action="store_true",
                        help="one repeat, and the collections of community A at 1 m cells: a smoke run")
    args = parser.parse_args()
    print("start-up parts (fresh processes, medians):")
    process_parts(1 if args.quick else args.repeats)
    print("YAML parse_document (medians of 7):")
    yaml_parsers()
    print("gc.collect in generate:")
    if args.quick:
        collection_cost("community_a", ["site.cell_size_m=1.0"])
    else:
        collection_cost()


if __name__ == "__main__":
    main()
