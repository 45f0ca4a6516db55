# A real site: a 0.8 ha garden on a 3.5 % slope by a house, surveyed and drawn before the design.
# The existing ground is a survey (real_site/survey.csv: ground shots on a 4 m grid, in
# EPSG:25832 eastings and northings) interpolated by a linear TIN; the plan (boundary, zones,
# the house and a terrace, two gates, a walk and a pond) comes from a GeoPackage drawn in GIS
# (real_site/plan.gpkg). The same ground as a 1 m GeoTIFF (real_site/ground.tif) and the same plan
# as a DXF drawn in CAD (real_site/plan.dxf) lie beside them:
#   --set site.ground.file=real_site/ground.tif --set site.plan.file=real_site/plan.dxf
# The inputs are written by `python -m tests.real_site configs/real_site`.
# Besides the usual files this writes terrain.tif, design.gpkg, design.geojson and design.dxf,
# which open in QGIS, ArcGIS, AutoCAD and Civil 3D at their place (docs/real-sites.md).
name: "Real site - garden on a slope (survey and GIS plan)"
seed: 20261221

site:
  width_m: 110.0            # the grid: the boundary plus a margin of existing ground
  depth_m: 80.0
  cell_size_m: 0.5
  crs: "EPSG:25832"         # ETRS89 / UTM zone 32N
  vertical_crs: "EPSG:7837" # DHHN2016 height
  origin_m: [512300.0, 5403200.0]
  ground:
    file: real_site/survey.csv
    tie_in_m: 5.0           # the design fades out over 5 m inside the boundary
    tie_in_grade: 0.3333    # cut and fill batters no steeper than 1:3
  plan:
    file: real_site/plan.gpkg   # layers boundary, zones, buildings, entrances, paths, water

terrain:
  # On existing ground the fractal terrain is an offset: h_max_m - h_min_m is its relief,
  # centred on the existing ground (cut and fill balance), tied in along the boundary.
  method: layered
  dimension: 1.5
  h_min_m: 0.0
  h_max_m: 2.0
  elevation_coefficient: 0.6  # relief of the offset: 0.6 × 2 m
  layers:
    - {method: perlin, scale: meso}
    - {method: perlin, wavelength_m: 4, weight: 0.3}
  post:
    - {op: thermal, talus_deg: 18}

water:
  frames: false

vegetation:
  coverage: 0.3
  species:
    - {name: ginkgo}
    - {name: zelkova}
    - {name: japanese_maple}
    - {name: nandina}
    - {name: azalea}
    - {name: zoysia_lawn}
    - {name: mondo_grass}
