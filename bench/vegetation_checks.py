"""Reproduce the vegetation figures quoted in docs/vegetation.md.

    python bench/vegetation_checks.py            # everything (generates the three communities)
    python bench/vegetation_checks.py --quick    # the species table and the paper's extremes only

Prints, per library species: the grown variants' levels K, branches M_k, segments, height,
canopy projection against the species range and silhouette dimension against the paper's
target (arbors 1.3, shrubs 1.6); the tip count of the paper's extreme parameters; and each
community's vegetation metrics (plants, coverage both ways, Shannon H, variants, time).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fractscape.vegetation.species import library  # noqa: E402
from fractscape.vegetation.tree import (TARGET_DIMENSION, branches_per_level, draw_variant, grow_variants,  # noqa: E402
                                        last_level)

def species_table(variants: int = 6) -> None:
    lib = library()
    plants = [s for s in lib.values() if s.kind in ("arbor", "shrub")]
    variants = [draw_variant(s, variant=v, angle_class=0, delta_theta_deg=0.0, seed=1000 * i + v)
                for i, s in enumerate(plants) for v in range(variants)]
    grown = grow_variants(variants, max_symbols=50_000_000)
    print(f"| species | kind | K | segments | height m | canopy m² (range) | silhouette D (target) |")
    print("|---|---|---|---|---|---|---|")
    for s in plants:
        g = [x for x in grown if x.params.species == s.name]
        seg = [len(x.seg_start) for x in g]
        canopy = [x.canopy_area_m2 for x in g]
        dims = [x.silhouette["dimension"] for x in g]
        print(f"| {s.name} | {s.kind} | {sorted({x.params.levels for x in g})} | {min(seg)}–{max(seg)} | "
              f"{min(x.height_m for x in g):.1f}–{max(x.height_m for x in g):.1f} | "
              f"{min(canopy):.1f}–{max(canopy):.1f} ({s.canopy_m2[0]:g}–{s.canopy_m2[1]:g}) | "
              f"{np.mean(dims):.3f} ± {np.std(dims):.3f} ({TARGET_DIMENSION[s.kind]}) |")


def paper_extremes() -> None:
    for l0, r, lmin, m0, beta in ((4.0, 0.8, 0.1, 4, 0.3), (3.0, 0.7, 0.15, 3, 0.2), (2.0, 0.6, 0.2, 2, 0.1)):
        k = last_level(l0, r, lmin)
        m = branches_per_level(m0, beta, 12, k)
        tips = math.prod(m)
        print(f"L0={l0} r={r} Lmin={lmin} M0={m0} beta={beta}: K={k}, M_k={m}, twig tips {tips:,}")


def communities() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for name in ("community_a", "community_b", "community_c"):
            out = Path(tmp) / name
            subprocess.run([sys.executable, "-m", "fractscape", "generate", str(ROOT / "configs" / f"{name}.yaml"),
                            "-o", str(out), "-q"], check=True)
            r = json.loads((out / "report.json").read_text())
            v = r["metrics"]["vegetation"]
            d = v["diversity"]
            print(f"{name}: {v['plants']} plants, {len(v['variants'])} variants, coverage union "
                  f"{v['coverage']['union']:.3f} (target {v['coverage']['target']}), ΣS/S {v['coverage']['sum_eq10']:.3f}, "
                  f"H {d['nats']:.2f} nats = {d['bits']:.2f} bits, S = {d['richness']}, J = {d['evenness']:.2f}, "
                  f"arbor D {v['silhouette_dimension']['arbor']['mean']:.3f}, shrub D "
                  f"{v['silhouette_dimension'].get('shrub', {}).get('mean', float('nan')):.3f}, "
                  f"stage {r['timings_s']['vegetation']:.2f} s, glb "
                  f"{next(o['bytes'] for o in r['outputs'] if o['path'] == 'vegetation.glb') / 1e6:.1f} MB")


if __name__ == "__main__":
    quick = "--quick" in sys.argv[1:]
    species_table(2 if quick else 6)
    paper_extremes()
    if not quick:
        communities()
