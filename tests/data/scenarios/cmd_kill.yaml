# The operator's kill switch in flight: the motors stop within a tick, the vehicle falls, the alert is raised.
scenario: cmd-kill
commands:
  - {at_s: 50, command: kill}
