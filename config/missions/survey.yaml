# A continuous survey: a 30 m x 20 m lawn-mower pattern at 8 m, flown again and again until
# the battery reaches its return threshold (health.return_soc) or the flight-time limit.
mission: survey-continuous
frame: enu
mode: continuous
max_speed_mps: 4.0
max_accel_mps2: 2.5
takeoff_altitude_m: 5.0
approach_altitude_m: 4.0
descent_speed_mps: 0.7
geofence: {radius_m: 80, min_altitude_m: 2.0, max_altitude_m: 40}
waypoints:
  - {x: -15, y: -10, z: 8, yaw_deg: 0}
  - {x: 15, y: -10, z: 8, yaw_deg: 0}
  - {x: 15, y: 0, z: 8, yaw_deg: 90}
  - {x: -15, y: 0, z: 8, yaw_deg: 180, hover_s: 2}
  - {x: -15, y: 10, z: 10, yaw_deg: 90}
  - {x: 15, y: 10, z: 10, yaw_deg: 0, hover_s: 2}
