# Camera in the EuRoC/ASL sensor.yaml layout, written by sirvio.
sensor_type: camera
comment: sirvio cam0

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]

# Camera specific definitions.
rate_hz: 10
resolution: [16, 16]
camera_model: pinhole
intrinsics: [8.0000000000000018, 8.0000000000000018, 8, 8]  # fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [0, 0, 0, 0]  # k1, k2, p1, p2
pixel_noise_sigma: 1  # sirvio: feature noise, pixels
