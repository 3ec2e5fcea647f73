# The same site in WGS84: three inspection points around the landing station (47.3769 N,
# 8.5417 E, 408 m ellipsoidal), hovering at each for a payload image.
mission: inspection-wgs84
frame: wgs84
mode: single
max_speed_mps: 3.0
max_accel_mps2: 2.0
takeoff_altitude_m: 5.0
approach_altitude_m: 4.0
geofence: {radius_m: 100, min_altitude_m: 2.0, max_altitude_m: 40}
waypoints:
  - {lat: 47.37710, lon: 8.54170, alt: 415.0, yaw_deg: 90, hover_s: 3}
  - {lat: 47.37690, lon: 8.54210, alt: 418.0, yaw_deg: 0, hover_s: 3}
  - {lat: 47.37670, lon: 8.54150, alt: 415.0, yaw_deg: 225, hover_s: 3}
