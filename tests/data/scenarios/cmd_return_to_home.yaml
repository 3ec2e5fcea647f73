# The operator calls the vehicle home in the middle of its first mission.
scenario: cmd-return-to-home
commands:
  - {at_s: 40, command: return_to_home}
