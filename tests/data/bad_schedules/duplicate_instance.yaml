# Two instances with one name.
schedule: bad
instances:
  - name: a
    module: hover1d.controller
    rate_hz: 200
  - name: a
    module: hover1d.controller
    rate_hz: 200
