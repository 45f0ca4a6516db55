# fractscape's "basic database" of zone parameter templates (paper Table 1, technical support layer).
# Each entry is a preset a zone of that function or population group starts from; a zone's own keys
# override them, and the limits of a function and a group intersect (the tighter bound wins).
# Every value names its source: "paper IV.A" is 000_*.txt section IV.A; "fractscape" marks a value the
# paper does not give (docs/design-layer.md says why each was chosen).
functions:
  leisure:
    doc: "Flat, open lawns for rest and play (paper IV.A.1)."
    slope_max_deg: {value: 8.0, source: "paper IV.A.1: slope < 8°"}
    relief_max_m: {value: 0.5, source: "paper IV.A.1: elevation difference < 0.5 m"}
    coverage_max: {value: 0.30, source: "paper IV.A.1 and II.C (eq. (10)): coverage < 30 %"}
    coverage: {value: 0.20, source: "fractscape: a target inside the paper's < 30 % limit"}
    n_max: {value: 120, source: "paper IV.A.1: 120 iterations"}
    elevation_coefficient: {value: 0.4, source: "paper IV.A.1: elevation coefficient 0.4"}
    allow_water: {value: false, source: "paper Table 1, element collaborative constraint: no water in leisure flats unless declared"}
  ecological:
    doc: "Planted ground for biodiversity (paper IV.A.1)."
    arbor_species: {value: [3, 5], source: "paper IV.A.1: 3–5 arbor species"}
    shrub_species: {value: [2, 3], source: "paper IV.A.1: 2–3 shrub species"}
    theta_range_deg: {value: [30.0, 60.0], source: "paper IV.A.1: branching angles 30°–60°"}
    coverage: {value: 0.45, source: "fractscape: planted ground, above the site-wide default 35 %"}
    flat_shrub_share: {value: 0.3, source: "fractscape: an understorey, so the 2–3 shrub species grow on flat ground too (III.B.2 gives flat ground to arbors only)"}
  social:
    doc: "A concentrated open space for gatherings (paper IV.A.1)."
    open_space_m2: {value: 200.0, source: "paper IV.A.1: concentrated open space > 200 m²"}
    relief_max_m: {value: 0.5, source: "paper IV.A.1: micro-undulation, elevation difference < 0.5 m"}
    slope_max_deg: {value: 8.0, source: "fractscape: the leisure flatness, so the open space is usable"}
    coverage: {value: 0.10, source: "fractscape: shade trees at the edge of the open space"}
groups:
  children:
    doc: "Children's activity areas: gentle slopes, playful plants (paper IV.A.2)."
    slope_min_deg: {value: 5.0, source: "paper IV.A.2: slope 5°–10°"}
    slope_max_deg: {value: 10.0, source: "paper IV.A.2: slope 5°–10°"}
    perturbation: {value: 0.3, source: "paper IV.A.2: perturbation factor 0.3 (δ at 30 % of its range)"}
  elderly:
    doc: "Elderly rest areas: flat ground under tall trees (paper IV.A.2)."
    slope_max_deg: {value: 5.0, source: "paper IV.A.2: slope < 5°"}
    growth_length: {value: 1.8, source: "paper IV.A.2: growth length parameter 1.8 (trunk length × 1.8)"}
  youth:
    doc: "Youth activity areas: dynamic water, sparse forest grassland (paper IV.A.2)."
    ripple_frequency_hz: {value: 0.8, source: "paper IV.A.2: ripple frequency 0.8 Hz"}
    dynamic_water: {value: true, source: "paper IV.A.2: dynamic waterscape"}
    coverage: {value: 0.40, source: "paper IV.A.2: sparse forest grassland, coverage 40 %"}
