# GPS lost for 60 s in the mission, the pad's tags hidden the whole time: only the
# camera's ground velocity (vision's flow) bounds the dead reckoning.
scenario: gps-outage-pad-hidden
faults:
  - {type: gps_outage, start_s: 30, duration_s: 60}
  - {type: tag_occlusion, start_s: 30, duration_s: 60, fraction: 1.0}
