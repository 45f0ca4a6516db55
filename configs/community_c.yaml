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
  method: mandelbrot
  n_max: 300                # paper II.B: 200-300
  h_min_m: 0.5
  h_max_m: 4.5
  elevation_coefficient: 1.0
  smooth: true
  window:                   # branching filaments between minibrots
    centre: [-0.56, 0.64]
    width: 0.1
