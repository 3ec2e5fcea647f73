schedule: bad
groups:
  - {rate_hz: 50}
instances:
  - {name: a, module: hover1d.controller, rate_hz: 50}
