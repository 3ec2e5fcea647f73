# An extension may not redefine the base's rate groups.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_extension
groups:
  - {rate_hz: 1000}
