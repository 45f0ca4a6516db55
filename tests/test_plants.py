"""The paper's arbor/shrub model (II.C, eq. (7)–(9), (8-1), (14)) and the species library."""

import math

import numpy as np
import pytest

from fractscape.project import parse_project
from fractscape.config.model import PAPER_RANGES
from fractscape.errors import ConfigError
from fractscape.vegetation import tree as plants
from fractscape.vegetation.species import library, resolved_species
from fractscape.vegetation.tree import (TARGET_DIMENSION, VariantParams, angle_offset_deg, branches_per_level,
                                        derive_variants, draw_variant, grow_variants, last_level)


def variant(**kw):
    base = dict(species="test", kind="arbor", variant=0, angle_class=0, seed=1, l0_m=3.0, r=0.7, lmin_m=0.5,
                theta0_deg=40.0, delta_deg=10.0, m0=2, beta=0.3, m_max=10, delta_theta_deg=0.0, leaf_size_m=0.3,
                tip_radius_m=0.01)
    base.update(kw)
    return VariantParams(**base)


def angle_between(a, b):
    cos = np.sum(a * b, axis=-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def test_eq7_branch_lengths_decay_by_r_and_stop_below_lmin():
    v = variant()
    # L_k = 3 · 0.7^k ≥ 0.5 for k ≤ 5 (0.504), not for k = 6 (0.353)
    assert last_level(3.0, 0.7, 0.5) == v.levels == 5
    g = grow_variants([v], max_symbols=10**6)[0]
    lengths = np.linalg.norm(g.seg_end - g.seg_start, axis=1)
    for k in range(v.levels + 1):
        assert np.allclose(lengths[g.depth == k + 1], 3.0 * 0.7 ** k)
    assert lengths.min() >= v.lmin_m


def test_eq9_branch_counts_per_level_round_half_up_and_cap():
    # M_k = 2 (1 + 0.3 k) = 2, 2.6, 3.2, 3.8, 4.4 → 2, 3, 3, 4, 4
    assert branches_per_level(2, 0.3, 10, 5) == [2, 3, 3, 4, 4]
    assert branches_per_level(3, 0.5, 4, 4) == [3, 4, 4, 4]          # M_k ≤ M_max
    assert branches_per_level(2, 0.25, 10, 3) == [2, 3, 3]             # 2.5 rounds up
    v = variant()
    g = grow_variants([v], max_symbols=10**6)[0]
    assert g.segments_per_level() == v.expected_segments() == [1, 2, 6, 18, 72, 288]


def test_eq8_branch_angles_are_theta0_plus_delta_xi():
    v = variant(delta_theta_deg=2.5)
    g = grow_variants([v], max_symbols=10**6)[0]
    # each child's direction against its parent's
    child = np.flatnonzero(g.depth > 1)
    heads = g.seg_end - g.seg_start
    parents = np.array([_parent_of(g, k) for k in child])
    angles = angle_between(heads[child], heads[parents])
    assert angles.min() >= 40 + 2.5 - 10 - 1e-9 and angles.max() <= 40 + 2.5 + 10 + 1e-9
    assert abs(angles.mean() - 42.5) < 1.0 and angles.std() > 4.0    # ξ uniform on [−1, 1]: sd 10/√3


def _parent_of(g, k):
    # the segment of depth d − 1 that ends where segment k starts
    candidates = np.flatnonzero((g.depth == g.depth[k] - 1) & np.all(np.isclose(g.seg_end, g.seg_start[k]), axis=1))
    return candidates[0]


def test_eq8_1_and_eq14_shift_the_base_angle():
    # (14): k (α − α₀) = 0.15 (20 − 10) = 1.5°; (8-1): k_eco (D − 1.3) = 6.5 (1.6 − 1.3) = 1.95°
    assert angle_offset_deg(20.0, 1.6, 10.0, k_slope=0.15, k_eco_deg=6.5) == pytest.approx(3.45)
    assert angle_offset_deg(10.0, 1.3, 10.0, k_slope=0.15, k_eco_deg=6.5) == pytest.approx(0.0)
    # rugged, flat-lying terrain (D below 1.3) and gentle slope close the angle
    assert angle_offset_deg(np.array([0.0, 30.0]), np.array([1.2, 1.8]), 10.0, k_slope=0.2,
                            k_eco_deg=8.0) == pytest.approx([-2.8, 8.0])


def test_trunks_follow_the_pipe_model():
    v = variant()
    g = grow_variants([v], max_symbols=10**6)[0]
    tips = v.expected_segments()[-1]
    assert g.radius[0] == pytest.approx(0.01 * math.sqrt(tips))
    assert np.all(np.diff([g.radius[g.depth == d].max() for d in range(1, v.levels + 2)]) < 0)


def test_library_holds_the_papers_database_within_its_ranges():
    lib = library()
    kinds = [s.kind for s in lib.values()]
    assert kinds.count("arbor") >= 5 and kinds.count("shrub") >= 3
    assert "lawn" in kinds and "groundcover" in kinds
    for s in lib.values():
        if s.kind not in ("arbor", "shrub"):
            continue
        column = 0 if s.kind == "arbor" else 1
        for key, ranges in PAPER_RANGES.items():
            lo, hi = ranges[column]
            assert lo <= getattr(s, key)[0] <= getattr(s, key)[1] <= hi, (s.name, key)
        assert s.bark_colour.startswith("#") and s.leaf_colour.startswith("#")
    assert any(s.drought_tolerant for s in lib.values() if s.kind == "shrub")


def test_library_defaults_grow_towards_the_papers_silhouette_dimensions():
    """III.B.2: arbors D = 1.3, shrubs D = 1.6, measured by box counting on the side view."""
    lib = library()
    variants = [draw_variant(s, variant=v, angle_class=0, delta_theta_deg=0.0, seed=100 + 7 * i + v)
                for i, s in enumerate(lib.values()) if s.kind in ("arbor", "shrub") for v in range(3)]
    grown = grow_variants(variants, max_symbols=10**7)
    for kind in ("arbor", "shrub"):
        dims = [g.silhouette["dimension"] for g in grown if g.params.kind == kind]
        assert abs(np.mean(dims) - TARGET_DIMENSION[kind]) < 0.05, (kind, dims)
        assert all(abs(d - TARGET_DIMENSION[kind]) < 0.15 for d in dims)
        assert all(g.silhouette["r_squared"] > 0.98 for g in grown)
    for g in grown:        # the crowns grow inside the species' projection (inside the paper's 5–15 / 1–3 m²)
        lo, hi = lib[g.params.species].canopy_m2
        assert lo <= g.canopy_area_m2 <= hi, (g.params.species, g.canopy_area_m2)


GEOMETRY = ("seg_start", "seg_end", "radius", "end_radius", "depth", "order", "leaf_pos", "leaf_dir", "leaf_up")


def some_variants():
    return [variant(seed=s, m0=2 + s % 2, theta0_deg=30.0 + 5 * s) for s in range(6)]


def assert_same_plants(a, b):
    for u, v in zip(a, b, strict=True):
        assert u.params == v.params
        for name in GEOMETRY:
            assert np.array_equal(getattr(u, name), getattr(v, name)), name
        assert (u.height_m, u.canopy_area_m2, u.canopy_radius_m, u.silhouette) == \
               (v.height_m, v.canopy_area_m2, v.canopy_radius_m, v.silhouette)


def test_measuring_every_variant_then_growing_a_few_gives_the_same_plants():
    grown = grow_variants(some_variants(), max_symbols=10**6)
    derived = derive_variants(some_variants(), max_symbols=10**6)
    measures = derived.measure()
    assert [m.canopy_radius_m for m in measures] == [g.canopy_radius_m for g in grown]
    kept = derived.grow([4, 1], measures=measures)
    assert_same_plants(kept, [grown[4], grown[1]])


def test_the_turtle_batches_do_not_change_the_plants(monkeypatch):
    whole = grow_variants(some_variants(), max_symbols=10**6)
    monkeypatch.setattr(plants, "TURTLE_BATCH_MODULES", 1)          # one plant a batch
    assert_same_plants(grow_variants(some_variants(), max_symbols=10**6), whole)


def test_each_grown_variant_owns_its_arrays():
    a, b = grow_variants(some_variants()[:2], max_symbols=10**6)
    for name in GEOMETRY:
        assert not np.shares_memory(getattr(a, name), getattr(b, name)), name


def test_silhouette_dimension_of_a_straight_stem_is_one():
    g = grow_variants([variant(m0=1, beta=0.0, theta0_deg=0.0, delta_deg=0.0)], max_symbols=1000)[0]
    assert g.silhouette["dimension"] == pytest.approx(1.0, abs=0.02)


def test_variant_draws_are_seeded_and_inside_the_species_ranges():
    s = library()["camphor"]
    a = draw_variant(s, variant=0, angle_class=0, delta_theta_deg=0.0, seed=5)
    assert a == draw_variant(s, variant=0, angle_class=0, delta_theta_deg=0.0, seed=5)
    assert a != draw_variant(s, variant=0, angle_class=0, delta_theta_deg=0.0, seed=6)
    for key in ("l0_m", "r", "lmin_m", "theta0_deg", "delta_deg", "beta"):
        lo, hi = getattr(s, key)
        assert lo <= getattr(a, key) <= hi


PROJECT = """
name: p
site: {width_m: 20, depth_m: 20, cell_size_m: 1}
vegetation:
  species:
"""


def test_projects_override_library_species_and_add_their_own():
    text = PROJECT + """    - {name: ginkgo, theta0_deg: [40, 45]}
    - name: olive
      kind: shrub
      drought_tolerant: true
      l0_m: [0.4, 0.5]
      r: [0.7, 0.7]
      lmin_m: [0.1, 0.1]
      theta0_deg: [50, 60]
      delta_deg: [5, 5]
      m0: [3, 3]
      beta: [0.2, 0.2]
      m_max: 8
      canopy_m2: [1, 2]
      ideal_slope_deg: 25
      tip_radius_m: 0.003
      leaf_size_m: 0.1
      bark_colour: "#776655"
      leaf_colour: "#778844"
"""
    species = resolved_species(parse_project(text).config.vegetation)
    ginkgo = species[0]
    assert ginkgo.theta0_deg == (40, 45) and ginkgo.l0_m == library()["ginkgo"].l0_m
    assert species[1].name == "olive" and species[1].kind == "shrub"


@pytest.mark.parametrize("entry, message", [
    ("- {name: baobab}", "p.yaml:6:7: vegetation.species[0]: 'baobab' is not in the species library"),
    ("- {name: baobab, kind: arbor}", "a new species needs drought_tolerant, l0_m, r"),
    ("- {name: ginkgo}\n    - {name: ginkgo}", "vegetation.species[1].name: 'ginkgo' is listed twice"),
    ("- {name: ginkgo, r: [0.7, 0.6]}", "vegetation.species[0].r: the range must be [low, high], got [0.7, 0.6]"),
    ("- {name: ginkgo, r: [0.7, 1.2]}", "vegetation.species[0].r[1]: expected a number > 0 and < 1, got 1.2"),
    ("- {name: ginkgo, leaf_colour: green}", "expected an sRGB colour '#rrggbb', got 'green'"),
])
def test_bad_species_entries_get_one_clear_line(entry, message):
    with pytest.raises(ConfigError) as err:
        parse_project(PROJECT + "    " + entry + "\n", file="p.yaml")
    assert message in str(err.value)


def test_whole_branch_counts_are_drawn_over_the_whole_range():
    from fractscape.vegetation.tree import draw_whole

    draws = [draw_whole((2, 4), (i + 0.5) / 300) for i in range(300)]
    assert {d: draws.count(d) for d in (2, 3, 4)} == {2: 100, 3: 100, 4: 100}
    assert draw_whole((2, 3), 0.99) == 3 and draw_whole((2.5, 2.5), 0.3) == 3 and draw_whole((3.5, 3.5), 0.3) == 4
    s = library()["camphor"]
    for seed in range(20):
        assert s.m0[0] <= draw_variant(s, variant=0, angle_class=0, delta_theta_deg=0.0, seed=seed).m0 <= s.m0[1]


def test_a_leafless_species_grows_without_leaf_cards():
    g = grow_variants([variant(leaf_size_m=0.0)], max_symbols=10**6)[0]
    assert len(g.leaf_pos) == 0 and len(g.seg_start) == sum(variant().expected_segments())
