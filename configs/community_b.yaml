# Project B of the paper (Table 2): newly built affordable housing community,
# 15,600 m², 680 households. Core demands: cost control, space efficiency, so a
# lower relief (less earthwork) than A and C.
name: "Community B - affordable housing (new build)"
seed: 20240202

site:
  width_m: 130.0            # 130 m x 120 m = 15,600 m²
  depth_m: 120.0
  cell_size_m: 0.5

terrain:
  # Layered (paper III.B.1): the Mandelbrot model gives the macro structure, fBm the
  # meso-scale undulation, and slope-limited relaxation removes the cliffs that eq. (5)
  # puts at the set's edge. Why this and not the pure Mandelbrot mesa: docs/science.md,
  # "The communities' terrain". Here: cost control: least earthwork, the most ground under 8°.
  # The paper's pure model:
  #   --set terrain.method=mandelbrot --set terrain.layers=[] --set terrain.post=[]
  method: layered
  dimension: 1.6            # target profile dimension D (paper: 1.2-1.8)
  n_max: 200                # paper II.B: 200-300
  h_min_m: 0.2
  h_max_m: 2.5
  elevation_coefficient: 0.8
  smooth: true
  window:
    centre: [-1.25, 0.0]
    width: 0.6
  layers:
    - {method: mandelbrot, scale: macro}   # N_max 75 (macro: 50-100); window from above
    - {method: perlin, scale: meso, weight: 2.0}      # 10 m undulation, fBm
  post:
    - {op: thermal, talus_deg: 30}                # no slope above 30 degrees

vegetation:
  # Cost control (Table 2): fewer, robust species and a lower canopy target; the
  # slope rules of III.B.2 still decide where arbors and shrubs go.
  coverage: 0.3
  species:
    - {name: camphor, weight: 2}
    - {name: zelkova}
    - {name: magnolia}
    - {name: privet}                  # drought tolerant, cheap hedging shrub
    - {name: boxwood}
    - {name: zoysia_lawn}
    - {name: mondo_grass}

# The site plan (paper IV.A; limits from `fractscape presets`, docs/design-layer.md). Affordable
# housing: four slab blocks, the open space concentrated in one square (space efficiency),
# a children's lawn, a lawn strip between the blocks and a hedgerow buffer along the road.
buildings:
  - {name: slab_1, polygon: [[8, 96], [52, 96], [52, 108], [8, 108]], height_m: 33}
  - {name: slab_2, polygon: [[70, 96], [114, 96], [114, 108], [70, 108]], height_m: 33}
  - {name: slab_3, polygon: [[8, 64], [52, 64], [52, 76], [8, 76]], height_m: 33}
  - {name: slab_4, polygon: [[70, 64], [114, 64], [114, 76], [70, 76]], height_m: 33}

entrances:
  - {name: south_gate, point: [65, 0]}
  - {name: east_gate, point: [130, 60]}
  - {name: north_gate, point: [65, 120]}

zones:
  - name: community_square            # one concentrated open space (> 200 m²), micro-undulation
    function: social
    polygon: [[8, 30], [60, 30], [60, 58], [8, 58]]
  - name: playground                  # children: 5-8 degree mounds
    function: leisure
    group: children
    polygon: [[68, 30], [118, 30], [118, 58], [68, 58]]
  - name: courtyard_lawn              # flat lawn between the blocks
    function: leisure
    polygon: [[8, 81], [114, 81], [114, 91], [8, 91]]
  - name: hedgerow                    # ecological buffer: 3 arbor and 2 shrub species
    function: ecological
    polygon: [[5, 4], [125, 4], [125, 24], [5, 24]]
