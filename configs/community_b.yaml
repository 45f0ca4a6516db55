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
  method: mandelbrot
  n_max: 200                # paper II.B: 200-300
  h_min_m: 0.2
  h_max_m: 2.5
  elevation_coefficient: 0.8
  smooth: true
  window:                   # the period-2 bulb and its antenna
    centre: [-1.25, 0.0]
    width: 0.6
