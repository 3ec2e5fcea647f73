# 100 Hz is not a rate group.
schedule: bad
instances:
  - name: estimator
    module: hover1d.estimator
    # the next line is wrong
    rate_hz: 100
