scenario: bad
faults:
  - {type: imu_nan, duration_s: 1}
