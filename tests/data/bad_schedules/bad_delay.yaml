# Only one-tick delays exist.
schedule: bad
instances:
  - {name: estimator, module: hover1d.estimator, rate_hz: 1000}
  - {name: controller, module: hover1d.controller, rate_hz: 200}
connections:
  - from: estimator.estimate
    to: controller.estimate
    # two ticks is not a thing
    delay: 2
