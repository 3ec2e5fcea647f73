mission: nan-waypoint
geofence: {radius_m: 50, min_altitude_m: 1, max_altitude_m: 30}
waypoints:
  - {x: .nan, y: 0, z: 5}
