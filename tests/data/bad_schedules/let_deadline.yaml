# A LET job whose deadline is longer than its period would overlap its own next release.
schedule: bad
inputs:
  - {name: accel, type: roost.hover1d.AccelSample}
  - {name: altimeter, type: roost.hover1d.AltimeterSample}
instances:
  - {name: estimator, module: hover1d.estimator, rate_hz: 1000}
  - {name: controller, module: hover1d.controller, rate_hz: 200}
  - {name: supervisor, module: hover1d.supervisor, rate_hz: 60, execution: let, deadline_ticks: 17}
  - {name: sequencer, module: hover1d.sequencer, rate_hz: 20}
connections:
  - {from: input.accel, to: estimator.accel}
  - {from: input.altimeter, to: estimator.altimeter}
  - {from: estimator.estimate, to: controller.estimate}
  - {from: sequencer.setpoint, to: controller.setpoint, delay: 1}
  - {from: estimator.estimate, to: supervisor.estimate}
  - {from: sequencer.setpoint, to: supervisor.setpoint, delay: 1}
  - {from: estimator.estimate, to: sequencer.estimate}
  - {from: supervisor.health, to: sequencer.health}
