# unconnected: names an input that has a producer: a contradiction, refused.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_unconnected
unconnected:
  - estimator.imu
