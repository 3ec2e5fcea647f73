# Endpoints are instance.port.
schedule: bad
instances:
  - {name: estimator, module: hover1d.estimator, rate_hz: 1000}
  - {name: controller, module: hover1d.controller, rate_hz: 200}
connections:
  - to: controller.estimate
    from: estimator
