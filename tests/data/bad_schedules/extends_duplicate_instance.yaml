# An extension adds instances; one named like a base instance is refused.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_extension
instances:
  - {name: wind, module: hover1d.plant, rate_hz: 20}
  - {name: estimator, module: hover1d.plant, rate_hz: 20}
