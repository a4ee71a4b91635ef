# 1-D laser range finder, written by sirvio; the beam is the sensor's z axis.
sensor_type: lrf
comment: sirvio lrf0

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1, 0, 0, 0,
         0, 1, 0, 0,
         0, 0, 1, 0,
         0, 0, 0, 1]
rate_hz: 10
sigma: 1  # m
min_range: 10  # m
max_range: 14000  # m
