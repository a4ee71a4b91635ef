# sirvio: the paper's Mars Science Helicopter descent setup (MAHD).
# One section per module (sensors, sim, frontend, ekf, sliding, eval); each module documents
# its own keys, and an unknown key or section is an error. Units are SI; angles in degrees
# where the key says so. A field left out keeps the default compiled into sirvio.

sensors:
  # Unity camera of the paper: 640x480, 90 deg horizontal field of view, square pixels.
  # fx = 0 derives fx = fy from the field of view and puts the principal point at the
  # image centre, so that the aligned LRF beam falls on a whole pixel.
  camera:
    width: 640
    height: 480
    horizontal_fov_deg: 90
    fx: 0
    fy: 0
    cx: 0
    cy: 0
    distortion: [0, 0, 0, 0]  # radial-tangential k1 k2 p1 p2; the simulated camera has none
    rate_hz: 10
    pixel_noise_sigma: 1      # 1 px shot noise (paper, Monte Carlo setup)
    T_IC: [1, 0, 0, 0,
           0, 1, 0, 0,
           0, 0, 1, 0,
           0, 0, 0, 1]        # camera into IMU, row-major 4x4

  # MPU-9250 (paper, "Sensor noise specifications"), continuous-time densities.
  imu:
    rate_hz: 200
    gyro_noise_density: 0.0013     # rad/s/sqrt(Hz)
    gyro_random_walk: 0.00013      # rad/s^2/sqrt(Hz)
    accel_noise_density: 0.0083    # m/s^2/sqrt(Hz)
    accel_random_walk: 0.00083     # m/s^3/sqrt(Hz)

  # DLEM-30 laser range finder: 1 m sigma, 10 m to 14 km; its beam is the camera axis.
  lrf:
    sigma: 1
    min_range: 10
    max_range: 14000
    rate_hz: 0             # Hz; 0: one reading per camera image
    T_CL: [1, 0, 0, 0,
           0, 1, 0, 0,
           0, 0, 1, 0,
           0, 0, 0, 1]        # LRF into camera, row-major 4x4; the beam is the LRF z axis

  gravity_W: [0, 0, -3.721]   # Mars, m/s^2

# Simulator (sim/, docs/sim_stream.md): the paper's Monte Carlo descents over procedural
# Mars canyon terrain. sirvio_sim --config config/mahd.yaml --seed 7 --out DIR
sim:
  mode: images        # images: rendered frames; features: FrameTracks without rendering
  duration: 0         # s to simulate; 0: the whole descent (about 211 s, 2108 frames)
  terrain:
    type: canyon      # canyon | flat | tilted | dtm (see sim/terrain/terrain_options.h)
    seed: 1
  render:
    threads: 1
  # MAHD descent (paper, "Monte Carlo analysis setup"): landing point drawn on the terrain,
  # end 200 m above the ground below it, v = [vx, vy, -56] m/s with vx, vy ~ N(0, 15^2),
  # start 12000 m above the landing point, camera looking straight down; resampled until the
  # terrain fills the whole field of view and the LRF stays within its range throughout.
  trajectory:
    type: mahd_descent
    start_altitude: 12000
    end_altitude: 200
    vertical_velocity: -56
    horizontal_velocity_sigma: 15
    yaw_deg: 0
    landing_margin: 1000
    max_attempts: 1000
    require_lrf: true
    check_interval: 1
    fov_check_rays: 5
  noise:
    imu: true         # white noise and bias walks from sensors.imu
    lrf: true         # N(0, sensors.lrf.sigma^2)
    pixels: true      # features mode: N(0, sensors.camera.pixel_noise_sigma^2) per axis
    image_sigma: 1    # grey levels of additive Gaussian image noise
    initial_gyro_bias: [0, 0, 0]
    initial_accel_bias: [0, 0, 0]
  features:           # features mode only
    num_features: 150
    min_pixel_distance: 15
    border: 8
    range_feature_rate_hz: 1
    max_range_features: 3
    occlusion_tolerance: 0.5

# Front-end (frontend/, docs/frontend.md): FAST + pyramidal KLT as in xVIO, and the paper's
# online range-feature selection. sirvio_track --dataset DIR --out DIR --config config/mahd.yaml
frontend:
  fast_threshold: 20            # xVIO default
  grid_rows: 4                  # detection tiles, so that features spread over the image
  grid_cols: 5
  max_features: 150             # ordinary tracks; range features come on top
  min_distance_px: 10
  border_px: 12
  pyramid_levels: 3
  window_size: 21
  max_iterations: 30
  epsilon: 0.01
  forward_backward_threshold_px: 0.5
  ransac_threshold_px: 0.3      # epipolar distance, px
  ransac_confidence: 0.99
  ransac_seed: 1
  min_track_length: 10          # frames before a track is offered to a back-end
  drift_correction:             # re-align tracks to their detection patch (affine ECC), docs/frontend.md
    enabled: true
    patch_size: 21              # template side, px (the KLT window)
    every_frames: 20            # align a track at least this often
    scale_step: 1.02            # ... and when the image scale changed this much since its last alignment
    max_per_frame: 15           # alignments per image at most, the most overdue first
    min_correlation: 0.8        # ECC correlation below this drops the track
    max_shift_px: 1.5           # an alignment moving a track further than this drops it
    max_scale: 1.75             # a track grown by more than this since detection retires
    margin_px: 6
    max_iterations: 30
    epsilon: 0.001
    gauss_filter_size: 5
  selector:
    window: 9                   # 9x9 window of G around the LRF pixel (paper, Fig. 7)
    threshold: 400              # condition (1): min eigenvalue of G, (grey levels/px)^2
    lookahead: 5                # condition (2): N, the score beats each of the next N
    min_separation_px: 20       # no new range feature this close to a live one
    enabled: true
