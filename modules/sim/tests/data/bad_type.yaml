scenario: bad
faults:
  - {type: gps_eclipse, start_s: 5}
