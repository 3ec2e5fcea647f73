# Removing the attitude loop leaves rotor_monitor.control_status without a producer.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_remove_consumer
remove:
  instances: [attitude]
