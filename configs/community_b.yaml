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
