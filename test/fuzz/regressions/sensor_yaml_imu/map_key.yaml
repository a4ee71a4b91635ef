sensor_type: imu
? {a: 1}
: 2
