# Project C of the paper (Table 2): high-end improvement-oriented community,
# 22,400 m², 450 households. Core demands: quality experience, personalisation;
# the paper's complaint is a weak natural feel and rough details, so a richer,
# more detailed relief than A and B.
name: "Community C - high-end improvement community"
seed: 20240303

site:
  width_m: 160.0            # 160 m x 140 m = 22,400 m²
  depth_m: 140.0
  cell_size_m: 0.5

terrain:
  # Layered (paper III.B.1): the Mandelbrot model gives the macro structure, fBm the
  # meso-scale undulation, and slope-limited relaxation removes the cliffs that eq. (5)
  # puts at the set's edge. Why this and not the pure Mandelbrot mesa: docs/science.md,
  # "The communities' terrain". Here: a natural feel and fine detail: the roughest spectrum of the three.
  # The paper's pure model:
  #   --set terrain.method=mandelbrot --set terrain.layers=[] --set terrain.post=[]
  method: layered
  dimension: 1.7            # target profile dimension D (paper: 1.2-1.8)
  n_max: 300                # paper II.B: 200-300
  h_min_m: 0.5
  h_max_m: 4.5
  elevation_coefficient: 1.0
  smooth: true
  window:
    centre: [-0.56, 0.64]
    width: 0.1
  layers:
    - {method: mandelbrot, scale: macro}   # N_max 75 (macro: 50-100); window from above
    - {method: perlin, scale: meso, weight: 1.5}      # 10 m undulation, fBm
  post:
    - {op: thermal, talus_deg: 28}                # no slope above 28 degrees

water:
  # Quality and a natural feel: a pond with a fountain (a dynamic waterscape for the youth grove
  # beside it, paper IV.A.2) in the wetland. The paper tuned Project C's shoreline from D = 1.5 to
  # 1.7: a frayed, percolation-like edge, the roughest a simple closed shoreline reaches here
  # (docs/water.md); real ponds measure about 1.2–1.3.
  bodies:
    - name: pond
      outline: [[102, 70], [98.5, 78.5], [90, 82], [81.5, 78.5], [78, 70], [81.5, 61.5], [90, 58], [98.5, 61.5]]
      dimension: 1.7
      kind: dynamic
      depth_m: 1.2

vegetation:
  # Quality and a "natural feel" (Table 2): the fullest mix the paper allows an
  # ecological zone (5 arbor, 3 shrub species, IV.A) and the youth zone's 40 % cover.
  coverage: 0.4
  species:
    - {name: camphor}
    - {name: ginkgo}
    - {name: magnolia}
    - {name: zelkova}
    - {name: japanese_maple}
    - {name: nandina}
    - {name: pittosporum}
    - {name: azalea}
    - {name: zoysia_lawn}
    - {name: mondo_grass}

# The site plan (paper IV.A; limits from `fractscape presets`, docs/design-layer.md): villas to the
# north, a clubhouse lawn, zones for every population group, a wetland around the pond and a
# woodland along the southern edge.
buildings:
  - {name: villa_1, polygon: [[6, 116], [24, 116], [24, 134], [6, 134]], height_m: 10}
  - {name: villa_2, polygon: [[30, 116], [48, 116], [48, 134], [30, 134]], height_m: 10}
  - {name: villa_3, polygon: [[136, 116], [154, 116], [154, 134], [136, 134]], height_m: 10}
  - {name: clubhouse_terrace, kind: hard, polygon: [[84, 108], [104, 108], [104, 116], [84, 116]]}

entrances:
  - {name: main_gate, point: [84, 0]}
  - {name: west_gate, point: [0, 70]}
  - {name: east_gate, point: [160, 108]}

zones:
  - name: wetland                     # ecological, around the pond (water allowed)
    function: ecological
    polygon: [[62, 42], [108, 42], [108, 98], [62, 98]]
  - name: youth_grove                 # sparse forest grassland (40 %) beside the fountain pond
    function: ecological
    group: youth
    polygon: [[108, 42], [150, 42], [150, 98], [108, 98]]
  - name: elderly_terrace             # flat (< 5 degrees), tall arbors
    function: leisure
    group: elderly
    polygon: [[10, 18], [50, 18], [50, 50], [10, 50]]
  - name: kids_meadow                 # children: 5-8 degree mounds, playful crowns
    function: leisure
    group: children
    polygon: [[10, 58], [50, 58], [50, 98], [10, 98]]
  - name: clubhouse_lawn              # the social open space (> 200 m²)
    function: social
    polygon: [[56, 102], [130, 102], [130, 132], [56, 132]]
  - name: south_woodland              # ecological: the fullest species mix
    function: ecological
    polygon: [[60, 4], [156, 4], [156, 36], [60, 36]]
