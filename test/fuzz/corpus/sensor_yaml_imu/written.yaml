# IMU in the EuRoC/ASL sensor.yaml layout, written by sirvio.
sensor_type: imu
comment: sirvio imu0

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]
rate_hz: 200

# inertial sensor noise model parameters (static)
gyroscope_noise_density: 0.0012999999999999999  # rad/s/sqrt(Hz)
gyroscope_random_walk: 0.00012999999999999999  # rad/s^2/sqrt(Hz)
accelerometer_noise_density: 0.0083000000000000001  # m/s^2/sqrt(Hz)
accelerometer_random_walk: 0.00083000000000000001  # m/s^3/sqrt(Hz)
gravity_W: [0, 0, -3.7210000000000001]  # sirvio: m/s^2 in the world frame
