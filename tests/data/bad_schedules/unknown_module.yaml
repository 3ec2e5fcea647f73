# An instance names a module type that does not exist.
schedule: bad
instances:
  - name: ok
    module: hover1d.controller
    rate_hz: 200
  - name: est
    module: hover1d.estimater
    rate_hz: 1000
