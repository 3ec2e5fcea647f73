# The Roost flight stack (6-DoF) flown in the simulated world: GPS-inertial EKF, cascaded
# control, minimum-snap trajectories, vision landing on the pad's tag bundle, and the autonomy
# engine (health monitor, master state machine, autopilots) flying sortie after sortie with
# recharging. Tick order: groups below, instances in list order per group.
schedule: roost_stack
description: EKF (§III-A), vision landing (§III-B), autonomy and recharging (§II, §III-C), trajectories and cascaded control (§V).
world: world_6dof.yaml
drivers: vehicle_drivers.yaml   # the vehicle's own drivers, beside the stack in any world

defines:
  - &site_lat_deg 47.3769   # the site frame's origin: the landing point (world_6dof.yaml)
  - &site_lon_deg 8.5417
  - &site_alt_m 408.0

groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 200, phase: 1}
  - {rate_hz: 20, phase: 4, budget_us: 2000}

inputs:    # the input boundary: every value that enters this graph, recorded with its tick
  - {name: imu, type: roost.io.ImuSample}
  - {name: gps, type: roost.io.GpsFix}
  - {name: baro, type: roost.io.BaroSample}
  - {name: mag, type: roost.io.MagSample}
  - {name: rotors, type: roost.io.MotorFeedback}
  - {name: charger, type: roost.io.ChargerStatus}
  - {name: camera, type: roost.io.CameraFrame}      # only while the stack asks it to stream
  - {name: power, type: roost.io.PowerSample}       # pack voltage and current
  - {name: command, type: roost.io.Command}         # operator / base station (issue 10)
  - {name: home, type: roost.io.HomeRecord}         # the home store's record, at start

outputs:   # output sinks: every value that leaves
  - {name: motors, from: attitude.motors}
  - {name: camera_control, from: payload.camera_control}
  - {name: camera_window, from: vision.window}     # readout window while tracking the pad
  - {name: payload_trigger, from: payload.trigger}
  - {name: home, from: mission.home}
  - {name: status, from: master.status}            # to the payload link (downlink while landed)

instances:
  - name: estimator
    module: estimator.ekf
    rate_hz: 1000
    params:
      origin_lat_deg: *site_lat_deg
      origin_lon_deg: *site_lon_deg
      origin_alt_m: *site_alt_m
      filter:
        calibration:   # the airframe's nominal (CAD) values; roost calibrate extrinsics writes a measured file (--calibration)
          p_IG_m: [0.04, -0.03, 0.18]
          rpy_IM_rad: [0.01, -0.005, 0.02]
          m_W_ut: [0.8, 21.5, -42.8]
          hard_iron_M_ut: [3.0, -2.0, 1.0]
          p_IP_m: [0.03, 0.05, 0.04]
  - name: failure          # crash and flip detection: cuts the motors before the mixer runs
    module: autonomy.failure
    rate_hz: 1000
  - name: attitude
    module: control.attitude
    rate_hz: 1000
  - name: position
    module: control.position
    rate_hz: 200
  - name: vision           # LET: inputs latched at its release, outputs seen 40 ticks later (on a worker with --threads)
    module: vision.pad
    rate_hz: 20
    execution: let
    deadline_ticks: 40
  - name: health
    module: autonomy.health
    rate_hz: 20
  - name: master
    module: autonomy.master
    rate_hz: 20
    # sorties / campaign_s: set by roost sim --sorties / --hours (default 0: no limit)
  - name: mission          # the flown mission, missions from the base taken up between sorties, home
    module: autonomy.mission
    rate_hz: 20
    params:
      origin_lat_deg: *site_lat_deg
      origin_lon_deg: *site_lon_deg
      origin_alt_m: *site_alt_m
  - name: rotor_monitor       # thrust against hover, rotor speeds against commands
    module: autonomy.rotor_monitor
    rate_hz: 20
  - name: pilots
    module: autonomy.pilots
    rate_hz: 20
  - name: estimator_control   # standby on the pad, re-initialisation at take-off
    module: autonomy.estimator_control
    rate_hz: 20
  - name: payload             # capture triggers at the route's capture waypoints; the pad camera on/off
    module: autonomy.payload
    rate_hz: 20
  - name: trajectory       # LET: a plan took 2 ms on the tick thread in real time (roost run's report); outputs seen 5 ticks after release
    module: trajectory.generator
    rate_hz: 20
    execution: let
    deadline_ticks: 5

