# A calibration flight for `roost calibrate extrinsics`: figure-eights with the heading turning
# through every direction, climbs and descents, so the magnetometer sees the field from all
# sides and the filter's heading stays observable from the GPS-aided accelerations; then yaw
# spins in place (the GPS antenna's lever arm x and y show as velocity ω × p_IG) and short hard
# lateral dashes (roll and pitch rates for its z, tilt for the pressure port).
mission: calibration-flight
frame: enu
mode: single
max_speed_mps: 3.0
max_accel_mps2: 3.0
takeoff_altitude_m: 5.0
approach_altitude_m: 4.0
descent_speed_mps: 0.7
geofence: {radius_m: 60, min_altitude_m: 2.0, max_altitude_m: 30}
waypoints:
  - {x: 8, y: 4, z: 8, yaw_deg: 45}
  - {x: 14, y: 0, z: 10, yaw_deg: 135}
  - {x: 8, y: -4, z: 8, yaw_deg: 225}
  - {x: 0, y: 0, z: 9, yaw_deg: 315}
  - {x: -8, y: 4, z: 11, yaw_deg: 45}
  - {x: -14, y: 0, z: 8, yaw_deg: 135}
  - {x: -8, y: -4, z: 10, yaw_deg: 225}
  - {x: 0, y: 0, z: 8, yaw_deg: 315}
  - {x: 8, y: 4, z: 10, yaw_deg: 90, hover_s: 2}
  - {x: 14, y: 0, z: 8, yaw_deg: 270}
  - {x: 8, y: -4, z: 11, yaw_deg: 90}
  - {x: 0, y: 0, z: 9, yaw_deg: 270, hover_s: 2}
  # yaw spins in place, eight turns each way (each leg a third of a turn: the planner takes the short way)
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 8, z: 8, yaw_deg: 240}
  - {x: 0, y: 8, z: 8, yaw_deg: 120}
  - {x: 0, y: 8, z: 8, yaw_deg: 0}
  # short hard dashes (tilting to ≈ 15° and back within a second): along x, along y, diagonally
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: -1.5, y: 8, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 9.5, z: 8, yaw_deg: 0}
  - {x: 0, y: 6.5, z: 8, yaw_deg: 0}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
  - {x: 1.1, y: 9.1, z: 8, yaw_deg: 45}
  - {x: -1.1, y: 6.9, z: 8, yaw_deg: 45}
