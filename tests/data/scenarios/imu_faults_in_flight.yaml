# A broken IMU driver in flight: 20 NaN-scaled samples, then a 2 ms 8 g spike.
scenario: imu-faults-in-flight
faults:
  - {type: imu_nan, start_s: 40, duration_s: 0.02}
  - {type: imu_spike, start_s: 45, duration_s: 0.002, accel_mps2: [0, 0, 80]}
