# A 40 s GPS outage in the middle of the mission leg (issue 17: the IMU alone drifted 70-90 m).
scenario: gps-outage-40s-in-mission
faults:
  - {type: gps_outage, start_s: 40, duration_s: 40}
