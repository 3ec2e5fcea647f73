# A 10 s GPS outage, then a 5 m jump for 3 s (the estimator issue's tests).
scenario: gps-outage-and-jump
faults:
  - {type: gps_outage, start_s: 60, duration_s: 10}
  - {type: gps_jump, start_s: 90, duration_s: 3, offset_m: [5, 0, 0]}
