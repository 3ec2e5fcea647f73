# Drawn airframes, calibrated then flown (issues 17 and 18): each of 8 airframes (modules/sim/
# airframe.h: IMU, magnetometer, antenna, camera, lens, rotor and mass tolerances) flies its
# calibration flight once (`roost calibrate extrinsics`), has its camera surveyed once (`roost
# calibrate camera`) and flies its camera flight with both (`roost calibrate camera-mount
# --hold-intrinsics`, and `roost calibrate bundle` from the same frames); the files are cached
# in out/airframes, and its runs fly with them (the main job, `roost sim`, does the same).
# Faults: the navigation and landing ones of default.yaml. Run it with
#   roost campaign config/campaigns/airframes.yaml --jobs 2
campaign: airframes
description: 8 drawn airframes, calibrated; GPS outages, jumps and gusts; wind to 6 m/s
runs: 400
seed_base: 500000
sorties: 2
hours: 3
airframes: 8
calibrate: true
wind: {mean_mps: [0, 6], gust_mps: [0, 2], direction_deg: [0, 360]}
faults:
  - {type: gps_outage, probability: 0.4, phase: [takeoff, mission, return, approach, descent],
     sortie: [1, 2], start_s: [0, 10], duration_s: [5, 60]}
  - {type: gps_jump, probability: 0.1, phase: [mission, return], sortie: [1, 2], start_s: [0, 20],
     duration_s: [5, 30], offset_m: [[-5, -5, -2], [5, 5, 2]]}
  - {type: tag_occlusion, probability: 0.2, phase: descent, sortie: [1, 2], start_s: [0, 4],
     duration_s: [1, 8], fraction: [0.3, 1.0]}
  - {type: wind_gust, probability: 0.2, phase: [approach, descent], sortie: [1, 2], start_s: [0, 5],
     duration_s: [1, 5], velocity_mps: [[-2, -2, -0.5], [2, 2, 0.5]]}
