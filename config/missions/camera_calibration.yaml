# A camera calibration flight for `roost calibrate camera-mount` (`roost sim --scenario
# camera-calibration --out DIR`): over the pad at 3 m and 2.5 m with the downward camera on.
# Yaw spins show the bundle at every heading (a tilt of the mount turns with the vehicle, a tilt
# of the pad does not) and turn the image under the rate (f ω Δt: the camera's time offset);
# dashes rock the vehicle in roll and pitch at two headings. About 2 minutes in the air.
mission: camera-calibration
frame: enu
mode: single
max_speed_mps: 2.0
max_accel_mps2: 3.0
takeoff_altitude_m: 3.0
approach_altitude_m: 4.0
descent_speed_mps: 0.7
geofence: {radius_m: 30, min_altitude_m: 2.0, max_altitude_m: 10}
waypoints:
  - {x: 0, y: 0.45, z: 3, yaw_deg: 0, camera: true, hover_s: 2}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 120, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 240, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 120, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 240, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 120, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 240, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 0, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 120, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 240, camera: true}
  - {x: 0, y: 0.45, z: 2.5, yaw_deg: 0, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 0, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 0, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 90, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 90, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: 0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: -0.8, y: 0.45, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: 1.25, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: -0.35, z: 3, yaw_deg: 45, camera: true}
  - {x: 0, y: 0.45, z: 3, yaw_deg: 0, camera: true, hover_s: 2}
