# The 6-DoF world with a flight controller aboard, for a stack in the companion role
# (schedules/roost_companion.yaml): the controller takes the companion's attitude setpoints and
# drives the rotors itself. It is Roost's own flight code, not a model of one: its estimate is a
# second estimator.ekf on the world's sensor outputs (a flight controller has its own IMU, GPS,
# baro and magnetometer; here it reads the same samples the companion gets), its loop is
# control.fc_attitude (control.attitude's attitude, rate and mixer code), with PX4's
# offboard-loss failsafe: setpoints older than 0.5 s land the vehicle on its own estimate.
extends: world_6dof.yaml
schedule: world_6dof_fc
description: world_6dof with a flight controller (EKF, attitude loop, failsafe) taking attitude setpoints.

remove:
  inputs: [motors]   # the rotors take the flight controller's commands, not the stack's
inputs:
  - {name: attitude_setpoint, type: roost.io.AttitudeSetpoint}   # SET_ATTITUDE_TARGET, arming

instances:
  - name: fc_estimator
    module: estimator.ekf
    rate_hz: 1000
    params:
      origin_lat_deg: 47.3769   # its home: the site origin (world_6dof.yaml's defines)
      origin_lon_deg: 8.5417
      origin_alt_m: 408.0
      filter:
        calibration:   # the airframe's nominal (CAD) values, as the stack's (roost_stack.yaml)
          p_IG_m: [0.04, -0.03, 0.18]
          rpy_IM_rad: [0.01, -0.005, 0.02]
          m_W_ut: [0.8, 21.5, -42.8]
          hard_iron_M_ut: [3.0, -2.0, 1.0]
          p_IP_m: [0.03, 0.05, 0.04]
  - name: fc
    module: control.fc_attitude
    rate_hz: 1000
    params: {rest_yaw_hint_rad: 0.0}   # the pad's heading (world_6dof.yaml pad_yaw_rad): its EKF's first yaw

outputs:
  - {name: fc, from: fc.status}   # boundary: ATTITUDE_TARGET and HEARTBEAT to the companion

connections:
  - {from: imu.imu, to: fc_estimator.imu}
  - {from: gps.gps, to: fc_estimator.gps}
  - {from: baro.baro, to: fc_estimator.baro, delay: 1}   # 20 Hz and 60 Hz groups run after the 1 kHz one
  - {from: mag.mag, to: fc_estimator.mag, delay: 1}
  - {from: fc_estimator.nav, to: fc.nav}
  - {from: input.attitude_setpoint, to: fc.setpoint}
  - {from: fc.estimator_command, to: fc_estimator.command, delay: 1}   # its land detector: on the ground
  - {from: fc.motors, to: vehicle.motors, delay: 1}   # the vehicle steps first; the stack's motors came a tick late too

log:
  record:
    - {channel: fc.control, every_ticks: 4}   # 50 Hz of its 200 Hz status
    - {channel: fc.status}
    - {channel: fc_estimator.nav, every_ticks: 50}

unconnected:   # a flight controller has no camera: its estimator runs without the pad's fixes and the flow
  - fc_estimator.pad_fix
  - fc_estimator.flow
