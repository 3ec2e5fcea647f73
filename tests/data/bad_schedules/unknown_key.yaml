# 'rate' instead of 'rate_hz'.
schedule: bad
instances:
  - {name: a, module: hover1d.controller, rate: 200}
