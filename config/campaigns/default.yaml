# The default Monte Carlo fault campaign (issue 17): every fault type of the simulated world
# (modules/sim/faults.h), in the phases where it hurts, in wind up to 6 m/s with gusts to 2 m/s.
# Each run flies two sorties of the built-in mission with recharging in between. Run it with
#   roost campaign config/campaigns/default.yaml --jobs 2 --out out/campaigns/default
# and see docs/CAMPAIGNS.md for the outcome classes.
campaign: default
description: every fault type, GPS outages in every phase, wind to 6 m/s, gusts to 2 m/s
runs: 1000
seed_base: 100000
sorties: 2
hours: 3            # simulated-time cap of a run (a dead charger can hold it on the pad)
wind: {mean_mps: [0, 6], gust_mps: [0, 2], direction_deg: [0, 360]}
faults:
  # Navigation
  - {type: gps_outage, probability: 0.5, phase: [takeoff, mission, return, approach, descent],
     sortie: [1, 2], start_s: [0, 10], duration_s: [5, 60]}
  - {type: gps_jump, probability: 0.1, phase: [mission, return], sortie: [1, 2], start_s: [0, 20],
     duration_s: [5, 30], offset_m: [[-5, -5, -2], [5, 5, 2]]}
  - {type: gps_degraded, probability: 0.1, phase: [mission, return, approach, descent], sortie: [1, 2],
     start_s: [0, 10], duration_s: [10, 60], sigma_scale: [2, 10]}
  - {type: mag_disturbance, probability: 0.1, phase: [approach, descent], sortie: [1, 2], start_s: [0, 3],
     duration_s: [5, 30], field_ut: [[-20, -20, -20], [20, 20, 20]]}
  - {type: imu_spike, probability: 0.05, phase: [mission, descent], sortie: [1, 2], start_s: [0, 20],
     duration_s: 0.002, accel_mps2: [[-80, -80, -80], [80, 80, 80]]}
  - {type: imu_nan, probability: 0.05, phase: [mission, approach], sortie: [1, 2], start_s: [0, 20],
     duration_s: [0.002, 0.03]}
  # Landing
  - {type: tag_occlusion, probability: 0.25, phase: descent, sortie: [1, 2], start_s: [0, 4],
     duration_s: [1, 8], fraction: [0.3, 1.0]}
  - {type: wind_gust, probability: 0.2, phase: [approach, descent], sortie: [1, 2], start_s: [0, 5],
     duration_s: [1, 5], velocity_mps: [[-2, -2, -0.5], [2, 2, 0.5]]}
  # Power
  - {type: battery_sag, probability: 0.1, phase: mission, sortie: [1, 2], start_s: [0, 30],
     extra_resistance_ohm: [0.01, 0.06]}
  - {type: cell_failure, probability: 0.02, phase: mission, sortie: [1, 2], start_s: [0, 60]}
  - {type: charger_no_current, probability: 0.05, phase: pad, sortie: 1, start_s: [0, 30],
     duration_s: [3600, 10800]}
  # Propulsion: a weak rotor is survivable; a lost one is not (counted apart)
  - {type: motor_efficiency, probability: 0.15, phase: [takeoff, mission, return], sortie: [1, 2],
     start_s: [0, 20], motor: [0, 3], factor: [0.75, 0.95]}
  - {type: motor_failure, probability: 0.02, phase: mission, sortie: [1, 2], start_s: [0, 30], motor: [0, 3]}
