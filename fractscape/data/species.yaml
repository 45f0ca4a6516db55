# The species library: the paper's "basic database" (Table 1), used when a project names a
# species without giving its parameters. Ranges are [low, high]; every grown variant draws
# its value from them. Arbor ranges lie inside the paper's (II.C: L0 2–4 m, r 0.6–0.8,
# L_min 0.1–0.2 m, θ0 30–60°, δ 5–15°, M0 2–4, β 0.1–0.3, canopy 5–15 m²); shrubs use the
# paper's θ0 45–75° and canopy 1–3 m², with trunk lengths of our own (the paper gives none).
# Within those ranges the values are tuned towards the paper's silhouette dimensions
# (arbors D = 1.3, shrubs D = 1.6, III.B.2) and so that the grown crowns fall inside the
# stated projections (canopy_m2); docs/vegetation.md lists what each measures
# (python bench/vegetation_checks.py). Colours are sRGB.
species:
  - name: ginkgo
    botanical_name: Ginkgo biloba
    kind: arbor
    drought_tolerant: false
    l0_m: [2.0, 2.2]
    r: [0.6, 0.62]
    lmin_m: [0.15, 0.15]
    theta0_deg: [30, 33]
    delta_deg: [5, 8]
    m0: [2, 2]
    beta: [0.18, 0.22]
    m_max: 8
    canopy_m2: [6, 13]
    ideal_slope_deg: 10
    tip_radius_m: 0.008
    leaf_size_m: 0.32
    bark_colour: "#7a6a5c"
    leaf_colour: "#8fb04a"
  - name: camphor
    botanical_name: Cinnamomum camphora
    kind: arbor
    drought_tolerant: false
    l0_m: [2.0, 2.2]
    r: [0.6, 0.62]
    lmin_m: [0.15, 0.15]
    theta0_deg: [33, 37]
    delta_deg: [5, 8]
    m0: [2, 2]
    beta: [0.18, 0.22]
    m_max: 8
    canopy_m2: [8, 15]
    ideal_slope_deg: 10
    tip_radius_m: 0.007
    leaf_size_m: 0.32
    bark_colour: "#5e4b3c"
    leaf_colour: "#3f6e2c"
  - name: magnolia
    botanical_name: Magnolia grandiflora
    kind: arbor
    drought_tolerant: false
    l0_m: [2.0, 2.2]
    r: [0.6, 0.62]
    lmin_m: [0.15, 0.15]
    theta0_deg: [31, 35]
    delta_deg: [5, 8]
    m0: [2, 2]
    beta: [0.18, 0.22]
    m_max: 8
    canopy_m2: [6, 13]
    ideal_slope_deg: 10
    tip_radius_m: 0.008
    leaf_size_m: 0.32
    bark_colour: "#6b6358"
    leaf_colour: "#2e5a2c"
  - name: zelkova
    botanical_name: Zelkova serrata
    kind: arbor
    drought_tolerant: true
    l0_m: [2.0, 2.2]
    r: [0.6, 0.62]
    lmin_m: [0.15, 0.15]
    theta0_deg: [35, 39]
    delta_deg: [5, 8]
    m0: [2, 2]
    beta: [0.18, 0.22]
    m_max: 8
    canopy_m2: [8, 15]
    ideal_slope_deg: 10
    tip_radius_m: 0.007
    leaf_size_m: 0.32
    bark_colour: "#857868"
    leaf_colour: "#5f8c3b"
  - name: japanese_maple
    botanical_name: Acer palmatum
    kind: arbor
    drought_tolerant: false
    l0_m: [2.0, 2.2]
    r: [0.6, 0.62]
    lmin_m: [0.15, 0.15]
    theta0_deg: [37, 40]
    delta_deg: [5, 8]
    m0: [2, 2]
    beta: [0.18, 0.22]
    m_max: 8
    canopy_m2: [8, 15]
    ideal_slope_deg: 10
    tip_radius_m: 0.006
    leaf_size_m: 0.32
    bark_colour: "#5a4a44"
    leaf_colour: "#b2452c"
  - name: boxwood
    botanical_name: Buxus sinica
    kind: shrub
    drought_tolerant: false
    l0_m: [0.45, 0.5]
    r: [0.7, 0.72]
    lmin_m: [0.1, 0.1]
    theta0_deg: [45, 55]
    delta_deg: [8, 12]
    m0: [4, 4]
    beta: [0.1, 0.2]
    m_max: 8
    canopy_m2: [1.5, 3]
    ideal_slope_deg: 10
    tip_radius_m: 0.003
    leaf_size_m: 0.12
    bark_colour: "#6d5a45"
    leaf_colour: "#3a6b2e"
  - name: nandina
    botanical_name: Nandina domestica
    kind: shrub
    drought_tolerant: true
    l0_m: [0.45, 0.5]
    r: [0.7, 0.72]
    lmin_m: [0.1, 0.1]
    theta0_deg: [50, 62]
    delta_deg: [8, 14]
    m0: [4, 4]
    beta: [0.1, 0.2]
    m_max: 8
    canopy_m2: [1.5, 3]
    ideal_slope_deg: 25
    tip_radius_m: 0.003
    leaf_size_m: 0.15
    bark_colour: "#7b5d3f"
    leaf_colour: "#8a3b2a"
  - name: pittosporum
    botanical_name: Pittosporum tobira
    kind: shrub
    drought_tolerant: true
    l0_m: [0.45, 0.5]
    r: [0.7, 0.72]
    lmin_m: [0.1, 0.1]
    theta0_deg: [55, 68]
    delta_deg: [8, 12]
    m0: [4, 4]
    beta: [0.1, 0.2]
    m_max: 8
    canopy_m2: [1.5, 3]
    ideal_slope_deg: 25
    tip_radius_m: 0.003
    leaf_size_m: 0.16
    bark_colour: "#6a5d4e"
    leaf_colour: "#2f5f34"
  - name: privet
    botanical_name: Ligustrum quihoui
    kind: shrub
    drought_tolerant: true
    l0_m: [0.45, 0.5]
    r: [0.7, 0.72]
    lmin_m: [0.1, 0.1]
    theta0_deg: [60, 72]
    delta_deg: [8, 12]
    m0: [4, 4]
    beta: [0.1, 0.2]
    m_max: 8
    canopy_m2: [1.5, 3]
    ideal_slope_deg: 25
    tip_radius_m: 0.003
    leaf_size_m: 0.14
    bark_colour: "#6f6252"
    leaf_colour: "#4c7a35"
  - name: azalea
    botanical_name: Rhododendron simsii
    kind: shrub
    drought_tolerant: false
    l0_m: [0.45, 0.5]
    r: [0.7, 0.72]
    lmin_m: [0.1, 0.1]
    theta0_deg: [55, 70]
    delta_deg: [8, 14]
    m0: [4, 4]
    beta: [0.1, 0.2]
    m_max: 8
    canopy_m2: [1.5, 3]
    ideal_slope_deg: 10
    tip_radius_m: 0.003
    leaf_size_m: 0.12
    bark_colour: "#6a5040"
    leaf_colour: "#c2406a"
  - name: zoysia_lawn
    botanical_name: Zoysia japonica
    kind: lawn
    leaf_colour: "#6d9a3c"
  - name: mondo_grass
    botanical_name: Ophiopogon japonicus
    kind: groundcover
    drought_tolerant: true
    leaf_colour: "#2f5a2e"