connections:
  - {from: input.imu, to: estimator.imu}
  - {from: input.gps, to: estimator.gps}
  - {from: input.baro, to: estimator.baro}
  - {from: input.mag, to: estimator.mag}
  - {from: estimator_control.command, to: estimator.command, delay: 1}   # 20 Hz -> 1 kHz
  - {from: vision.fix, to: estimator.pad_fix, delay: 1}   # GPS lost: the tags fix the vehicle against the held pad
  - {from: vision.flow, to: estimator.flow, delay: 1}     # GPS lost: the ground velocity from the camera's flow
  - {from: position.target, to: attitude.target, delay: 1}             # 200 Hz -> 1 kHz
  - {from: estimator.nav, to: attitude.nav}
  - {from: estimator.nav, to: failure.nav}
  - {from: input.imu, to: failure.imu}
  - {from: pilots.mode, to: failure.mode, delay: 1}
  - {from: input.command, to: failure.command}      # the operator's kill switch, at 1 kHz
  - {from: failure.report, to: attitude.failure}
  - {from: failure.report, to: master.failure}
  - {from: pilots.mode, to: attitude.mode, delay: 1}
  - {from: trajectory.setpoint, to: position.setpoint, delay: 1}       # 20 Hz -> 200 Hz
  - {from: estimator.nav, to: position.nav}
  - {from: pilots.mode, to: position.mode, delay: 1}
  - {from: estimator.nav, to: pilots.nav}
  - {from: trajectory.status, to: pilots.trajectory_status, delay: 1}
  - {from: attitude.status, to: rotor_monitor.control_status}
  - {from: input.rotors, to: rotor_monitor.rotors}
  - {from: rotor_monitor.report, to: pilots.rotor_report}
  - {from: pilots.trajectory_request, to: trajectory.request}
  - {from: estimator.nav, to: trajectory.nav}
  - {from: input.camera, to: vision.camera}
  - {from: estimator.nav, to: vision.nav}
  - {from: vision.pad, to: pilots.pad}
  - {from: input.imu, to: health.imu}
  - {from: input.gps, to: health.gps}
  - {from: input.baro, to: health.baro}
  - {from: input.mag, to: health.mag}
  - {from: input.power, to: health.power}
  - {from: input.camera, to: health.camera}
  - {from: input.charger, to: health.charger}
  - {from: estimator.nav, to: health.nav}
  - {from: vision.pad, to: health.pad}
  - {from: pilots.status, to: health.pilot_status, delay: 1}
  - {from: health.report, to: master.health}
  - {from: input.command, to: master.command}
  - {from: input.command, to: mission.command}      # new missions, applied between sorties
  - {from: pilots.status, to: master.pilot_status, delay: 1}
  - {from: master.request, to: pilots.request}
  - {from: health.report, to: pilots.health}
  - {from: master.request, to: mission.request}
  - {from: input.home, to: mission.stored_home}
  - {from: pilots.status, to: mission.pilot_status, delay: 1}   # take-off points for the home store
  - {from: mission.route, to: pilots.route}
  - {from: pilots.status, to: estimator_control.pilot_status}
  - {from: mission.route, to: estimator_control.route}
  - {from: pilots.status, to: payload.pilot_status}
  - {from: mission.route, to: payload.route}
  - {from: estimator.nav, to: payload.nav}

log:
  record:
    - {channel: estimator.nav, every_ticks: 50}       # 20 Hz of the 1 kHz state
    - {channel: estimator.health}
    - {channel: trajectory.setpoint}
    - {channel: position.target, every_ticks: 10}     # 20 Hz of the 200 Hz loop
    - {channel: attitude.status, every_ticks: 10}     # 20 Hz
    - {channel: master.status}
    - {channel: failure.report, every_ticks: 50}      # 20 Hz
    - {channel: pilots.status}
    - {channel: health.report}
    - {channel: vision.pad}
    - {channel: vision.status}
    - {channel: vision.fix}
  rotate_on: master.status.sorties_done   # one file per sortie
  rotate_every_s: 3600   # and at most an hour each (a night on the pad), so retention can keep the newest
  keep_if: {field: master.status.state, values: [8, 10]}   # emergency or alert: kept by --log-keep
  snapshot_every_s: 10
