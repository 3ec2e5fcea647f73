# A list where a key belongs (found by tests/fuzz/schedule_fuzz: yaml-cpp's TypedBadConversion
# escaped the parser).
schedule: bad
groups:
  - {rate_hz: 1000, phase: 0}
instances:
  - name: a
    module: hover1d.sensor
    rate_hz: 1000
    [oops]: 1
