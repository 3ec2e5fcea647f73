scenario: bad
faults:
  - {type: gps_outage, start_s: 5, duration_s: 2}
  - {type: wind_gust, start_s: 5, velocity: [1, 0, 0]}
