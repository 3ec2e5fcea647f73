# One of every fault type, for trying the world's reactions (see modules/sim/README.md).
scenario: everything
faults:
  - {type: gps_outage, start_s: 50, duration_s: 10}
  - {type: gps_jump, start_s: 70, duration_s: 3, offset_m: [5, 0, 0]}
  - {type: gps_degraded, start_s: 10, duration_s: 20, sigma_scale: 5}
  - {type: mag_disturbance, start_s: 15, duration_s: 5, field_ut: [20, 0, -10]}
  - {type: tag_occlusion, start_s: 20, duration_s: 5, fraction: 0.5}
  - {type: wind_gust, start_s: 25, duration_s: 2, velocity_mps: [6, 2, 0]}
  - {type: battery_sag, start_s: 30, duration_s: 10, extra_resistance_ohm: 0.05}
  - {type: cell_failure, start_s: 300}
  - {type: charger_no_current, start_s: 0, duration_s: 120}
  - {type: motor_efficiency, start_s: 40, motor: 2, factor: 0.8}
  - {type: motor_failure, start_s: 500, motor: 1}
  - {type: imu_spike, start_s: 45, duration_s: 0.002, accel_mps2: [0, 0, 80]}
  - {type: imu_nan, start_s: 46, duration_s: 0.001}
