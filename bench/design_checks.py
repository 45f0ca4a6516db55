"""Reproduce the design-layer figures quoted in docs/design-layer.md.

    python bench/design_checks.py                 # the three communities, each with --strict
    python bench/design_checks.py --previews      # also copy their preview.png to docs/design_*.png
    python bench/design_checks.py --quick         # community B at 1 m cells (a smoke run)
    python bench/design_checks.py --timings 3     # median stage times of 3 warm runs per community

Prints, per community: the zones, how many design constraints pass, the space utilisation and
path coverage of the design and of the conventional layout (flat grading, lawn, tree rows),
the canopy coverage, Shannon H (bits), the shaping rounds and the run time; then one row per
zone with its function, group, utilisation and the measured value of each constraint.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(config: Path, out: Path, extra: list[str]) -> tuple[dict, float, int]:
    t0 = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "fractscape", "generate", str(config), "-o", str(out), "-q",
                             "--strict", *extra], capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if result.returncode not in (0, 3):
        sys.exit(f"{config.name}: exit {result.returncode}\n{result.stderr}")
    return json.loads((out / "report.json").read_text()), seconds, result.returncode


def short(value) -> str:
    if isinstance(value, float):
        return f"{value:.3g}"
    if isinstance(value, list):
        return "[" + ", ".join(short(v) for v in value) + "]"
    return str(value)


STAGE_COLUMNS = ("terrain", "zones", "water", "paths", "materials", "vegetation", "design checks")


def stage_timings(names: list[str], repeats: int) -> None:
    """Median seconds per stage and per group of files over ``repeats`` warm in-process runs."""
    import statistics

    sys.path.insert(0, str(ROOT))
    from fractscape.project import load_project
    from fractscape.pipeline import generate

    print("| community | grid | " + " | ".join(STAGE_COLUMNS) + " | preview.png | glb files | other files | total |")
    print("|---|---|" + "---|" * (len(STAGE_COLUMNS) + 4))
    for name in names:
        project = load_project(ROOT / "configs" / f"{name}.yaml")
        runs = []
        with tempfile.TemporaryDirectory() as tmp:
            generate(project, Path(tmp) / "warm")                 # compile and import outside the measurement
            for i in range(repeats):
                runs.append(generate(project, Path(tmp) / f"r{i}").report["timings_s"])
        def median(key_filter):
            return statistics.median(sum(v for k, v in r.items() if key_filter(k)) for r in runs)
        cells = [f"{median(lambda k, s=s: k == s):.2f}" for s in STAGE_COLUMNS]
        preview = median(lambda k: k == "write preview.png")
        glb = median(lambda k: k.startswith("write ") and k.endswith(".glb"))
        other = median(lambda k: k.startswith("write ") and not k.endswith(".glb") and k != "write preview.png")
        site = project.config.site
        print(f"| {name[-1].upper()} | {site.rows} × {site.columns} | " + " | ".join(cells)
              + f" | {preview:.2f} | {glb:.2f} | {other:.2f} | {median(lambda k: k == 'total'):.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="community B at 1 m cells only")
    parser.add_argument("--previews", action="store_true", help="copy the previews into docs/")
    parser.add_argument("--timings", type=int, metavar="N", help="median stage times of N warm runs instead")
    args = parser.parse_args()
    if args.timings:
        stage_timings(["community_b"] if args.quick else ["community_a", "community_b", "community_c"], args.timings)
        return
    names = ["community_b"] if args.quick else ["community_a", "community_b", "community_c"]
    extra = ["--set", "site.cell_size_m=1.0"] if args.quick else []
    rows, zone_rows = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            report, seconds, code = run(ROOT / "configs" / f"{name}.yaml", Path(tmp) / name, extra)
            d = report["metrics"]["design"]
            constraints = [c for z in d["zones"] for c in z["checks"]] + d["site"]
            held = sum(c["passed"] for c in d["invariants"])
            base = d.get("conventional", {})
            rows.append(f"| {name[-1].upper()} | {len(d['zones'])} | {sum(c['passed'] for c in constraints)}/"
                        f"{len(constraints)} {'(exit 3)' if code else ''}| {held}/{len(d['invariants'])} | "
                        f"{d['utilisation']['utilisation']:.1%} | "
                        f"{base.get('utilisation', float('nan')):.1%} | {d['utilisation']['path_coverage']:.1%} | "
                        f"{base.get('path_coverage', float('nan')):.1%} | {d['coverage']:.3f} | "
                        f"{base.get('coverage', float('nan')):.3f} | {d['diversity']['bits']:.2f} | "
                        f"{base.get('diversity', {}).get('bits', float('nan')):.2f} | "
                        f"{report['metrics']['zones']['shaping']['rounds']} | {seconds:.1f} |")
            for z, use in zip(d["zones"], d["utilisation"]["zones"]):
                checks = "; ".join(f"{c['constraint']} {short(c['measured'])}{'' if c['passed'] else ' FAIL'}"
                                   for c in z["checks"])
                zone_rows.append(f"| {name[-1].upper()} | {z['zone']} | {z['function']} | {z['group'] or ''} | "
                                 f"{use['utilisation']:.1%} | {checks} |")
            if args.previews:
                shutil.copy(Path(tmp) / name / "preview.png", ROOT / "docs" / f"design_{name}.png")
    print("| community | zones | constraints pass | invariants hold | utilisation | conventional | path coverage "
          "| conventional | canopy cover | conventional | Shannon bits | conventional (0 by construction) "
          "| shaping rounds | run s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("| community | zone | function | group | utilisation | constraints (measured) |")
    print("|---|---|---|---|---|---|")
    print("\n".join(zone_rows))


if __name__ == "__main__":
    main()
