# The Roost stack in the companion role (issue 21): estimation, vision, autonomy, trajectories and
# the position loop stay here; the 1 kHz attitude loop runs on a flight controller, which takes
# the offboard module's attitude and thrust setpoints (MAVLink SET_ATTITUDE_TARGET at 200 Hz, and
# COMMAND_LONG ARM_DISARM) and reports back (ATTITUDE_TARGET, HEARTBEAT). The paper's split:
# attitude control on the AscTec HL, the rest on the Odroid. Fly it with
# `roost run --role companion --mavlink URL` against `roost world serve --role companion`, or in
# one process with `roost sim --schedule schedules/roost_companion.yaml` (its world below).
extends: roost_stack.yaml
schedule: roost_companion
description: roost_stack without control.attitude, sending attitude setpoints to a flight controller.
world: world_6dof_fc.yaml

remove:
  instances: [attitude]   # with its connections, the motors output and its log record
inputs:
  - {name: fc, type: roost.io.FcStatus}   # the flight controller's report

instances:
  - name: offboard          # what control.attitude decides per mode, as a setpoint for the controller
    module: control.offboard
    rate_hz: 1000

outputs:
  - {name: attitude_setpoint, from: offboard.setpoint}

connections:
  - {from: position.target, to: offboard.target, delay: 1}   # 200 Hz -> 1 kHz
  - {from: estimator.nav, to: offboard.nav}
  - {from: pilots.mode, to: offboard.mode, delay: 1}
  - {from: failure.report, to: offboard.failure}              # the cut and the kill switch: a forced disarm
  - {from: input.fc, to: offboard.fc}
  - {from: offboard.status, to: rotor_monitor.control_status}

log:
  record:
    - {channel: offboard.status, every_ticks: 10}   # 20 Hz
    - {channel: offboard.setpoint, every_ticks: 10}
