# Project A of the paper (Table 2): renovation of an old residential community,
# 8,200 m², 320 households. Core demands: functional upgrading, ecological restoration.
# Site plan: three existing blocks, a south and a west gate, and zones for the renovation's two aims:
# functional upgrading (a courtyard, an elderly garden, a play lawn) and ecological restoration.
name: "Community A - old residential community (renovation)"
seed: 20240101

site:
  width_m: 100.0            # 100 m x 82 m = 8,200 m²
  depth_m: 82.0
  cell_size_m: 0.5

terrain:
  # Layered (paper III.B.1): the Mandelbrot model gives the macro structure, fBm the
  # meso-scale undulation, and slope-limited relaxation removes the cliffs that eq. (5)
  # puts at the set's edge. Why this and not the pure Mandelbrot mesa: docs/science.md,
  # "The communities' terrain". Here: ecological restoration: gentle undulation everywhere, a few steep banks (> 25°) for drought-tolerant shrubs.
  # The paper's pure model:
  #   --set terrain.method=mandelbrot --set terrain.layers=[] --set terrain.post=[]
  method: layered
  dimension: 1.6            # target profile dimension D (paper: 1.2-1.8)
  n_max: 250                # paper II.B: 200-300
  h_min_m: 0.3
  h_max_m: 3.0
  elevation_coefficient: 1.0
  smooth: true
  window:
    centre: [-0.75, 0.0]
    width: 2.9
  layers:
    - {method: mandelbrot, scale: macro}   # N_max 75 (macro: 50-100); window from above
    - {method: perlin, scale: meso, weight: 2.0}      # 10 m undulation, fBm
  post:
    - {op: thermal, talus_deg: 30}                # no slope above 30 degrees

water:
  # Ecological restoration: a small rain-garden pond in the restoration zone, with a natural
  # shoreline (real shorelines measure D of about 1.2-1.3; docs/water.md).
  bodies:
    - name: rain_garden
      outline: [[19, 14], [25, 12], [31, 14], [33, 20], [31, 26], [25, 28], [19, 26], [17, 20]]
      dimension: 1.3
      kind: static
      depth_m: 0.6

vegetation:
  # Ecological restoration against a "single vegetation type" (Table 2): the paper's
  # ecological-zone mix of 3-5 arbor and 2-3 shrub species (IV.A), placed by the slope
  # rules of III.B.2 (arbors and lawn below 10 degrees, drought-tolerant shrubs above 25).
  # coverage applies to the ground outside the zones; each zone has its own target.
  coverage: 0.35
  species:
    - {name: camphor, weight: 2}      # evergreen backbone
    - {name: ginkgo}
    - {name: zelkova}
    - {name: japanese_maple}
    - {name: nandina}                 # drought tolerant: the steep banks
    - {name: pittosporum}             # drought tolerant
    - {name: azalea}
    - {name: zoysia_lawn}
    - {name: mondo_grass}

# The site plan (paper IV.A). Limits come from the zone presets (`fractscape presets`);
# any key of a zone overrides them (docs/design-layer.md).
buildings:                            # the existing blocks (renovation: they stay)
  - {name: block_1, polygon: [[5, 64], [35, 64], [35, 76], [5, 76]], height_m: 18}
  - {name: block_2, polygon: [[45, 64], [75, 64], [75, 76], [45, 76]], height_m: 18}
  - {name: block_3, polygon: [[82, 22], [94, 22], [94, 52], [82, 52]], height_m: 18}

entrances:
  - {name: south_gate, point: [50, 0]}
  - {name: west_gate, point: [0, 44]}

zones:
  - name: restoration                 # ecological restoration around the rain garden
    function: ecological
    polygon: [[5, 5], [45, 5], [45, 36], [5, 36]]
  - name: elderly_garden              # flat ground (< 5 degrees) under tall trees
    function: leisure
    group: elderly
    polygon: [[50, 5], [77, 5], [77, 30], [50, 30]]
  - name: play_lawn                   # children: gentle 5-8 degree mounds, playful crowns
    function: leisure
    group: children
    polygon: [[50, 34], [77, 34], [77, 58], [50, 58]]
  - name: courtyard                   # relieves the congestion: an open space of > 200 m²
    function: social
    polygon: [[5, 40], [45, 40], [45, 60], [5, 60]]
