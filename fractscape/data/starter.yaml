# fractscape project file. Reference of every key: docs/config-reference.md
# (or `fractscape schema` for the JSON Schema your editor can use).
# Site frame: x east, y north, metres, origin at the site's south-west corner.
name: "My residential site"
seed: 1                     # same inputs and seed give identical outputs

site:
  width_m: 100.0            # extent along x (east)
  depth_m: 80.0             # extent along y (north)
  cell_size_m: 0.5          # grid cell edge; width and depth must be multiples of it

terrain:
  method: mandelbrot        # escape time mapped to elevation (paper eq. (1)-(5))
  n_max: 250                # maximum iterations N_max (paper: 200-300 at 1920x1080)
  h_min_m: 0.3              # lowest elevation H_min (paper: 0-0.5 m)
  h_max_m: 3.0              # highest elevation H_max (paper: 2-5 m)
  elevation_coefficient: 1.0  # relief multiplier; the paper uses 0.4 for leisure zones
  smooth: true              # continuous iteration count: no terraces (false = paper's integer N)
  window:                   # the part of the complex plane the site maps to
    centre: [-0.75, 0.0]    # (re, im) at the site centre; re grows east, im grows north
    width: 3.0              # along re; smaller zooms in
  # A layered terrain (paper III.B.1) instead: uncomment, and set method: layered above.
  # dimension: 1.6          # target profile fractal dimension D (paper: 1.2-1.8)
  # layers:                 # largest scale first; amplitude (wavelength/largest)^(2-D) * weight
  #   - {method: mandelbrot, scale: macro}          # the window above, N_max 75
  #   - {method: perlin, scale: meso, weight: 2}    # 10 m fBm undulation (also: simplex, diamond_square)
  # post:                   # applied in order to the finished terrain
  #   - {op: thermal, talus_deg: 30}                # no slope steeper than 30 degrees

# water:                   # ponds (paper II.D): natural shorelines, banks of 0.3-0.8 m, ripple frames
#   bodies:                 # uncomment to add one; docs/water.md
#     - {name: pond, area_m2: 200, dimension: 1.3}   # a basin at the lowest ground (or outline: [[x, y], ...])

vegetation:                 # L-system arbors and shrubs (paper II.C), placed by slope (III.B.2)
  coverage: 0.35            # share of the site under canopy (paper: leisure < 30 %, youth 40 %)
  flat_slope_deg: 10        # below: arbors over lawn
  steep_slope_deg: 25       # above: drought-tolerant shrubs only
  species:                  # library names (docs/vegetation.md); keys given here override the library
    - {name: camphor, weight: 2}
    - {name: ginkgo}
    - {name: japanese_maple}
    - {name: nandina}       # drought tolerant
    - {name: azalea}
    - {name: zoysia_lawn}
  exclude: []               # polygons kept free of plants, e.g. - polygon: [[10, 10], [30, 10], [30, 20]]

# The site plan (paper IV.A; docs/design-layer.md): uncomment to design by zones. Each zone takes its
# limits from the templates of its function and group (`fractscape presets`); keys override them,
# e.g. {name: lawn, ..., slope_max_deg: 6}. `fractscape generate --strict` exits 3 if one fails.
# entrances:                # on the site's edge: where the path network starts
#   - {name: gate, point: [50, 0]}
# buildings:                # level pads, no planting; kind: hard for paving
#   - {name: block, polygon: [[60, 50], [90, 50], [90, 70], [60, 70]], height_m: 15}
# zones:                    # function: leisure | ecological | social; group: children | elderly | youth
#   - {name: play_lawn, function: leisure, group: children, polygon: [[5, 5], [45, 5], [45, 35], [5, 35]]}
#   - {name: garden, function: ecological, polygon: [[50, 5], [95, 5], [95, 40], [50, 40]]}
#   - {name: square, function: social, polygon: [[5, 40], [45, 40], [45, 75], [5, 75]]}

output:
  exr_compression: zip      # zip | piz | none (lossless only)
  preview: true             # preview.png: site plan (or hillshade) and slope classes
