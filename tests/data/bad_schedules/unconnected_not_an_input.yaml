# unconnected: names an output port.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_unconnected_port
unconnected:
  - estimator.nav
