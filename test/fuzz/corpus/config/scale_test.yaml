# The paper's scale-observability test ("Scale observability with range-feature
# initialization"): level flight 12000 m above uniformly flat terrain at [50, 0, 0] m/s.
# Sensors keep their paper defaults (config/mahd.yaml lists them).
#   sirvio_sim --config config/scale_test.yaml --seed 1 --out DIR [--mode features]
sim:
  mode: images
  duration: 0         # the whole trajectory.duration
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
  noise:
    image_sigma: 1
