# The paper's scale-observability test (Sec. V, "Scale observability with range-feature
# initialization", Fig. 5; docs/results.md): level flight 12000 m above uniformly flat
# terrain at v = [50, 0, 0] m/s for 200 s, the estimators starting with 20 % error on the
# position and on the speed. Without range features the velocity error should stay; after
# the first range feature it should go to near zero.
#   sirvio_mc --config config/experiments/scale_test.yaml --runs 1 --seed 1 --out DIR
sim:
  terrain:
    type: flat
    flat_height_m: 0
  trajectory:
    type: horizontal
    start_altitude: 12000     # m above the flat ground
    start_xy: [-5000, 0]
    velocity: [50, 0, 0]      # m/s
    duration: 200             # s: 10 km of flight
    require_lrf: true
eval:
  init:
    velocity: [40, 0, 0]          # 20 % speed error
    velocity_sigma: [10, 10, 1]   # m/s: the error is 1 sigma
    position_fraction: 0.2        # 20 % of the true position per axis
sliding:
  # Solves bounded by iterations only: the default 0.05 s wall-clock budget per solve makes
  # the smoother's numbers depend on the machine's load (docs/results.md, reproducibility).
  max_solver_time: 1000
