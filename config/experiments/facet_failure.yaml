# The paper's range-facet failure (Sec. V, Fig. 8; docs/results.md): a level pass over the
# rough canyon (walls, craters, fBm relief), where the facet's planarity assumption breaks.
# Its planarity error (true LRF range minus the range to the facet's plane) is reported by the
# EKF's facet estimators beside their velocity error; the range-feature estimators fly the
# same pass.
#   sirvio_mc --config config/experiments/facet_failure.yaml --runs 1 --seed 1 --out DIR
sim:
  terrain:
    type: canyon
  trajectory:
    type: horizontal
    start_xy: [15000, -3000]  # over the canyon floor (config/canyon_descent.yaml's landing point)
    start_altitude: 9000      # m above the ground at the start
    velocity: [0, 50, 0]      # m/s, across the trough
    duration: 120             # s: 6 km
    require_lrf: true
eval:
  init:
    velocity: [0, 40, 0]          # 20 % speed error, as in the scale test
    velocity_sigma: [10, 10, 1]
    position_fraction: 0.2
sliding:
  # Solves bounded by iterations only: the default 0.05 s wall-clock budget per solve makes
  # the smoother's numbers depend on the machine's load (docs/results.md, reproducibility).
  max_solver_time: 1000
