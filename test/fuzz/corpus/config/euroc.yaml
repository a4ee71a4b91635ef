# sirvio on the EuRoC MAV dataset (ASL, ETH Zurich): cam0 and imu0 of the VI-Sensor.
# Values are those of the sequences' mav0/cam0/sensor.yaml and mav0/imu0/sensor.yaml; a
# dataset's own sensor.yaml files take precedence when a sequence is read. EuRoC has no LRF,
# so sirvio runs visual-only there. Other modules append their sections below.

sensors:
  # MT9M034 global-shutter camera, 20 Hz.
  camera:
    width: 752
    height: 480
    fx: 458.654
    fy: 457.296
    cx: 367.215
    cy: 248.375
    distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]  # k1 k2 p1 p2
    rate_hz: 20
    pixel_noise_sigma: 1
    # cam0 T_BS; EuRoC's body frame is the IMU frame (imu0 T_BS is the identity).
    T_IC: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
           0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
           -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
           0.0, 0.0, 0.0, 1.0]

  # ADIS16448, 200 Hz.
  imu:
    rate_hz: 200
    gyro_noise_density: 1.6968e-04     # rad/s/sqrt(Hz)
    gyro_random_walk: 1.9393e-05       # rad/s^2/sqrt(Hz)
    accel_noise_density: 2.0000e-3     # m/s^2/sqrt(Hz)
    accel_random_walk: 3.0000e-3       # m/s^3/sqrt(Hz)

  gravity_W: [0, 0, -9.81]   # Earth, m/s^2

# Front-end (frontend/, docs/frontend.md) on EuRoC's 752x480 images at 20 Hz. No LRF, so no
# range features; the gyro rotation between images seeds KLT and RANSAC (sirvio_track).
frontend:
  fast_threshold: 20
  grid_rows: 4
  grid_cols: 5
  max_features: 150
  min_distance_px: 10
  border_px: 12
  pyramid_levels: 3
  window_size: 21
  forward_backward_threshold_px: 0.5
  ransac_threshold_px: 0.3
  ransac_confidence: 0.99
  min_track_length: 10
  drift_correction:
    enabled: false              # measured on the MAHD descent only (docs/frontend.md), not on EuRoC
  selector:
    enabled: false
