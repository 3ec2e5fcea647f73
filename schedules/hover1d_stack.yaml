# The hover1d stack: the vertical axis of the flight stack, flown in the hover1d world.
# Tick order: groups in the order below, instances in list order within a group.
schedule: hover1d_stack
description: Height estimator, altitude controller, supervisor and sortie sequencer.
world: hover1d_world.yaml

groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 200, phase: 1}
  - {rate_hz: 60, phase: 3}
  - {rate_hz: 20, phase: 4, budget_us: 1000}

inputs:    # the input boundary: every value that enters this graph, recorded with its tick
  - {name: accel, type: roost.hover1d.AccelSample}
  - {name: altimeter, type: roost.hover1d.AltimeterSample}

outputs:   # output sinks: every value that leaves
  - {name: thrust, from: controller.thrust}

instances:
  - name: estimator
    module: hover1d.estimator
    rate_hz: 1000
  - name: controller
    module: hover1d.controller
    rate_hz: 200
  - name: supervisor
    module: hover1d.supervisor
    rate_hz: 60
  - name: sequencer
    module: hover1d.sequencer
    rate_hz: 20
    params:
      sorties: 3
      hover_altitude_m: 2.0
      hover_s: 5.0

connections:
  - {from: input.accel, to: estimator.accel}
  - {from: input.altimeter, to: estimator.altimeter}
  - {from: estimator.estimate, to: controller.estimate}
  - {from: sequencer.setpoint, to: controller.setpoint, delay: 1}   # 20 Hz -> 200 Hz
  - {from: estimator.estimate, to: supervisor.estimate}
  - {from: sequencer.setpoint, to: supervisor.setpoint, delay: 1}   # 20 Hz -> 60 Hz
  - {from: estimator.estimate, to: sequencer.estimate}
  - {from: supervisor.health, to: sequencer.health}

log:
  record:   # outputs on their own channels, to plot or export without replaying
    - {channel: estimator.estimate, every_ticks: 50}   # 20 Hz of the 1 kHz estimate
    - {channel: sequencer.setpoint}
    - {channel: supervisor.health, every_ticks: 3}   # 20 Hz
  rotate_on: sequencer.setpoint.sorties_done   # one file per sortie
  snapshot_every_s: 10
