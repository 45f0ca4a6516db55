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
  # Quality and a natural feel: a larger pond at the lowest ground. The paper tuned Project C's
  # shoreline from D = 1.5 to 1.7; a simple closed shoreline built as an fBm level set reaches
  # about 1.5 at most (docs/water.md), so the paper's starting value is set.
  bodies:
    - {name: pond, area_m2: 450, dimension: 1.5, kind: static, depth_m: 1.2}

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
