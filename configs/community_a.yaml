# Project A of the paper (Table 2): renovation of an old residential community,
# 8,200 m², 320 households. Core demands: functional upgrading, ecological restoration.
# Later releases add its zones, vegetation and water to this file.
name: "Community A - old residential community (renovation)"
seed: 20240101

site:
  width_m: 100.0            # 100 m x 82 m = 8,200 m²
  depth_m: 82.0
  cell_size_m: 0.5

terrain:
  method: mandelbrot
  n_max: 250                # paper II.B: 200-300
  h_min_m: 0.3
  h_max_m: 3.0
  elevation_coefficient: 1.0
  smooth: true
  window:                   # the whole set: a plateau ringed by gentle lawns
    centre: [-0.75, 0.0]
    width: 2.9
