# The paper's Monte Carlo (Sec. V, "Monte Carlo analysis setup"; docs/results.md): MAHD
# descents over the procedural canyon, 12000 m -> 200 m above the landing point at
# v_z = -56 m/s, horizontal velocity drawn N(0, 15^2) per axis (45 m/s 3-sigma); the
# estimators start at v = [0, 0, -56] with 1 deg 3-sigma attitude and 20 % position error.
# Every other value is the paper's default compiled into sirvio (config/mahd.yaml lists them).
#   sirvio_mc --config config/experiments/montecarlo.yaml --runs 100 --seed 1 --out DIR
#             [--mode features] [--threads 2] [--shard i/n]
sim:
  trajectory:
    type: mahd_descent
    start_altitude: 12000
    end_altitude: 200
    vertical_velocity: -56
    horizontal_velocity_sigma: 15
eval:
  divergence_final_velocity_error: 5   # m/s; the paper gives no number (docs/eval.md)
  init:
    velocity: [0, 0, -56]
    velocity_sigma: [15, 15, 1]
    attitude_3sigma_deg: 1
    position_fraction: 0.2
sliding:
  # Solves bounded by iterations only: the default 0.05 s wall-clock budget per solve makes
  # the smoother's numbers depend on the machine's load (docs/results.md, reproducibility).
  max_solver_time: 1000
  # Every image until the first state leaves the window (the first 20 s at 12 km), then
  # keyframes only: on the 100 feature descents the same errors and NEES as solving every
  # image, at an eighth of the smoothers' CPU (docs/sliding_window.md, "Keyframe-only solves").
  solve_images: keyframes_after_first_window
